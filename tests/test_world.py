"""Invariants of every model: planarity, joint limits, energy, determinism, pumping."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import ellipk

from swingbullet.constants import G
from swingbullet.controllers import make_controller
from swingbullet.episode import run_episode
from swingbullet.mass_properties import out_of_plane
from swingbullet.params import load_params
from swingbullet.recording import half_cycle_peaks
from swingbullet.world import SwingWorld

from conftest import VARIANTS, episode, variant_id

PLANAR_TOL = 1e-9  # m: every model must stay exactly in the x-z plane
TORQUE_MODE = {"sim.control_mode": "torque", "sim.physics_hz": "960"}  # torque mode needs 960 Hz (params)
LIMIT_TOL = math.radians(3.0)  # rad a joint may run past its stop at impact under the largest torque
LIMIT_HOLD_TOL = math.radians(0.25)  # rad past its stop once a joint is pressed against it
LENGTH_LIMIT_TOL = 0.03  # m the pendulum's length may run past its stop at impact (240 Hz)
ENERGY_TOL = 0.01  # share of the swing energy: energy balance over 60 s with friction off


@pytest.mark.parametrize("variant", VARIANTS, ids=variant_id)
def test_planar_under_control(variant):
    model, over = variant
    params = load_params(model, overrides={**over, **TORQUE_MODE})
    with SwingWorld(params) as world:
        rng = np.random.default_rng(0)
        worst = 0.0
        for k in range(240):  # 4 s of random full-strength torques
            world.step(rng.uniform(-1, 1, len(world.joint_names)))
            if k % 10 == 0:
                worst = max(worst, out_of_plane(world))
    assert worst < PLANAR_TOL


@pytest.mark.parametrize("variant", VARIANTS, ids=variant_id)
def test_joint_limits_hold_under_max_torque(variant):
    model, over = variant
    params = load_params(model, overrides={**over, **TORQUE_MODE})
    with SwingWorld(params) as world:
        limits = {}
        c = world.client
        for j in range(c.getNumJoints(world.body)):
            info = c.getJointInfo(world.body, j)
            if info[2] in (0, 1) and info[8] <= info[9]:  # revolute or prismatic with a limit
                limits[info[1].decode()] = (info[8], info[9], info[2] == 1)
        assert limits, "no limited joints found"
        worst, worst_hold, worst_len = 0.0, 0.0, 0.0
        for sign in (1.0, -1.0):
            for k in range(120):  # 2 s pushing every joint to one side with its full torque
                world.step(np.full(len(world.joint_names), sign))
                for name, q in world.all_joint_angles().items():
                    if name in limits:
                        lo, hi, prismatic = limits[name]
                        past = max(lo - q, q - hi)
                        if prismatic:
                            worst_len = max(worst_len, past)
                        else:
                            worst = max(worst, past)
                            if k >= 60:
                                worst_hold = max(worst_hold, past)
    assert worst < LIMIT_TOL, f"a joint went {math.degrees(worst):.2f} deg past its limit"
    assert worst_hold < LIMIT_HOLD_TOL, f"a joint sat {math.degrees(worst_hold):.2f} deg past its limit"
    assert worst_len < LENGTH_LIMIT_TOL, f"the length went {worst_len:.3f} m past its stop"


def _swing_energy(model: str, over: dict) -> float:
    """Energy above the resting state at the same posture, J."""
    params = load_params(model, overrides=over)
    with SwingWorld(params) as world:
        e_top = world.energy()
        world.reset(0.0)
        return e_top - world.energy()


@pytest.mark.parametrize("variant", VARIANTS, ids=variant_id)
def test_energy_balance_passive_60s(variant):
    """Friction off, body held: E(t) - E(0) - (work of the muscles) stays within 1 % of the swing energy."""
    model, over = variant
    _, rec = episode(model, "none", 60.0, **over)
    e_swing = _swing_energy(model, over)
    err = np.max(np.abs(rec.energy_balance_error())) / e_swing
    assert rec.ok
    assert err < ENERGY_TOL, f"energy balance off by {100 * err:.3f} % of {e_swing:.1f} J"


def test_pendulum_energy_drift_60s():
    """The pendulum with its length held at the stop conserves energy itself (no muscle work)."""
    _, rec = episode("pendulum", "none", 60.0)
    e_swing = _swing_energy("pendulum", {})
    drift = abs(rec.energy[-1] - rec.energy[0]) / e_swing
    assert drift < ENERGY_TOL


def _period(rec) -> float:
    """Mean period from interpolated upward zero crossings of theta, s."""
    th, t = rec.theta, rec.t
    idx = np.flatnonzero((th[:-1] < 0) & (th[1:] >= 0))
    tc = t[idx] - th[idx] * (t[idx + 1] - t[idx]) / (th[idx + 1] - th[idx])
    return float(np.diff(tc).mean())


@pytest.mark.parametrize("theta0_deg", [10, 30, 60, 90])
def test_pendulum_period_exact(theta0_deg):
    """Period against T = 4 sqrt(l/g) K(sin^2(theta0/2)), relative tolerance 1e-3."""
    over = {"sim.theta0_deg": str(theta0_deg), "sim.control_hz": "240"}
    _, rec = episode("pendulum", "none", 25.0, **over)
    length = load_params("pendulum").pendulum.l_stand
    exact = 4 * math.sqrt(length / G) * ellipk(math.sin(math.radians(theta0_deg) / 2) ** 2)
    assert _period(rec) == pytest.approx(exact, rel=1e-3)


def test_two_runs_bit_identical():
    _, a = episode("standing", "heuristic", 5.0)
    _, b = episode("standing", "heuristic", 5.0)
    for name in ("theta", "theta_dot", "energy", "q", "tau", "work"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name


def test_save_restore_bit_identical():
    params = load_params("seated")
    with SwingWorld(params) as world:
        world.save()
        ctrl = make_controller("heuristic", world)
        a = run_episode(world, ctrl, 3.0)
        world.restore()
        b = run_episode(world, ctrl, 3.0)
    assert np.array_equal(a.theta, b.theta) and np.array_equal(a.work, b.work)


def test_heuristic_pumps_standing_from_10_deg():
    _, rec = episode("standing", "heuristic", 30.0)
    peaks = np.degrees(np.abs(half_cycle_peaks(rec.theta)))
    assert rec.ok
    assert peaks[-4:].max() > 3 * 10.0, peaks


def test_heuristic_pumps_seated_from_rest():
    _, rec = episode("seated", "heuristic", 30.0, **{"sim.theta0_deg": "0"})
    peaks = np.degrees(np.abs(half_cycle_peaks(rec.theta)))
    assert rec.ok
    assert peaks[-4:].max() > 10.0, peaks


def test_bangbang_pumps_pendulum():
    _, rec = episode("pendulum", "bangbang", 10.0)
    peaks = np.degrees(np.abs(half_cycle_peaks(rec.theta)))
    assert peaks[:5].max() > 3 * 10.0, peaks


def test_pendulum_at_rest_cannot_pump():
    """A variable-length pendulum started at exactly 0 stays there, whatever it does."""
    _, rec = episode("pendulum", "bangbang", 10.0, **{"sim.theta0_deg": "0"})
    assert np.max(np.abs(rec.theta)) < 1e-9


def test_chain_hinge_bends():
    """A chain is not a rod: its hinge angle moves when the rider pumps."""
    params = load_params("standing", overrides={"swing.kind": "chain"})
    with SwingWorld(params) as world:
        ctrl = make_controller("heuristic", world)
        run_episode(world, ctrl, 5.0, energy=False)
        assert abs(world.all_joint_angles()["chain_2"]) > 1e-4


def test_work_matches_energy_without_stops():
    """Smooth torques in the pendulum (stops not reached): work equals the energy change (2 %)."""
    params = load_params("pendulum", overrides={"sim.control_mode": "torque", "pendulum.flywheel": "true"})
    with SwingWorld(params) as world:
        e0 = world.energy()
        work = 0.0
        for k in range(600):
            a = np.array([-1.0, math.sin(k / 20.0)])  # length held on its stop, flywheel driven
            _, w, _, _ = world.step(a)
            work += w.sum()
        de = world.energy() - e0
    assert work != 0.0
    assert de == pytest.approx(work, rel=0.02, abs=0.5)


def _standing_theta(**over: str) -> np.ndarray:
    with SwingWorld(load_params("standing", overrides=over)) as w:
        w.reset(math.radians(10))
        return run_episode(w, make_controller("heuristic", w), 1.0, energy=False).theta


def test_solver_settings_defaults_and_reach_the_solver():
    """The standing rider's hand loop runs 25 solver iterations, the others 100; PyBullet's residual 1e-7 is the
    default (stated explicitly, the same motion) and a looser residual changes the motion (it reaches Bullet)."""
    assert load_params("standing").sim.solver_iterations == 25
    assert load_params("seated").sim.solver_iterations == 100 == load_params("pendulum").sim.solver_iterations
    assert load_params("standing").sim.solver_residual == 1e-7
    base = _standing_theta()
    assert np.array_equal(base, _standing_theta(**{"sim.solver_residual": "1e-7"}))
    assert not np.array_equal(base, _standing_theta(**{"sim.solver_residual": "1e-2"}))
    assert not np.array_equal(base, _standing_theta(**{"sim.solver_iterations": "100"}))
