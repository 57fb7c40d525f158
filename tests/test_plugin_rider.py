"""The rider registry is an extension point: a rider defined only here runs through the whole CLI.

The dumbbell: a rigid rod on the pivot with a barbell (two end masses on a bar)
at its end, turned by one torque-capped muscle about its own centre. Turning it
at the turning points pumps the swing the way a seated rider does (the barbell
model of Case & Swanson 1990). Nothing outside this file knows it exists: it
registers with ``swingbullet.riders.register`` and is then driven through
``simulate``, ``evolve`` and ``replay`` by ``cli.main``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
import pytest

from evolution_helpers import tiny_config

from swingbullet.cli import main
from swingbullet.controllers import TwoPostureController
from swingbullet.errors import UserError
from swingbullet.params import SimParams, param
from swingbullet.riders import MuscleGains, Rider, ServoConstants, register, unregister
from swingbullet.urdf_builder import ModelGeometry, UrdfWriter, cylinder, rod_inertia, sphere


@dataclass(frozen=True)
class DumbbellParams:
    """A barbell on a rigid rod."""
    rod_length: float = param(2.0, "m", "pivot to the bar's centre", positive=True)
    rod_mass: float = param(1.0, "kg", "rod mass", positive=True)
    end_mass: float = param(5.0, "kg", "each of the two end masses", positive=True)
    arm: float = param(0.4, "m", "bar centre to each end mass", positive=True)
    twist_torque: float = param(100.0, "N m", "torque cap of the bar's muscle", positive=True)
    kp: float = param(2000.0, "N m/rad", "PD stiffness", nonneg=True)
    kd: float = param(20.0, "N m s/rad", "PD damping", nonneg=True)
    max_speed_deg: float = param(360.0, "deg/s", "muscle speed", positive=True)
    muscle_tau: float = param(0.04, "s", "servo time constant (sim.muscles = bullet)", positive=True)
    max_accel_deg: float = param(1e5, "deg/s^2", "fastest the servo's reference speeds up (sim.muscles = bullet)",
                                 positive=True)
    twist_min_deg: float = param(-60.0, "deg", "bar turned back")
    twist_max_deg: float = param(60.0, "deg", "bar turned forward")
    tilt_deg: float = param(40.0, "deg", "the two postures: the bar turned +-tilt_deg", positive=True)
    pivot_height: float = param(3.0, "m", "pivot above the ground", positive=True)


class DumbbellHeuristic(TwoPostureController):
    """Turn the bar forward while the swing moves forward, back while it moves back (from rest: back)."""

    def act(self, obs: np.ndarray) -> np.ndarray:
        return self._out(not obs[1] > 0)


class DumbbellRider(Rider):
    name = "dumbbell"
    description = "test-only barbell on a rigid rod"
    sections = {"sim": SimParams, "dumbbell": DumbbellParams}
    postures = ("forward", "back")
    start_posture = "forward"
    reference_controller = "heuristic"
    effort_needs_com = False  # effort: positive work (the base class's model)
    controllers = {"heuristic": DumbbellHeuristic}

    def check(self, params) -> None:
        d = params.dumbbell
        if d.tilt_deg > min(-d.twist_min_deg, d.twist_max_deg):
            raise UserError(f"dumbbell.tilt_deg {d.tilt_deg:g} is beyond the bar's stops")

    def build(self, params) -> ModelGeometry:
        d = params.dumbbell
        u = UrdfWriter("dumbbell")
        u.link("pivot", 0.0, (0, 0, 0), (0, 0, 0))
        u.link("rod", d.rod_mass, (0, 0, -d.rod_length / 2), rod_inertia(d.rod_mass, d.rod_length),
               cylinder(d.rod_length, 0.01, (0, 0, -d.rod_length / 2)))
        u.joint("pivot", "continuous", "pivot", "rod", (0, 0, 0))
        i_bar = 2 * d.end_mass * d.arm ** 2
        u.link("bar", 2 * d.end_mass, (0, 0, 0), (i_bar, i_bar, 1e-6), sphere(0.1, "0.8 0.3 0.3 1"))
        u.joint("twist", "revolute", "rod", "bar", (0, 0, -d.rod_length),
                limit=(math.radians(d.twist_min_deg), math.radians(d.twist_max_deg)), effort=d.twist_torque)
        return ModelGeometry(u.text(), ["rod"], "bar", ["bar"], ["twist"])

    def pivot_height(self, params) -> float:
        return params.dumbbell.pivot_height

    def joint_caps(self, params) -> dict[str, float]:
        return {"twist": params.dumbbell.twist_torque}

    def gains(self, params, joints) -> MuscleGains:
        d = params.dumbbell
        return MuscleGains(kp=(d.kp,), kd=(d.kd,), max_speed=(math.radians(d.max_speed_deg),), overdrive=(0.0,),
                           limp=(True,))

    def muscle_tau(self, params) -> tuple[float, str]:
        return params.dumbbell.muscle_tau, "dumbbell.muscle_tau"

    def servo(self, params, joints) -> ServoConstants:
        d = params.dumbbell
        return ServoConstants(tau=(d.muscle_tau,), speed=(math.radians(d.max_speed_deg),),
                              accel=(math.radians(d.max_accel_deg),), margin=(math.radians(1.0),))

    def posture(self, world, name: str) -> dict[str, float]:
        tilt = math.radians(world.params.dumbbell.tilt_deg)
        return {"twist": tilt if name == "forward" else -tilt}


@pytest.fixture
def dumbbell():
    rider = register(DumbbellRider())
    yield rider
    unregister(rider.name)


def _summary(out) -> dict:
    return json.loads((out / "summary.json").read_text())


def test_simulate_pumps_the_dumbbell(dumbbell, tmp_path):
    held, pumped = tmp_path / "none", tmp_path / "heuristic"
    for ctrl, out in (("none", held), ("heuristic", pumped)):
        assert main(["simulate", "--model", "dumbbell", "--controller", ctrl, "--duration", "8",
                     "--out", str(out)]) == 0
    still, pump = _summary(held), _summary(pumped)
    # holding still keeps the 10 deg swing (energy conserved); turning the bar pumps it
    assert abs(still["max_amplitude_deg"] - 10.0) < 0.5
    assert abs(still["final_energy_J"] - still["initial_energy_J"]) < 0.01 * still["initial_energy_J"]
    assert pump["max_amplitude_deg"] > 13.0
    assert pump["positive_work_J"] > 0


def test_evolve_and_replay_the_dumbbell(dumbbell, tmp_path):
    cfg = tiny_config(tmp_path, "neat_pendulum.ini", generations=2, episode=3.0, model="dumbbell")
    run = tmp_path / "run"
    assert main(["evolve", "--config", str(cfg), "--fitness", "effort", "--workers", "1", "--seed", "2",
                 "--out", str(run)]) == 0
    best = json.loads((run / "best.json").read_text())
    assert best["model"] == "dumbbell" and best["outputs"]["names"] == ["twist"]
    out = tmp_path / "replay"
    assert main(["replay", str(run), "--out", str(out)]) == 0
    summ = _summary(out)
    assert summ["amplitude"]["reference_controller"] == "heuristic"
    # replaying the evolution episode reproduces the evolved fitness
    assert summ["fitness_replayed"]["total"] == pytest.approx(best["fitness"]["total"], rel=1e-9, abs=1e-9)
    assert summ["effort"]["model_effort_J"] == pytest.approx(summ["positive_work_J"])


def test_unregistered_rider_is_refused_in_one_line(tmp_path, capsys):
    # argparse: --model choices are the registered riders
    assert main(["simulate", "--model", "dumbbell", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert "invalid choice: 'dumbbell'" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x").exists()


def test_register_refuses_a_clash_and_a_rider_without_sim():
    class Nameless(Rider):
        sections = {"sim": SimParams}
    with pytest.raises(ValueError):
        register(Nameless())
    clash = DumbbellRider()
    clash.name = "pendulum"
    with pytest.raises(ValueError):
        register(clash)


def test_the_dumbbell_runs_in_the_gymnasium_env_and_pictures(dumbbell):
    """The env, its discrete actions, its episode defaults and the renderer all ask the rider."""
    from swingbullet.envs import SwingEnv
    env = SwingEnv(model="dumbbell", action_type="discrete", episode_s=0.5, render_mode="rgb_array")
    defaults = dumbbell.episode_defaults
    assert env.fitness == defaults.fitness and env.theta0_deg == defaults.theta0_deg
    assert env.action_names == ("forward", "back") and env.action_space.n == 2  # one action per posture
    env.reset(seed=0)
    twist = env.world.joint_names.index("twist")
    for a, sign in ((0, 1.0), (1, -1.0)):  # forward: the bar turned +tilt_deg, back: -tilt_deg
        assert np.sign(env.world_action(a)[twist]) == sign
    done = False
    while not done:
        _, _, term, trunc, info = env.step(0)
        done = term or trunc
    assert info["status"] == "ok"
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.std() > 0
    env.close()
