"""Implicit muscles: the joint servos run inside PyBullet, Python runs once per control step.

``sim.muscles = bullet`` (default). Each actuated joint is a PyBullet
POSITION_CONTROL motor, which Bullet solves as a velocity constraint with a
force cap at every physics step (btMultiBodyJointMotor): it asks for the joint
rate

    v* = v_ref + (q_ref - q) / tau          (first-order servo, time constant tau s)

and gets it with whatever torque |T| <= T_max that takes, computed implicitly
with the whole body's inertia. So the muscle is stable at any physics step
below tau (``MAX_STEP_OVER_TAU``), approaches its target exponentially
(slowing before it instead of slamming into it), holds a posture without
the ringing of a stiff explicit PD, and saturates at its torque cap. q_ref
moves toward the commanded target at no more than the muscle's speed (the
same rate limit as ``sim.muscles = python``); targets sit inside the joint
range. The control step's physics steps run inside one ``stepSimulation``
(``numSubSteps``): measured bit-identical to calling it once per physics step,
except that Bullet caps the motor impulse at force x control step, so the cap
sent is T_max / substeps, and ``appliedJointMotorTorque`` reports the last
physics step's impulse / control step, i.e. the torque / substeps (both
corrected here).

Work. PyBullet reports only the last physics step's torque T_n, and Python
sees the state only at the ends of the control step. The work of the step is
taken as

    W = T_n * (q_end - q_start + (v_start - v_end) * dt / 2),

which is the exact trapezoid sum_i T (v_i + v_{i+1}) / 2 dt over the physics
steps (semi-implicit Euler: q_{i+1} = q_i + v_{i+1} dt) when the torque is
constant over the control step (a saturated muscle, or a held posture). How
exact it is overall is measured by the energy-balance checks of
``swingbullet validate`` (``energy_*``) and by ``tools/bench.py --work-error``
against the per-physics-step sum. The seed's explicit PD stays as
``sim.muscles = python`` (swingbullet.world) for validation and comparison.

Source of the servo law: the velocity-constraint motor of Featherstone
multibodies in Bullet (Coumans, Bullet Physics SDK, btMultiBodyJointMotor);
a first-order position servo with a torque limit is the "rate-limited PD with
a torque limit" joint-level muscle of e.g. Anderson & Pandy 2001 (J. Biomech.
Eng. 123, 381) simplified to one time constant.
"""

from __future__ import annotations

import math

import numpy as np

from ._bullet import BulletClient, pb
from .errors import UserError

MODELS = ("bullet", "python")
MAX_STEP_OVER_TAU = 0.5  # physics step / servo time constant above which the servo is refused (stable < 1)


def check_rate(physics_hz: float, tau: float, what: str) -> None:
    """UserError when the physics step is too coarse for a servo of time constant ``tau`` s."""
    if tau <= 0:
        raise UserError(f"{what} must be > 0 s, got {tau:g}")
    if 1.0 / physics_hz > MAX_STEP_OVER_TAU * tau:
        need = 1.0 / (MAX_STEP_OVER_TAU * tau)
        raise UserError(f"sim.physics_hz = {physics_hz:g} is too coarse for the implicit muscles ({what} = "
                        f"{tau:g} s needs a physics step under {MAX_STEP_OVER_TAU:g} tau): raise sim.physics_hz "
                        f"to at least {math.ceil(need):g}, or {what}, or use sim.muscles = python")


