"""The ``rising`` inputs (whether |theta| grows, |theta|, |theta_dot|, max |theta|) and the standing config that uses them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swingbullet.controllers import BangBangController
from swingbullet.episode import run_episode
from swingbullet.evolution.fitness import FitnessWeights, evaluate as score
from swingbullet.evolution.genome_io import controller_from_best, read_best
from swingbullet.evolution.network import MLP, MLPSpec, input_transform
from swingbullet.evolution.representation import (RISING_INPUT_NAMES, Representation, RisingFeatures,
                                                  controller_from_blocks, io_blocks)
from swingbullet.evolution.run_config import config_dir, load_run_config
from swingbullet.params import load_params
from swingbullet.world import SwingWorld

from evolution_helpers import evolve, stats, tiny_config

CONFIG = "neat_standing_rising.ini"


def test_rising_features_sign_scale_and_memory():
    f = RisingFeatures()
    x = f(np.array([0.2, 0.5]))  # moving out on the positive side
    assert x.tolist() == pytest.approx([1.0, 0.2 / (math.pi / 2), 0.5 / math.pi, 0.2 / (math.pi / 2)])
    assert f(np.array([-0.3, -0.1]))[0] == 1.0  # moving out on the negative side
    assert f(np.array([-0.3, 0.1]))[0] == -1.0  # falling back toward the bottom
    assert f(np.array([0.1, 0.0]))[0] == -1.0  # at a turning point: not rising
    assert f(np.array([0.05, 0.2]))[3] == pytest.approx(0.3 / (math.pi / 2))  # the max |theta| so far is kept
    f.reset()
    assert f(np.array([0.05, 0.2]))[3] == pytest.approx(0.05 / (math.pi / 2))


def test_one_link_from_rising_is_the_bang_bang_pump():
    """Stand iff the rising input is positive: the standing rider on the loop moves exactly as the bang-bang pump."""
    over = {"sim.physics_hz": "480", "standing.arm_targets": "loop", "swing.kind": "rod"}
    with SwingWorld(load_params("standing", overrides=over)) as world:
        centre, scale = input_transform(world)
        ins, outs = io_blocks(Representation("rising", "unit", "binary", "sign"), world, centre, scale)
        assert ins["network_names"] == list(RISING_INPUT_NAMES) and outs["decoding"] == "binary_sign"
        net = MLP(MLPSpec((4, 1), "identity", "identity"), np.array([1.0, 0.0, 0.0, 0.0, 0.0]))
        world.reset(math.radians(5))
        rec = run_episode(world, controller_from_blocks(net, ins, outs), 6.0, energy=False)
        world.reset(math.radians(5))
        ref = run_episode(world, BangBangController(world), 6.0, energy=False)
    assert len(set(map(tuple, rec.action.tolist()))) == 2  # it pumps: both postures used
    np.testing.assert_array_equal(rec.action, ref.action)
    np.testing.assert_array_equal(rec.theta, ref.theta)


def test_shipped_rising_config_pins_the_loop_at_480_hz():
    """The README's numbers are for this model: the hand loop, 480 Hz and 100 solver iterations, pinned."""
    rc = load_run_config(config_dir() / CONFIG)
    assert rc.model == "standing" and rc.fitness == "effort" and rc.episode_s == 60.0 and rc.theta0_deg == 5.0
    assert rc.param_overrides == {"swing.kind": "rod", "sim.physics_hz": "480", "standing.arm_targets": "loop",
                                  "sim.solver_iterations": "100"}
    assert rc.weights.amplitude_cap_deg == 65.0
    assert rc.neat_representation == Representation("rising", "unit", "binary", "sign")


def test_rising_config_evolves_replays_and_is_deterministic(tmp_path):
    """A tiny run of the shipped config: best.json alone replays its fitness; serial = 2 workers; inspect/replay/export."""
    from swingbullet.cli import main
    cfg = tiny_config(tmp_path, CONFIG, pop=4, episode=3.0, generations=1)
    out = tmp_path / "s"
    assert evolve("--config", str(cfg), "--workers", "1", "--seed", "1", "--out", str(out)) == 0
    doc = read_best(out / "best.json")
    assert doc.inputs["encoding"] == "rising" and doc.outputs["decoding"] == "binary_sign"
    assert doc.params["standing"]["arm_targets"] == "loop" and doc.params["sim"]["physics_hz"] == 480.0
    overrides = dict(doc.param_overrides, **{"sim.duration": doc.episode_s})
    with SwingWorld(load_params(doc.model, overrides=overrides)) as world:
        world.reset(math.radians(doc.theta0_deg))
        rec = run_episode(world, controller_from_best(doc), doc.episode_s)
    weights = FitnessWeights.from_mapping(doc.fitness["weights"])
    assert score(doc.fitness["preset"], rec, weights).total == doc.fitness["total"]
    high, low = doc.outputs["postures"]["actions"]
    assert all(list(a) in (high, low) for a in rec.action[:-1])
    assert evolve("--config", str(cfg), "--workers", "2", "--seed", "1", "--out", str(tmp_path / "p")) == 0
    assert stats(tmp_path / "p") == stats(out)
    assert main(["inspect", str(out)]) == 0
    assert main(["replay", str(out), "--duration", "2", "--out", str(tmp_path / "replay")]) == 0
    assert main(["export", str(out), "--format", "json", "--out", str(tmp_path / "net.json")]) == 0
    cross = _tool("cross_score")  # a run's best under its own fitness is its best fitness
    total, effort_j, own = cross.cross_score(out, out)
    assert total == own == doc.fitness["total"] and effort_j == doc.fitness["info"]["effort_J"]
    assert cross.main([str(tmp_path / "none"), str(out)]) == 2


def _tool(name: str):
    import importlib.util
    from pathlib import Path
    spec = importlib.util.spec_from_file_location(name, Path(__file__).resolve().parents[1] / "tools" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod
