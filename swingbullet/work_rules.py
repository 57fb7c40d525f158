"""How the implicit muscles log a control step's work (``sim.work_rule``), and what each rule costs.

PyBullet reports a servo's torque only for the last physics step of a ``stepSimulation`` call
(``appliedJointMotorTorque``), and Python sees the joint states only between calls. Three rules:

``physics`` (exact, the reference): one ``stepSimulation`` per physics step, the joint states read
after each, work summed as the trapezoid ``sum_i T_i (v_i-1 + v_i) / 2 dt`` (with semi-implicit
Euler, q_i = q_i-1 + v_i dt, this is the work that balances the energy change: Coumans, Bullet
Physics SDK, btMultiBodyDynamicsWorld; checked by ``swingbullet validate``'s ``energy_*`` rows).

``control``: one ``stepSimulation`` per control step (``numSubSteps``), the step's last torque times
the step's exact trapezoid displacement ``q_end - q_start + (v_start - v_end) dt / 2``. Exact only
while the torque is constant over the control step. Held still it passes the energy rows, but a
pumping rider's torque switches within a step (a servo saturated at its cap for 15 physics steps
and reversed in the 16th), so the work is wrong by kJ (``tools/bench.py --work-error``): kept for
comparison only.

``hold``: the exact loop, except in a control step in which every muscle *holds*: its servo is sent
the same target and rate as in the step before (the reference at rest, so the servo's drive has no
jump at the step's start), the joint is slower than ``HOLD_RATE``, its last torque below
``HOLD_TORQUE_SHARE`` of its cap and within ``HOLD_DRIFT_SHARE`` of its cap of the step before's mean
(the torque smooth, not swinging with a load that changed elsewhere in the body). Such a step runs as one ``stepSimulation`` with ``numSubSteps``
and its torque is taken linear in time between the last physics step's torque before it, T_0, and
the step's last one, T_S (:func:`linear_torque_step`); the motion is bit-identical to the exact
loop (power-of-two substeps only: otherwise every step is exact, see :mod:`.muscles`). How exact it
is: ``tools/bench.py --work-error`` (pumping, against ``physics``) and the ``energy_*`` rows.
"""

from __future__ import annotations

from ._bullet import pb

WORK_RULES = ("physics", "control", "hold")
HOLD_RATE = 0.05  # rad/s (m/s): a holding joint moves slower than this at the step's start
HOLD_TORQUE_SHARE = 0.5  # a holding servo's last torque is below this share of its cap (far from saturating)
HOLD_DRIFT_SHARE = 0.02  # ... and within this share of its cap of the last control step's mean (a smooth torque)


def is_power_of_two(n: int) -> bool:
    """True for 1, 2, 4, 8, ...: substeps whose numSubSteps motion is bit-identical to one call per step."""
    return n >= 1 and n & (n - 1) == 0


def linear_torque_step(t0: float, t1: float, dq: float, v0: float, v1: float, sub: int,
                       dt: float) -> tuple[float, float, float]:
    """A held control step of ``sub`` physics steps of ``dt`` s: (mean torque, work J, integral tau^2 dt).

    The torque is taken linear over the step's physics steps i = 1..sub, T_i = T_0 + (T_S - T_0) i / sub
    (``t0`` the torque of the physics step before, ``t1`` the step's last, N m or N); the work is its mean
    times the exact trapezoid displacement ``dq + (v0 - v1) dt / 2`` (rad or m; ``v0``/``v1`` the rates at the
    step's ends), the integral of tau^2 the exact sum of the linear torques' squares times dt.
    """
    b = (t1 - t0) / sub
    s1 = sub * (sub + 1) * 0.5  # sum of i
    s2 = sub * (sub + 1) * (2 * sub + 1) / 6.0  # sum of i^2
    mean = t0 + b * s1 / sub
    work = mean * (dq + (v0 - v1) * 0.5 * dt)
    tau_sq = (sub * t0 * t0 + 2.0 * t0 * b * s1 + b * b * s2) * dt
    return mean, work, tau_sq


class WorkRuleSteps:
    """The control steps of the inexact rules, as methods of :class:`.muscles.ImplicitMuscles` (its state)."""

    def _step_control(self, direct: list[float]) -> tuple[list[float], list[float], list[float], float]:
        n, sub, dt, T = self._n, self._sub, self._dt, self._T
        before = self.states
        tv = 0.0
        if self._viscous > 0:  # explicit at the control step: -c v of the step's start
            tv = -self._viscous * before[self._pivot_pos][1]
            self._set_one(self._read[self._pivot_pos], pb.TORQUE_CONTROL, force=tv)
        self._step_sim()
        after = self.states = self._get_states()

        def w(k: int, t: float) -> float:
            s0, s1 = before[k], after[k]
            return t * ((s1[0] - s0[0]) + (s0[1] - s1[1]) * 0.5 * dt)
        kind = self._kind
        tau = [after[k][3] * sub if kind[k] == 0 else (direct[k] if kind[k] == 1 else 0.0) for k in range(n)]
        work = [w(k, tau[k]) for k in range(n)]
        fwork = sum(w(k, after[k][3] * sub) for k, _ in self._fric) + (w(self._pivot_pos, tv) if tv else 0.0)
        return tau, work, [t * t * T for t in tau], fwork

    def _step_held(self) -> tuple[list[float], list[float], list[float], float]:
        """A control step in which every servo holds: one stepSimulation with numSubSteps (bit-identical
        motion), the torque linear between the last physics step's before it and this step's last."""
        before = self.states
        self._engine_held()
        self._step_sim()
        self._engine_exact()
        after = self.states = self._get_states()
        n, sub, dt = self._n, self._sub, self._dt
        tau_mean, work, tau_sq = [0.0] * n, [0.0] * n, [0.0] * n
        for k in self._servo_k:
            s0, s1 = before[k], after[k]
            t1 = s1[3]  # the engine is back at dt: PyBullet reports the last substep's impulse / dt
            tau_mean[k], work[k], tau_sq[k] = linear_torque_step(self._tau_last[k], t1, s1[0] - s0[0], s0[1], s1[1],
                                                                 sub, dt)
            self._tau_last[k] = t1
        self._tau_mean = tau_mean
        self.held_steps += 1
        return tau_mean, work, tau_sq, 0.0
