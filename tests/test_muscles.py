"""Implicit muscles (sim.muscles = bullet): same motion however the physics steps are called, exact
planar kinematics, work that balances the energy, and the python PD kept for comparison."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swingbullet.controllers import make_controller
from swingbullet.episode import run_episode
from swingbullet.errors import UserError
from swingbullet.params import load_params
from swingbullet.world import SwingWorld


def _run(model: str, seconds: float, **over: str):
    with SwingWorld(load_params(model, overrides=over)) as world:
        rec = run_episode(world, make_controller("heuristic", world), seconds)
    return rec


@pytest.mark.parametrize("model,over", [("pendulum", {}), ("standing", {"sim.physics_hz": "240"}),
                                        ("seated", {}), ("standing", {})])
def test_substep_loop_is_the_same_motion(model, over):
    """numSubSteps (work_rule = control) and one stepSimulation per physics step move bit-identically when
    the substeps per control step are a power of two (240 and 480 Hz); at the standing default 300 Hz (5
    substeps) the motor cap sent, cap / 5, rounds differently, and the two agree to rounding."""
    a = _run(model, 3.0, **over, **{"sim.work_rule": "physics"})
    b = _run(model, 3.0, **over, **{"sim.work_rule": "control"})
    assert a.ok and b.ok
    sub = a.meta["parameters"]["sim"]["physics_hz"] / a.meta["parameters"]["sim"]["control_hz"]
    if sub in (1, 2, 4, 8, 16):
        assert np.array_equal(a.theta, b.theta) and np.array_equal(a.q, b.q)
    else:  # measured 1.4e-14 rad at 300 Hz
        assert np.abs(a.theta - b.theta).max() < 1e-11 and np.abs(a.q - b.q).max() < 1e-11


def _run_held(model: str, seconds: float, **over: str):
    with SwingWorld(load_params(model, overrides=over)) as world:
        rec = run_episode(world, make_controller("heuristic", world), seconds, energy=False)
        return rec, world._muscles._m.held_steps


@pytest.mark.parametrize("model,over", [("pendulum", {}), ("seated", {}), ("seated", {"seated.arms": "true"}),
                                        ("standing", {"sim.physics_hz": "240"}), ("standing", {})])
def test_hold_rule_is_the_same_motion_and_nearly_the_same_work(model, over):
    """sim.work_rule = hold: the same motion bit for bit as the exact rule (the held steps' numSubSteps calls
    at power-of-two substeps); the work per joint within 0.01 J plus 1e-5 of the exact work's size, the
    integral of tau^2 within 0.1 %. At 300 Hz (5 substeps) nothing is held: bit-identical throughout."""
    a, held_a = _run_held(model, 4.0, **over, **{"sim.work_rule": "physics"})
    b, held_b = _run_held(model, 4.0, **over, **{"sim.work_rule": "hold"})
    assert a.ok and b.ok and held_a == 0
    assert np.array_equal(a.theta, b.theta) and np.array_equal(a.q, b.q) and np.array_equal(a.qd, b.qd)
    sub = round(a.meta["parameters"]["sim"]["physics_hz"] / a.meta["parameters"]["sim"]["control_hz"])
    if sub & (sub - 1):
        assert held_b == 0 and np.array_equal(a.work, b.work) and np.array_equal(a.tau_sq, b.tau_sq)
        return
    assert held_b > 0.1 * (len(a.t) - 1), held_b  # the heuristic holds its postures between switches
    size = np.abs(a.work).sum(axis=0)
    assert np.all(np.abs(np.cumsum(b.work - a.work, axis=0)).max(axis=0) < 0.01 + 1e-5 * size)
    assert np.allclose(b.tau_sq.sum(axis=0), a.tau_sq.sum(axis=0), rtol=1e-3)


def test_hold_rule_only_where_the_motion_stays_the_same():
    """Friction motors or torque-driven joints: no held steps (their commands last one stepSimulation)."""
    for over in ({"seated.joint_friction": "0.5"}, {"sim.control_mode": "torque", "sim.physics_hz": "960"}):
        a, _ = _run_held("seated", 1.0, **over, **{"sim.work_rule": "physics"})
        b, held = _run_held("seated", 1.0, **over, **{"sim.work_rule": "hold"})
        assert held == 0 and np.array_equal(a.work, b.work) and np.array_equal(a.theta, b.theta)


@pytest.mark.parametrize("over", [{}, {"swing.kind": "rod"}, {"seated.arms": "true"}])
def test_kinematic_swing_angle_matches_link_states(over):
    """The fitted planar kinematics give PyBullet's own centre-of-mass angle to rounding."""
    model = "seated" if "seated.arms" in over else "standing"
    with SwingWorld(load_params(model, overrides=over)) as world:
        assert world._kin is not None
        ctrl = make_controller("heuristic", world)
        obs = world.observation()
        for k in range(90):
            world.step(ctrl.act(obs))
            obs = world.observation()
        pos, vel, _, _ = world.link_states()
        m = world.link_masses
        com, v = (m @ pos) / m.sum(), (m @ vel) / m.sum()
        px, pz = com[0], com[2] - world.pivot_height
        theta = math.atan2(px, -pz)
        theta_dot = (-pz * v[0] + px * v[2]) / (px * px + pz * pz)
        assert obs[0] == pytest.approx(theta, abs=1e-12)
        assert obs[1] == pytest.approx(theta_dot, abs=1e-10)


