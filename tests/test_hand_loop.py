"""The standing rider's hand loop (standing.arm_targets = loop): references that agree with the loop's
kinematics, so the five servos stop passing work around the closed feet-body-hands loop."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swingbullet.cli import main
from swingbullet.controllers import make_controller
from swingbullet.episode import run_episode
from swingbullet.errors import UserError
from swingbullet.hand_loop import loop_coupling
from swingbullet.params import load_params
from swingbullet.posture import standing_points, solve_standing
from swingbullet.pump_metrics import joint_transfer
from swingbullet.world import SwingWorld

LOOP = {"standing.arm_targets": "loop"}


def _coupling(world: SwingWorld):
    names = world.joint_names
    rng = {n: world.joint_range(n) for n in ("shoulder", "elbow")}
    return loop_coupling(world.geometry.segments, world.params.standing.grip_height, names, rng)


def test_arm_kinematics_reproduce_the_loop_closing_postures():
    """The closed-form arm angles equal the posture solver's for stand, squat and postures between."""
    with SwingWorld(load_params("standing")) as world:
        c = _coupling(world)
        lim = {n: world.joint_range(n) for n in ("ankle", "shoulder", "elbow")}
        for knee_deg in (0.0, 20.0, 50.0, 80.0):
            q = solve_standing(world.geometry.segments, world.params.standing.grip_height,
                               math.radians(knee_deg), math.radians(0.7 * knee_deg), lim)
            sh, el = c.arms(q["ankle"], q["knee"], q["hip"])
            assert sh == pytest.approx(q["shoulder"], abs=1e-9) and el == pytest.approx(q["elbow"], abs=1e-9)


def test_references_stay_on_the_loop_under_any_action():
    """With random actions every control step, the servo references put the hand on the grip (1e-9 m)."""
    rng = np.random.default_rng(3)
    with SwingWorld(load_params("standing", overrides=LOOP)) as world:
        seg, grip = world.geometry.segments, world.params.standing.grip_height
        muscles = world._muscles._m  # the servo references (physics layer internals, read only)
        elbow = world.joint_names.index("elbow")
        lo, hi = world._muscles.tlo[elbow], world._muscles.thi[elbow]
        checked = 0
        for _ in range(120):
            world.step(rng.uniform(-0.6, 0.6, len(world.joint_names)))
            q = dict(zip(world.joint_names, muscles.ref))
            if lo + 1e-9 < q["elbow"] < hi - 1e-9:  # reachable: the elbow is not held at a limit
                hand = standing_points(seg, q)["hand"]
                assert np.hypot(hand[0], hand[1] - grip) < 1e-9
                checked += 1
        assert checked > 60


def _heuristic(over: dict[str, str], seconds: float = 10.0):
    with SwingWorld(load_params("standing", overrides={"sim.theta0_deg": "10", **over})) as world:
        return run_episode(world, make_controller("heuristic", world), seconds, energy=True)


def test_loop_targets_stop_the_servos_fighting():
    """The built-in standing rider pumps as high, with far less work passed between joints (measured over
    20 s: 17.2 -> 6.4 kJ positive joint work, 13.4 -> 3.3 kJ passed on; 102.0 and 102.6 deg)."""
    free, loop = _heuristic({}), _heuristic(LOOP)
    assert free.ok and loop.ok
    tf, tl = joint_transfer(free.work), joint_transfer(loop.work)
    assert tl["joint_positive_J"] < 0.5 * tf["joint_positive_J"]
    assert tl["transferred_J"] < 0.4 * tf["transferred_J"]
    amp = [float(np.degrees(np.abs(r.theta).max())) for r in (free, loop)]
    assert amp[1] > 0.9 * amp[0]


def test_loop_energy_balance_holds():
    """The work the servos do balances the swing's energy to the validation's tolerance scale."""
    from swingbullet.energy_budget import energy_budget
    rec = _heuristic(LOOP)
    b = energy_budget(rec)
    assert abs(b.terms["integrator_residual"]) < 0.02 * b.terms["muscle_positive_work"]


def test_free_is_the_default_and_has_no_coupling():
    p = load_params("standing")
    assert p.standing.arm_targets == "free"
    with SwingWorld(p) as world:
        assert world._muscles._m._coupling is None


@pytest.mark.parametrize("over", [{"swing.kind": "chain"}, {"sim.muscles": "python"}])
def test_loop_needs_the_rod_and_the_implicit_muscles(over, capsys, tmp_path):
    with pytest.raises(UserError, match="arm_targets = loop needs swing.kind = rod and sim.muscles = bullet"):
        load_params("standing", overrides={**LOOP, **over})
    key, val = next(iter(over.items()))
    rc = main(["simulate", "--model", "standing", "--duration", "1", "--param", "standing.arm_targets=loop",
               "--param", f"{key}={val}", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "arm_targets = loop" in err[0]
    assert not (tmp_path / "o").exists()


def _tool(name: str):
    import importlib.util
    from pathlib import Path
    spec = importlib.util.spec_from_file_location(name, Path(__file__).resolve().parents[1] / "tools" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_a_person_like_pumper_meets_the_standing_target_only_with_loop_targets():
    """The bang-bang pump until 62 deg, then standing (tools/bangbang_until.py), 60 s from 5 deg at 480 Hz:
    with the loop's references it meets every number of the standing target (measured: 68.1 deg, median 0
    switches per half cycle, stand-up 2.8 +- 3.5 deg, 921 W); with free targets the same motion costs
    2.6 kW (80 % of the joints' positive work passed between them)."""
    from swingbullet.pump_metrics import pumping_metrics
    tool = _tool("bangbang_until")
    out = {}
    for mode in ("free", "loop"):
        rec = tool.run(62.0, overrides={"standing.arm_targets": mode, "sim.physics_hz": "480"})
        assert rec.ok
        out[mode] = (rec, pumping_metrics(rec))
    rec, p = out["loop"]
    assert math.degrees(float(np.abs(rec.theta).max())) >= 60.0
    assert p["switches_per_half_cycle_median"] <= 2
    assert abs(p["pump_angle"]["mean_deg"]) < 15.0 and p["pump_angle"]["sd_deg"] < 10.0
    assert p["mean_metabolic_power_W"] < 1000.0
    assert out["free"][1]["mean_metabolic_power_W"] > 2.0 * p["mean_metabolic_power_W"]
