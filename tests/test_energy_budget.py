"""Energy budget: the terms add up to the energy gained, and the stop loss is what an impact loses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swingbullet.energy_budget import BUDGET_TERMS, energy_budget, cumulative_terms, stop_contacts
from swingbullet.episode import run_episode
from swingbullet.params import load_params
from swingbullet.recording import Recording
from swingbullet.world import SwingWorld


def synthetic(n: int = 100, hit: int = 50, loss: float = 10.0, drift: float = 0.01) -> Recording:
    """One joint moving at 1 rad/s into its upper stop (1 rad) at step ``hit``, resting there after.

    The muscle does 2 J per step; the energy follows the work exactly, except ``-loss`` J in the
    step that ends at the stop and ``drift`` J in every step that is not a stop contact.
    """
    dt = 0.01
    t = np.arange(n) * dt
    q = np.minimum(1.0, 1.0 - (hit - np.arange(n)) * dt).reshape(-1, 1)
    qd = np.where(np.arange(n) < hit, 1.0, 0.0).reshape(-1, 1)
    work = np.full((n, 1), 2.0)
    work[0] = 0.0
    de = work[1:, 0].copy()
    free = np.ones(n - 1, dtype=bool)
    free[hit - 2:hit] = False  # steps hit-2 -> hit-1 and hit-1 -> hit start within 1 deg of the stop
    de[free] += drift
    de[hit - 1] -= loss
    energy = np.concatenate([[100.0], 100.0 + np.cumsum(de)])
    damping = np.full((n, 1), -0.5)
    damping[0] = 0.0
    return Recording(t=t, theta=np.zeros(n), theta_dot=np.zeros(n), energy=energy, com_radius=np.full(n, 2.0),
                     joint_names=("knee",), joint_units=("rad",), q=q, qd=qd, target=np.full((n, 1), np.nan),
                     tau=np.zeros((n, 1)), work=work, tau_sq=np.zeros((n, 1)), friction_work=np.zeros(n),
                     action=np.zeros((n, 1)), meta={"joint_lower": [-1.0], "joint_upper": [1.0]},
                     pd_damping_work=damping)


def test_synthetic_impact_is_lost_in_stops():
    rec = synthetic()
    b = energy_budget(rec)
    n_free = 100 - 1 - 2
    assert b.terms["lost_in_stops"] == pytest.approx(-10.0 + 0.0)
    assert b.terms["integrator_residual"] == pytest.approx(0.01 * n_free)
    assert b.terms["muscle_positive_work"] == pytest.approx(2.0 * 99)
    assert b.gained == pytest.approx(sum(b.terms.values()), abs=1e-9)
    assert b.breakdown["pd_damping_work"] == pytest.approx(-0.5 * 99)
    assert b.breakdown["pd_spring_work"] + b.breakdown["pd_damping_work"] == pytest.approx(2.0 * 99)
    assert b.info["stop_contact_steps"] == 2
    cum = cumulative_terms(rec)
    for k in BUDGET_TERMS:
        assert cum[k][0] == 0.0 and cum[k][-1] == pytest.approx(b.terms[k])


def test_resting_on_a_stop_is_not_a_contact():
    q = np.ones((5, 1))
    assert not stop_contacts(q, np.zeros((5, 1)), np.array([-1.0]), np.array([1.0]), ("rad",)).any()
    assert stop_contacts(q, np.full((5, 1), 0.2), np.array([-1.0]), np.array([1.0]), ("rad",)).all()


def test_pendulum_bob_hitting_its_stop_loses_its_radial_kinetic_energy():
    """Known answer: a bob falling along a still, vertical rope into an inelastic stop loses m v^2 / 2."""
    # the python PD drives the bob into its stop at speed (the implicit muscles slow it before the stop)
    p = load_params("pendulum", overrides={"sim.theta0_deg": "0", "sim.physics_hz": "960",
                                           "sim.control_hz": "960", "sim.muscles": "python"})
    world = SwingWorld(p)
    try:
        world.reset(0.0)
        squat = world.action_for(world.posture("squat"))

        class Squat:
            def reset(self):
                pass

            def act(self, obs):
                return squat

        rec = run_episode(world, Squat(), 1.5)
        mass = world.rider_mass
    finally:
        world.close()
    b = energy_budget(rec)
    k = int(np.argmax(rec.q[:, 0] >= rec.meta["joint_upper"][0] - 1e-3))  # first sample at the stop
    v = float(rec.qd[k - 1, 0])  # the speed one physics step before it
    assert b.terms["lost_in_stops"] == pytest.approx(-0.5 * mass * v * v, rel=0.05)
    assert abs(b.terms["integrator_residual"]) < 0.01 * abs(b.terms["lost_in_stops"])
    assert b.gained == pytest.approx(sum(b.terms.values()), abs=1e-6)


def test_no_energy_channel_gives_nan():
    rec = synthetic()
    rec.energy = np.full(rec.t.size, np.nan)
    b = energy_budget(rec)
    assert all(math.isnan(v) for v in b.terms.values())
