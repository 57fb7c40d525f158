"""Implicit muscles: the joint servos run inside PyBullet, Python runs once per control step.

``sim.muscles = bullet`` (default). Each actuated joint is a PyBullet POSITION_CONTROL motor, a first-order
servo with a torque cap that Bullet solves implicitly at every physics step (the law, its stability rule and
its eccentric cap: :mod:`.servo_law`). Its reference q_ref moves toward the commanded target at no more than
the muscle's speed (:mod:`.servo_reference`, the same rate limit as ``sim.muscles = python``); targets sit
inside the joint range. The control step's physics steps run inside one ``stepSimulation``
(``numSubSteps``): measured bit-identical to calling it once per physics step when the substeps are a power
of two (240, 480, 960 Hz at 60 Hz control; at 300 Hz, 5 substeps, the two agree to rounding, 1e-14 rad over
3 s, since cap / 5 x control step and cap x physics step round differently), except that Bullet caps the
motor impulse at force x control step, so the cap sent is T_max / substeps, and ``appliedJointMotorTorque``
reports the last physics step's impulse / control step, i.e. the torque / substeps (both corrected here).

Work: ``sim.work_rule`` (:mod:`.work_rules`): ``physics`` sums it per physics step (exact),
``hold`` too except in control steps in which every muscle holds still (one ``stepSimulation``
then), ``control`` from each control step's last torque (wrong while pumping; for comparison).
The report's explicit PD stays as ``sim.muscles = python`` (swingbullet.world) for validation
and comparison.
"""

from __future__ import annotations

import struct
from functools import partial
from typing import TYPE_CHECKING

import numpy as np

from ._bullet import BulletClient, pb
from .servo_law import ECC_RAMP, position_gain
from .servo_reference import ServoReference
from .work_rules import HOLD_DRIFT_SHARE, HOLD_RATE, HOLD_TORQUE_SHARE, WorkRuleSteps, is_power_of_two

if TYPE_CHECKING:
    from .hand_loop import LoopCoupling

MODELS = ("bullet", "python")