class ImplicitMuscles:
    """The muscles of one world: targets -> PyBullet motors; one ``stepSimulation`` per control step.

    Arrays are in the world's actuated-joint order. ``read`` lists the joints whose
    state is read after each step (actuated first, then the pivot and friction
    joints, as ``SwingWorld``); ``fric`` gives (position in ``read``, cap N m) of
    the dry-friction velocity motors.
    """

    def __init__(self, client: BulletClient, body: int, jidx: list[int], read: list[int], cap: np.ndarray,
                 tau: np.ndarray, speed: np.ndarray, substeps: int, dt: float, pd_mask: np.ndarray,
                 limp: np.ndarray, fric: list[tuple[int, float]], pivot_pos: int, viscous: float,
                 exact_work: bool = False) -> None:
        self._c = client
        self._body = body
        self._jidx = list(jidx)
        self._read = list(read)
        self._n = len(jidx)
        self._cap = np.asarray(cap, dtype=float)
        self._sub = int(substeps)
        self._dt = float(dt)
        self._T = self._dt * self._sub
        self._gain = (self._dt / np.asarray(tau, dtype=float)).tolist()  # Bullet positionGain = dt / tau
        self._step_ref = np.asarray(speed, dtype=float) * self._T  # largest q_ref change per control step
        self._pd = np.asarray(pd_mask, dtype=bool)
        self._limp = np.asarray(limp, dtype=bool)
        self._servo = [self._jidx[k] for k in range(self._n) if self._pd[k]]
        self._servo_k = [k for k in range(self._n) if self._pd[k]]
        self._torque = [self._jidx[k] for k in range(self._n) if not self._pd[k] and not self._limp[k]]
        self._torque_k = [k for k in range(self._n) if not self._pd[k] and not self._limp[k]]
        self._limp_j = [self._jidx[k] for k in range(self._n) if self._limp[k]]
        self._fric = fric
        self._pivot_pos = pivot_pos
        self._viscous = float(viscous)
        # exact_work: one stepSimulation per physics step and the work summed per physics step (the same
        # motion, measured bit-identical; for measuring the error of the control-step work rule)
        self.exact_work = bool(exact_work)
        self._div = 1 if self.exact_work else self._sub  # Bullet caps the motor impulse at force x its time step
        self._servo_cap = [float(self._cap[k]) / self._div for k in self._servo_k]
        self.ref = np.zeros(self._n)
        self.states = None  # joint states of ``read`` after the last step

    def configure(self) -> None:
        """Physics engine: one ``stepSimulation`` = one control step of ``substeps`` physics steps."""
        if self.exact_work:
            self._c.setPhysicsEngineParameter(fixedTimeStep=self._dt, numSubSteps=0)
        else:
            self._c.setPhysicsEngineParameter(fixedTimeStep=self._T, numSubSteps=self._sub)
        if self._limp_j:  # ragdoll: motors off
            self._c.setJointMotorControlArray(self._body, self._limp_j, pb.VELOCITY_CONTROL,
                                              targetVelocities=[0.0] * len(self._limp_j),
                                              forces=[0.0] * len(self._limp_j))

    def send_friction(self) -> None:
        for j, tau_f in ((self._read[k], f) for k, f in self._fric_caps()):
            self._c.setJointMotorControl2(self._body, j, pb.VELOCITY_CONTROL, targetVelocity=0.0,
                                          force=tau_f / self._div)

    def _fric_caps(self) -> list[tuple[int, float]]:
        return [(k, f) for k, f in self._fric]

    def reset(self, target: np.ndarray) -> None:
        """Start a new episode holding ``target`` (the reference jumps there)."""
        self.ref = np.array(target, dtype=float)
        self._send(self.ref, np.zeros(self._n), np.zeros(self._n))
        self.send_friction()
        self.states = self._c.getJointStates(self._body, self._read)

    def _send(self, pos: np.ndarray, vel: np.ndarray, direct: np.ndarray) -> None:
        c, b = self._c, self._body
        if self._servo:
            k = self._servo_k
            c.setJointMotorControlArray(b, self._servo, pb.POSITION_CONTROL,
                                        targetPositions=[float(pos[i]) for i in k],
                                        targetVelocities=[float(vel[i]) for i in k],
                                        forces=self._servo_cap, positionGains=[self._gain[i] for i in k],
                                        velocityGains=[1.0] * len(k))
        if self._torque:
            c.setJointMotorControlArray(b, self._torque, pb.TORQUE_CONTROL,
                                        forces=[float(direct[i]) for i in self._torque_k])

    def step(self, target: np.ndarray, direct: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """One control step toward ``target`` (torque-mode joints: ``direct`` N m / N).

        Returns (mean torque per joint, work per joint J, integral of torque^2 dt,
        friction work J), as ``SwingWorld.step``.
        """
        c, b, n, sub, dt, T = self._c, self._body, self._n, self._sub, self._dt, self._T
        dr = np.clip(target - self.ref, -self._step_ref, self._step_ref)
        # the servo follows the reference's mid-step position at its rate (no lag, no lead on average)
        self._send(self.ref + 0.5 * dr, dr / T, direct)
        self.ref = self.ref + dr
        before = self.states
        if self._viscous > 0:  # explicit at the control step: -c v of the step's start
            tv = -self._viscous * before[self._pivot_pos][1]
            c.setJointMotorControl2(b, self._read[self._pivot_pos], pb.TORQUE_CONTROL, force=tv)
        if self.exact_work:
            return self._step_exact(direct, before, tv if self._viscous > 0 else 0.0)
        c.stepSimulation()
        after = self.states = c.getJointStates(b, self._read)
        tau = np.zeros(n)
        work = np.zeros(n)
        for k in range(n):
            s0, s1 = before[k], after[k]
            t = s1[3] * sub if self._pd[k] else (0.0 if self._limp[k] else float(direct[k]))
            tau[k] = t
            work[k] = t * ((s1[0] - s0[0]) + (s0[1] - s1[1]) * 0.5 * dt)
        fwork = 0.0
        for k, _ in self._fric:
            s0, s1 = before[k], after[k]
            fwork += s1[3] * sub * ((s1[0] - s0[0]) + (s0[1] - s1[1]) * 0.5 * dt)
        if self._viscous > 0:
            s0, s1 = before[self._pivot_pos], after[self._pivot_pos]
            fwork += tv * ((s1[0] - s0[0]) + (s0[1] - s1[1]) * 0.5 * dt)
        return tau, work, tau * tau * T, fwork

    def _step_exact(self, direct: np.ndarray, before, tv: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """The control step as ``substeps`` stepSimulation calls, work summed per physics step (trapezoid)."""
        c, b, n, dt = self._c, self._body, self._n, self._dt
        tau_sum, work, tau_sq = np.zeros(n), np.zeros(n), np.zeros(n)
        fwork = 0.0
        forces = [float(direct[i]) for i in self._torque_k]
        pivot = self._read[self._pivot_pos]
        for i in range(self._sub):
            if i > 0:  # TORQUE_CONTROL lasts one stepSimulation
                if self._torque:
                    c.setJointMotorControlArray(b, self._torque, pb.TORQUE_CONTROL, forces=forces)
                if self._viscous > 0:
                    tv = -self._viscous * before[self._pivot_pos][1]
                    c.setJointMotorControl2(b, pivot, pb.TORQUE_CONTROL, force=tv)
            c.stepSimulation()
            after = c.getJointStates(b, self._read)
            for k in range(n):
                t = after[k][3] if self._pd[k] else (0.0 if self._limp[k] else float(direct[k]))
                tau_sum[k] += t
                tau_sq[k] += t * t * dt
                work[k] += t * 0.5 * (before[k][1] + after[k][1]) * dt
            for k, _ in self._fric:
                fwork += after[k][3] * 0.5 * (before[k][1] + after[k][1]) * dt
            if self._viscous > 0:
                p = self._pivot_pos
                fwork += tv * 0.5 * (before[p][1] + after[p][1]) * dt
            before = after
        self.states = before
        return tau_sum / self._sub, work, tau_sq, fwork
