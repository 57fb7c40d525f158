"""The muscles of a world: a PD law with torque caps, applied by us every physics step.

Every physics step the PD law turns targets into torques from the state after
the previous step, applied with TORQUE_CONTROL (so the commanded torque is the
applied torque, and is logged). The target moves toward the commanded one no
faster than the muscle speed. Dry friction is a velocity motor with target 0
and the friction torque as its cap; viscous pivot friction a torque. Part of
the physics layer: it holds PyBullet joint indices that :class:`~.world.SwingWorld`
gives it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._bullet import BulletClient, pb


@dataclass(frozen=True)
class MuscleLayout:
    """Where the muscle loop reads and writes (PyBullet indices) and its per-joint constants.

    jidx: actuated joint indices; read: joints whose state the loop reads (actuated,
    then the pivot, then friction joints); pivot / pivot_pos: the pivot's index and
    its position in ``read``; fric: (joint index, dry friction torque N m) pairs;
    fric_pos: their positions in ``read``; viscous: pivot viscous friction, N m s/rad;
    kp, kd, cap: per actuated joint, N m/rad, N m s/rad, N m (N for a prismatic joint);
    ref_step: per joint, how far the PD target moves per physics step, rad (m);
    pd_joint: joint follows the PD law (else the direct torque); limp: muscle off.
    tlo, thi: target range per joint (the action's -1 and +1).
    """
    jidx: list[int]
    read: list[int]
    pivot: int
    pivot_pos: int
    fric: list[tuple[int, float]]
    fric_pos: list[int]
    viscous: float
    kp: list[float]
    kd: list[float]
    cap: list[float]
    ref_step: list[float]
    pd_joint: list[bool]
    limp: list[bool]
    tlo: np.ndarray
    thi: np.ndarray


class PDMuscles:
    """The muscles of one body: ``set_action`` then ``step`` (``substeps`` physics steps of ``dt`` s)."""

    def __init__(self, client: BulletClient, body: int, layout: MuscleLayout, substeps: int, dt: float) -> None:
        self._client = client
        self._body = body
        self.layout = layout
        self.substeps = substeps
        self.dt = dt
        self._cap = np.array(layout.cap)
        self.target = np.zeros(len(layout.jidx))
        self._direct = np.zeros(len(layout.jidx))
        self._ref = self.target.copy()
        self.last_rates: list[float] = []
        self.last_damping_work = np.zeros(len(layout.jidx))  # J per joint, the last step's

    def set_action(self, action: np.ndarray) -> None:
        """Turn an action into PD targets (target mode) or torque commands (torque mode)."""
        lay = self.layout
        a = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
        self.target = lay.tlo + (a + 1.0) * 0.5 * (lay.thi - lay.tlo)
        self._direct = a * self._cap  # torque-mode command, N m (N)

    def hold(self, action: np.ndarray) -> None:
        """After a reset: aim at ``action`` with the moving target already there, friction re-sent."""
        self.set_action(action)
        self._ref = self.target.copy()
        self.send_friction()

    def send_friction(self) -> None:
        for j, tau_f in self.layout.fric:
            self._client.setJointMotorControl2(self._body, j, pb.VELOCITY_CONTROL, targetVelocity=0.0, force=tau_f)

    def step(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """Advance ``substeps`` physics steps. Returns (mean torque per joint, work per joint,
        integral of torque^2 dt, friction work) in N m (N), J, N^2 m^2 s, J; the work of
        the PD damping part is kept in ``last_damping_work`` (J per joint).

        Work is tau * (v_before + v_after) / 2 * dt per physics step, which matches the
        energy change; post-step velocity alone overestimates it by ~8 %.
        """
        c = self._client
        cid = c._client  # pybullet called directly, as the implicit muscles do (BulletClient: ~1 us a call)
        get_states, set_array, step_sim = pb.getJointStates, pb.setJointMotorControlArray, pb.stepSimulation
        lay = self.layout
        nj = len(lay.jidx)
        dt = self.dt
        body, read, jidx = self._body, lay.read, lay.jidx
        fric = lay.fric_pos
        visc, pivot_k, pivot = lay.viscous, lay.pivot_pos, lay.pivot
        # Plain Python floats: for 1-5 joints this loop is several times faster than numpy.
        kp, kd, cap, rstep, pd_joint, limp = lay.kp, lay.kd, lay.cap, lay.ref_step, lay.pd_joint, lay.limp
        target = self.target.tolist()
        direct = [0.0 if limp[k] else float(self._direct[k]) for k in range(nj)]
        ref = self._ref.tolist()
        inv_dt = 1.0 / dt
        states = get_states(body, read, cid)
        q = [s[0] for s in states[:nj]]
        v_before = [s[1] for s in states]
        tau_sum = [0.0] * nj
        work = [0.0] * nj
        tau_sq = [0.0] * nj
        dwork = [0.0] * nj  # work of the damping part kd (ref rate - v) of each PD torque, J
        tau_d = [0.0] * nj
        fwork = 0.0
        torque_mode = pb.TORQUE_CONTROL
        tau = [0.0] * nj
        joints = range(nj)
        for _ in range(self.substeps):
            for k in joints:
                if pd_joint[k]:
                    r0 = ref[k]
                    dr = target[k] - r0
                    lim = rstep[k]
                    dr = lim if dr > lim else (-lim if dr < -lim else dr)
                    ref[k] = r0 + dr
                    d = kd[k] * (dr * inv_dt - v_before[k])
                    t = kp[k] * (ref[k] - q[k]) + d
                else:
                    t = direct[k]
                    d = 0.0
                m = cap[k]
                if t > m or t < -m:  # capped: both PD parts scale down together
                    d *= m / abs(t)
                    t = m if t > m else -m
                tau[k] = t
                tau_d[k] = d
            set_array(body, jidx, torque_mode, forces=tau, physicsClientId=cid)
            if visc > 0:
                tv = -visc * v_before[pivot_k]
                c.setJointMotorControl2(body, pivot, torque_mode, force=tv)
            step_sim(cid)
            states = get_states(body, read, cid)
            v_after = [s[1] for s in states]
            for k in joints:
                t = tau[k]
                vm = 0.5 * (v_before[k] + v_after[k]) * dt
                work[k] += t * vm
                dwork[k] += tau_d[k] * vm
                tau_sum[k] += t
                tau_sq[k] += t * t * dt
                q[k] = states[k][0]
            if visc > 0:
                fwork += tv * 0.5 * (v_before[pivot_k] + v_after[pivot_k]) * dt
            for k in fric:
                fwork += states[k][3] * 0.5 * (v_before[k] + v_after[k]) * dt
            v_before = v_after
        self._ref = np.array(ref)
        self.last_rates = v_before
        self.last_damping_work = np.array(dwork)
        tau_sum_a = np.array(tau_sum)
        work_a, tau_sq_a = np.array(work), np.array(tau_sq)
        return tau_sum_a / self.substeps, work_a, tau_sq_a, fwork