class ImplicitMuscles(ServoReference, WorkRuleSteps):
    """The muscles of one world: targets -> PyBullet motors, Python once per control step.

    Arrays are in the world's actuated-joint order. ``read`` lists the joints whose
    state is read after each step (actuated first, then the pivot and friction
    joints, as ``SwingWorld``); ``fric`` gives (position in ``read``, cap N m) of
    the dry-friction velocity motors. ``exact_work`` (``sim.work_rule = physics``):
    one ``stepSimulation`` per physics step with the work summed per physics step
    (the same motion: bit-identical for power-of-two substeps, else to rounding); otherwise one per control step
    (``numSubSteps``) with the control-step work rule. ``hold`` (with ``exact_work``, ``sim.work_rule = hold``):
    a control step in which every servo holds (:mod:`.work_rules`) runs as one ``numSubSteps`` call.
    """

    def __init__(self, client: BulletClient, body: int, jidx: list[int], read: list[int], cap: np.ndarray,
                 tau: np.ndarray, speed: np.ndarray, accel: np.ndarray, substeps: int, dt: float,
                 pd_mask: np.ndarray, limp: np.ndarray, fric: list[tuple[int, float]], pivot_pos: int,
                 viscous: float, exact_work: bool = True, eccentric: np.ndarray | None = None,
                 coupling: "LoopCoupling | None" = None, hold: bool = False) -> None:
        self._c = client
        # the standing rider's hand loop (swingbullet.hand_loop): leaders move in step, followers follow them
        self._coupling = coupling
        self._leaders = list(coupling.leaders) if coupling is not None else []
        self._followers = list(coupling.followers) if coupling is not None else []
        self._body = body
        self._jidx = list(jidx)
        self._read = list(read)
        n = self._n = len(jidx)
        self._sub = int(substeps)
        self._dt = float(dt)
        self._T = self._dt * self._sub
        self._gain = [position_gain(self._dt, t) for t in tau]  # Bullet positionGain per joint
        self._vmax = [float(v) for v in speed]  # rad/s (m/s): muscle speed
        self._amax = [float(a) for a in accel]  # rad/s^2 (m/s^2): how fast the muscle speeds up / slows down
        pd = [bool(x) for x in pd_mask]
        lp = [bool(x) for x in limp]
        self._kind = [0 if pd[k] else (2 if lp[k] else 1) for k in range(n)]  # 0 servo, 1 torque, 2 limp
        self._servo_k = [k for k in range(n) if self._kind[k] == 0]
        self._servo = [self._jidx[k] for k in self._servo_k]
        self._torque_k = [k for k in range(n) if self._kind[k] == 1]
        self._torque = [self._jidx[k] for k in self._torque_k]
        self._limp_j = [self._jidx[k] for k in range(n) if self._kind[k] == 2]
        self._fric = list(fric)
        self._pivot_pos = pivot_pos
        self._viscous = float(viscous)
        self.exact_work = bool(exact_work)
        self._div = 1 if self.exact_work else self._sub  # Bullet caps the motor impulse at force x its time step
        self._servo_cap = [float(cap[k]) / self._div for k in self._servo_k]
        self._servo_gain = [self._gain[k] for k in self._servo_k]
        ecc = [1.0] * n if eccentric is None or len(eccentric) == 0 else [float(e) for e in eccentric]
        self._servo_ecc = [ecc[k] - 1.0 for k in self._servo_k]  # extra share of the cap when braking
        self._any_ecc = any(e != 0.0 for e in self._servo_ecc)
        self._servo_tau = [float(tau[k]) for k in self._servo_k]
        self._ecc_rows = list(zip(self._servo_k, self._servo_cap, self._servo_ecc, self._servo_tau))
        self._all_servo = len(self._servo_k) == n  # the servo joints are all joints, in order
        self._ones = [1.0] * len(self._servo_k)
        self._pack = struct.Struct(f"{2 * len(self._servo_k)}d").pack  # servo targets and rates as bytes
        self._sent: bytes | None = None  # the symmetric-cap servo targets the motors hold (None: unknown)
        self.ref = [0.0] * n
        self.ref_rate = [0.0] * n
        self.states = None  # joint states of ``read`` after the last step
        # The hot loop calls pybullet directly (BulletClient.__getattr__ builds a partial per call: ~1 us each).
        self._cid = cid = client._client
        self._step_sim = partial(pb.stepSimulation, physicsClientId=cid)
        self._get_states = partial(pb.getJointStates, body, self._read, physicsClientId=cid)
        # Between a control step's physics steps only the joints whose work is summed are read (the read
        # list's prefix: actuated, then the friction joints and the pivot when viscous); the last reads all.
        need = [n - 1] + [k for k, _ in self._fric] + ([pivot_pos] if self._viscous > 0 else [])
        self._work_read = self._read[:max(need + [0]) + 1]
        self._get_work_states = partial(pb.getJointStates, body, self._work_read, physicsClientId=cid)
        self._servos_only = not self._torque_k and not self._fric and not self._viscous > 0
        self._exact_servos = self.exact_work and self._servos_only
        self._set_torque = partial(pb.setJointMotorControlArray, body, self._torque, pb.TORQUE_CONTROL,
                                   physicsClientId=cid)
        self._set_one = partial(pb.setJointMotorControl2, body, physicsClientId=cid)
        # sim.work_rule = hold: only where numSubSteps moves the body bit-identically and only servos act
        self._hold = bool(hold and self.exact_work and self._sub > 1 and is_power_of_two(self._sub) and not self._torque
                          and not self._fric and not self._viscous > 0)
        self._engine_held = partial(pb.setPhysicsEngineParameter, fixedTimeStep=self._T, numSubSteps=self._sub,
                                    physicsClientId=cid)
        self._engine_exact = partial(pb.setPhysicsEngineParameter, fixedTimeStep=self._dt, numSubSteps=0,
                                     physicsClientId=cid)
        self._hold_cap = [HOLD_TORQUE_SHARE * c for c in self._servo_cap]
        self._hold_drift = [HOLD_DRIFT_SHARE * c for c in self._servo_cap]
        self._last_sent = None  # the servo targets and rates sent for the last control step (hold rule)
        self._tau_last = [0.0] * n  # torque of the last physics step per joint (hold rule), N m (N)
        self._tau_mean = [0.0] * n  # mean torque of the last control step per joint (hold rule), N m (N)
        self.held_steps = 0  # control steps run as one numSubSteps call since the last reset (hold rule)

    def configure(self) -> None:
        """Physics engine time step(s) and the ragdoll's motors off."""
        if self.exact_work:
            self._c.setPhysicsEngineParameter(fixedTimeStep=self._dt, numSubSteps=0)
        else:
            self._c.setPhysicsEngineParameter(fixedTimeStep=self._T, numSubSteps=self._sub)
        if self._limp_j:
            self._c.setJointMotorControlArray(self._body, self._limp_j, pb.VELOCITY_CONTROL,
                                              targetVelocities=[0.0] * len(self._limp_j),
                                              forces=[0.0] * len(self._limp_j))

    def send_friction(self) -> None:
        for k, tau_f in self._fric:
            self._c.setJointMotorControl2(self._body, self._read[k], pb.VELOCITY_CONTROL, targetVelocity=0.0,
                                          force=tau_f / self._div)

    def reset(self, target: np.ndarray) -> None:
        """Start a new episode holding ``target`` (the reference jumps there, at rest)."""
        self.ref = [float(x) for x in target]
        if self._coupling is not None:
            for k, v in zip(self._followers, self._coupling.follow(self.ref)):
                self.ref[k] = v
        self.ref_rate = [0.0] * self._n
        self.states = None  # the caps sent here are the isometric ones (no rate to brake yet)
        self._last_sent, self.held_steps, self._sent = None, 0, None
        self._send(self.ref, self.ref_rate, [0.0] * self._n)
        self.send_friction()
        self.states = self._get_states()

    def _send(self, pos: list[float], vel: list[float], direct: list[float]) -> None:
        """The servo motors' targets (positions, rates, caps) and the torque-mode commands, to PyBullet.

        Symmetric caps: servo targets the motors already hold (bit for bit, e.g. a reference at rest at its
        target, ~60 % of the heuristics' control steps) are not sent again: PyBullet keeps them between steps,
        so the physics is the same, without the ~1.5 us call. Eccentric caps change with the joint rates at
        nearly every step: always sent. A reset (:meth:`reset`) always sends (``restoreState`` forgets motor
        targets); torque-mode commands last one ``stepSimulation``: always sent.
        """
        if self._servo:
            braking = self._any_ecc and self.states is not None
            caps = self._braking_caps(pos, vel) if braking else self._servo_cap
            if not self._all_servo:  # (the caps index by joint: picked before)
                k = self._servo_k
                pos, vel = [pos[i] for i in k], [vel[i] for i in k]
            key = None if braking else self._pack(*pos, *vel)  # the bits: 0.0 and -0.0 are different targets
            if key is None or key != self._sent:
                self._sent = key
                pb.setJointMotorControlArray(self._body, self._servo, pb.POSITION_CONTROL, targetPositions=pos,
                                             targetVelocities=vel, forces=caps, positionGains=self._servo_gain,
                                             velocityGains=self._ones, physicsClientId=self._cid)
        if self._torque:
            self._set_torque(forces=[direct[i] for i in self._torque_k])

    def _braking_caps(self, pos: list[float], vel: list[float]) -> list[float]:
        """The servo joints' caps for this control step: raised by the eccentric ratio where the servo brakes.

        The servo asks for the rate v* = v_ref + (q_ref - q) / tau; it brakes when v* - v opposes the
        joint's rate v, judged from the state at the step's start (:mod:`.servo_law`). Where the
        cap binds the torque nearly always has the sign of v* - v (tests/test_muscles.py measures it).
        """
        out, st = [], self.states
        for k, cap, extra, tau in self._ecc_rows:
            if extra != 0.0:
                q, v = st[k][0], st[k][1]
                drive = vel[k] + (pos[k] - q) / tau - v
                if drive * v < 0.0:
                    cap *= 1.0 + extra * min(1.0, abs(v) / ECC_RAMP)
            out.append(cap)
        return out

    def step(self, target: list[float], direct: list[float]) -> tuple[list[float], list[float], list[float], float]:
        """One control step toward ``target`` (torque-mode joints: ``direct`` N m / N), plain float lists.

        Returns (mean torque per joint, work per joint J, integral of torque^2 dt,
        friction work J), as ``SwingWorld.step``, as lists.
        """
        if self.send(target, direct, self._hold):
            return self._step_held()
        if self._exact_servos:
            return self._step_exact_servos()
        if self.exact_work:
            return self._step_exact(direct)
        return self._step_control(direct)

    def send(self, target: list[float], direct: list[float], hold: bool = False) -> bool:
        """The first half of :meth:`step`: the reference advanced and the motors sent, no physics step.
        ``hold``: True (motors sent for one numSubSteps call) when every servo holds (:meth:`_holding`)."""
        # the servo follows the reference's mid-step position at its rate (no lag, no lead on average)
        if self._coupling is None:
            pos, vel = self._reference_step(target)
        else:
            ref, T = self.ref, self._T
            dr, pos = self._follow_step(self._advance_reference(target))
            vel = [d / T for d in dr]
            self.ref = [r + d for r, d in zip(ref, dr)]
        held = hold and self._holding(pos, vel)
        self._send(pos, vel, direct)  # (the impulse cap is force x the engine's step when the motor is sent)
        return held

    def _holding(self, pos: list[float], vel: list[float]) -> bool:
        """Hold rule (:mod:`.work_rules`): the servos are sent what they were sent for the last step, at rest,
        every servo joint slower than HOLD_RATE and its last torque below HOLD_TORQUE_SHARE of its cap."""
        sent = [pos[k] for k in self._servo_k]
        last, self._last_sent = self._last_sent, sent
        if last != sent or any(vel[k] != 0.0 for k in self._servo_k):
            return False
        st, tl, tm = self.states, self._tau_last, self._tau_mean
        return all(-HOLD_RATE < st[k][1] < HOLD_RATE and abs(tl[k]) < c and abs(tl[k] - tm[k]) < d
                   for k, c, d in zip(self._servo_k, self._hold_cap, self._hold_drift))

    def read_states(self) -> None:
        """After the caller stepped the client ``substeps`` times (a shared client's lockstep): the states."""
        self.states = pb.getJointStates(self._body, self._read, physicsClientId=self._cid)  # (no partial: ~0.3 us)

    @property
    def lockstep_ready(self) -> bool:
        """True when :meth:`send`, ``substeps`` x stepSimulation and :meth:`read_states` move the body as
        :meth:`step`: one physics step per stepSimulation, servo joints only, no friction motors."""
        return (self.exact_work and not self._torque and not self._limp_j and not self._fric
                and self._viscous == 0 and not self._any_ecc and self._coupling is None)

    def _step_exact(self, direct: list[float]) -> tuple[list[float], list[float], list[float], float]:
        """The control step as ``substeps`` stepSimulation calls, work summed per physics step (trapezoid).

        The hot loop of every evaluation: plain floats, pybullet called directly (the sums in the same
        order as before, so every number is bit-identical).
        """
        if self._servos_only:
            return self._step_exact_servos()
        n, dt = self._n, self._dt
        step_sim, get_work, last = self._step_sim, self._get_work_states, self._sub - 1
        servo_k, torque_k = self._servo_k, self._torque_k
        tau_sum, work, tau_sq = [0.0] * n, [0.0] * n, [0.0] * n
        fwork = 0.0
        set_torque, forces = (self._set_torque if self._torque else None), [direct[i] for i in torque_k]
        visc, pk = self._viscous, self._pivot_pos
        fric = [k for k, _ in self._fric]
        before = self.states
        half_dt = 0.5 * dt
        for i in range(self._sub):
            if i and set_torque is not None:  # TORQUE_CONTROL lasts one stepSimulation
                set_torque(forces=forces)
            if visc > 0:
                tv = -visc * before[pk][1]
                self._set_one(self._read[pk], pb.TORQUE_CONTROL, force=tv)
            step_sim()
            after = get_work() if i < last else self._get_states()
            for k in servo_k:
                t = after[k][3]
                tau_sum[k] += t
                tau_sq[k] += t * t * dt
                work[k] += t * (before[k][1] + after[k][1]) * half_dt
            for k in torque_k:
                t = direct[k]
                tau_sum[k] += t
                tau_sq[k] += t * t * dt
                work[k] += t * (before[k][1] + after[k][1]) * half_dt
            for k in fric:
                fwork += after[k][3] * (before[k][1] + after[k][1]) * half_dt
            if visc > 0:
                fwork += tv * (before[pk][1] + after[pk][1]) * half_dt
            before = after
        self.states = before
        sub = self._sub
        return [t / sub for t in tau_sum], work, tau_sq, fwork

    def _step_exact_servos(self) -> tuple[list[float], list[float], list[float], float]:
        """:meth:`_step_exact` when every driven joint is a servo and there is no friction (the defaults):
        the physics steps first, then the sums per joint over them, in the same order (bit-identical)."""
        step, get_work, body, cid = pb.stepSimulation, pb.getJointStates, self._body, self._cid
        sub, dt, first, work_read = self._sub, self._dt, self.states, self._work_read
        half_dt = 0.5 * dt
        # positional arguments, no partial (~0.05 us a call); stepSimulation returns None, so ``or`` reads
        seq = [step(cid) or get_work(body, work_read, cid) for _ in range(sub - 1)]
        step(cid)
        self.states = after = get_work(body, self._read, cid)
        seq.append(after)
        n = self._n
        tau_mean, work, tau_sq = [0.0] * n, [0.0] * n, [0.0] * n
        for k in self._servo_k:
            ts = tq = wk = 0.0
            v0 = first[k][1]
            for s in seq:
                _, v1, _, t = s[k]
                ts += t
                tq += t * t * dt
                wk += t * (v0 + v1) * half_dt
                v0 = v1
            tau_mean[k], work[k], tau_sq[k] = ts / sub, wk, tq
            self._tau_last[k] = t
        self._tau_mean = tau_mean
        return tau_mean, work, tau_sq, 0.0
