"""The ``phase`` inputs (theta / max |theta|, theta_dot / max |theta_dot|, max |theta|), the seated config that uses
them, and tools/seated_smooth_pump.py (the smooth pump such a network can express, scripted)."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from swingbullet.episode import run_episode
from swingbullet.evolution.network import MLP, MLPSpec, input_transform
from swingbullet.evolution.representation import (PHASE_INPUT_NAMES, PhaseFeatures, Representation,
                                                  controller_from_blocks, encoder_from, io_blocks)
from swingbullet.evolution.run_config import config_dir, load_run_config
from swingbullet.params import load_params
from swingbullet.recording import half_cycle_peaks
from swingbullet.world import SwingWorld


def test_phase_features_normalise_by_the_largest_swing_so_far():
    f = PhaseFeatures()
    x = f(np.array([0.0, 0.0]))  # at rest: the floors (0.5 deg, 3 deg/s) keep the inputs finite
    assert x.tolist() == pytest.approx([0.0, 0.0, math.radians(0.5) / (math.pi / 2)])
    assert f(np.array([0.2, -1.0])).tolist() == pytest.approx([1.0, -1.0, 0.2 / (math.pi / 2)])
    assert f(np.array([-0.1, 0.5])).tolist() == pytest.approx([-0.5, 0.5, 0.2 / (math.pi / 2)])  # maxima kept
    f.reset()
    assert f(np.array([0.004, 0.0]))[0] == pytest.approx(0.004 / math.radians(0.5))
    assert isinstance(encoder_from({"encoding": "phase"}), PhaseFeatures)


def test_shipped_phase_config_and_a_network_reading_the_phase_pumps_from_rest():
    rc = load_run_config(config_dir() / "neat_seated_phase.ini")
    assert rc.model == "seated" and rc.fitness == "effort" and rc.param_overrides == {"sim.physics_hz": "960"}
    assert rc.representation.inputs == "phase" and rc.representation.output == "continuous"
    with SwingWorld(load_params("seated", overrides={"sim.theta0_deg": "0"})) as world:
        centre, scale = input_transform(world)
        ins, outs = io_blocks(Representation("phase", "unit", "continuous", "sign"), world, centre, scale)
        assert ins["network_names"] == list(PHASE_INPUT_NAMES) and ins["encoding"] == "phase"
        # hip and knee: lean back (negative actions) while the swing moves forward, a link from theta_dot / max each
        w = np.array([[0.0, -0.6, 0.0], [0.0, -0.6, 0.0]]).T.ravel().tolist() + [-0.2, -0.2]
        net = MLP(MLPSpec((3, 2), "identity", "tanh"), np.array(w))
        world.reset(0.0)
        rec = run_episode(world, controller_from_blocks(net, ins, outs), 20.0, energy=False)
    assert np.degrees(np.max(np.abs(half_cycle_peaks(rec.theta)))) > 10.0


def _tool():
    path = Path(__file__).resolve().parents[1] / "tools" / "seated_smooth_pump.py"
    spec = importlib.util.spec_from_file_location("seated_smooth_pump", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_smooth_pump_tool_pumps_from_rest_without_the_stops(capsys):
    tool = _tool()
    rec = tool.run(1.5, 20.0)
    assert np.degrees(np.max(np.abs(half_cycle_peaks(rec.theta)))) > 15.0
    assert -float(np.sum(rec.stop_work)) < 0.01 * rec.positive_work()  # smooth: nothing slams into a stop
    for argv, msg in ((["--gains", "x"], "--gains"), (["--gains", "-1"], "--gains"), (["--duration", "0"], "--duration"),
                      (["--against", "/nonexistent"], "best.json")):
        assert tool.main(argv) == 2 and msg in capsys.readouterr().err