STOP_BAND = math.radians(0.5)  # rad: a control step with a joint this close to (or past) a stop is a stop contact


@pytest.mark.parametrize("model", ["standing", "seated"])
def test_energy_balance_of_a_pumping_rider(model):
    """Work summed per physics step balances the energy change of a pumping rider on a rod: away from
    stop contacts the residual is under 3 % of the muscles' positive work."""
    rec = _run(model, 10.0, **{"swing.kind": "rod"})
    assert rec.ok
    step = np.diff(rec.energy_balance_error())
    lo, hi = np.array(rec.meta["joint_lower"]), np.array(rec.meta["joint_upper"])
    at_stop = (rec.q < lo + STOP_BAND) | (rec.q > hi - STOP_BAND)
    contact = np.any(at_stop[1:] | at_stop[:-1], axis=1)
    residual = float(np.abs(step[~contact]).sum())
    assert residual < 0.03 * rec.positive_work(), (residual, rec.positive_work())


def test_python_muscles_still_available():
    rec = _run("seated", 2.0, **{"sim.muscles": "python", "sim.physics_hz": "960"})
    assert rec.ok and rec.meta["parameters"]["sim"]["muscles"] == "python"


def test_coarse_rate_refused():
    with pytest.raises(UserError, match="too coarse for the implicit muscles"):
        load_params("seated", overrides={"sim.physics_hz": "30", "sim.control_hz": "30"})
    load_params("seated", overrides={"sim.physics_hz": "30", "sim.control_hz": "30", "sim.muscles": "python"})


def test_torque_mode_needs_a_fine_rate():
    with pytest.raises(UserError, match="torque needs sim.physics_hz"):
        load_params("standing", overrides={"sim.control_mode": "torque"})


def test_targets_inside_the_range():
    """Implicit muscles aim inside the joint range, so a full action does not drive a joint into its stop."""
    with SwingWorld(load_params("standing")) as world:
        world.step(np.ones(len(world.joint_names)))
        lo = np.array([j.lower for j in world.joints])
        hi = np.array([j.upper for j in world.joints])
        assert np.all(world.target < hi) and np.all(world.target > lo)


def _stop_share(rec) -> float:
    from swingbullet.energy_budget import energy_budget
    b = energy_budget(rec)
    return -b.terms["lost_in_stops"] / b.terms["muscle_positive_work"]


def test_braking_muscles_hold_more_and_keep_the_seated_trunk_off_its_stop():
    """Eccentric capacity (seated.eccentric_ratio 1.2, Pain et al. 2013's voluntary 0.9-1.2): the hip's torque exceeds its
    isometric cap only while it brakes, by at most the ratio; with a symmetric cap (1) the leaning trunk
    outruns its cap and lands on the hip's stop, losing more than 10 % of the muscles' positive work over
    30 s from rest; at the default the loss stays under 10 % (issue 12's limit)."""
    cap = 300.0
    over = {"sim.theta0_deg": "0", "seated.hip_torque": str(cap)}
    sym = _run("seated", 30.0, **over, **{"seated.eccentric_ratio": "1"})
    ecc = _run("seated", 30.0, **over)
    hip = list(ecc.joint_names).index("hip")
    assert np.max(np.abs(sym.tau[:, hip])) <= cap * (1 + 1e-6)
    t, v = ecc.tau[:, hip], ecc.qd[:, hip]
    over_cap = np.abs(t) > cap * 1.001
    assert over_cap.sum() > 10 and np.max(np.abs(t)) <= 1.2 * cap * (1 + 1e-6)
    # above the isometric cap where it brakes: the cap is set per control step from the last torque, so a
    # joint whose torque reverses within the step may keep the raised cap for that step (a few per cent)
    k = np.where(over_cap)[0]
    k = k[k > 0]
    braking = (t[k] * v[k - 1] < 0) | (t[k] * v[k] < 0)
    assert braking.mean() > 0.9
    assert _stop_share(sym) > 0.10 > _stop_share(ecc)
