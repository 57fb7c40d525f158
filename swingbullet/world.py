"""The physics layer: one PyBullet simulation of one swing model.

Only this module touches PyBullet indices and tuples; everything else asks it
by name (``swing_angle()``, ``joint_names``). One
``pybullet_utils.bullet_client.BulletClient`` per world, so worlds can live
side by side in one process. Measured PyBullet 3.2.7 traps are handled here
(see ../shared/DESIGN.md section 4): inertia from the URDF, default motors and
link damping off, split impulse off so joint limits hold under torque control,
links looked up by name, commanded torques logged by us.
"""

from __future__ import annotations

import hashlib
import logging
import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._bullet import BulletClient, connect, pb, quiet_native_output

from .constants import G
from .errors import SimulationBlowup, UserError
from .kinematics import PlanarKinematics
from .muscles import ImplicitMuscles
from .params import Params
from .posture import solve_seated_arms, solve_standing
from .urdf_builder import ModelGeometry, build

log = logging.getLogger(__name__)

_GRIP_MAX_FORCE = 1e6  # N, hand-on-rope constraint strength (effectively unbreakable)
_GRIP_BREAK = 0.05  # m, a hand further than this from its grip point means the loop came apart
_LIMIT_FORCE = 1e7  # N or N m: joint stops that hold whatever a muscle does
_MAX_JOINT_SPEED = 1e4  # rad/s or m/s: PyBullet's default cap (100) silently clamps a flywheel
_STATE_LIMIT = 1e4  # rad/s or m/s: a joint rate beyond this is a blow-up
_TARGET_MARGIN = math.radians(1.0)  # rad: implicit muscles' targets stay this far inside each joint stop


@dataclass(frozen=True)
class JointInfo:
    """One actuated body joint as the controller sees it."""
    name: str
    lower: float  # rad (or m for the pendulum length)
    upper: float
    max_effort: float  # N m (or N)
    unit: str  # "rad" or "m"
    torque_only: bool  # driven by torque even in target mode (the flywheel)


def _joint_caps(params: Params) -> dict[str, float]:
    m = params.model
    if m == "pendulum":
        return {"length": params.pendulum.length_force, "flywheel": params.pendulum.flywheel_torque}
    if m == "standing":
        s = params.standing
        return {"ankle": s.ankle_torque, "knee": s.knee_torque, "hip": s.hip_torque,
                "shoulder": s.shoulder_torque, "elbow": s.elbow_torque}
    s = params.seated
    return {"hip": s.hip_torque, "knee": s.knee_torque, "shoulder": s.shoulder_torque, "elbow": s.elbow_torque}


class SwingWorld:
    """A swing model in PyBullet, stepped at ``sim.physics_hz`` and controlled at ``sim.control_hz``.

    Observation (``observation_names``): swing angle (rad) and rate (rad/s), then
    each actuated joint's position and rate. Action (``action_names``): one value
    in [-1, 1] per actuated joint: in target mode it maps linearly onto the joint's
    range (-1 lower limit, +1 upper limit) and a PyBullet motor with the joint's
    torque cap drives it there; in torque mode it is the fraction of the cap.
    """

    def __init__(self, params: Params, gui: bool = False, urdf_path: str | Path | None = None) -> None:
        self.params = params
        self.model = params.model
        sim = params.sim
        self.dt = 1.0 / sim.physics_hz
        self.substeps = sim.substeps
        self.control_dt = self.dt * self.substeps
        self.geometry: ModelGeometry = build(params)
        self._client = connect(gui)
        c = self._client
        c.resetSimulation()
        c.setGravity(0, 0, -G)
        c.setPhysicsEngineParameter(fixedTimeStep=self.dt, numSubSteps=0, useSplitImpulse=0,
                                    numSolverIterations=sim.solver_iterations, deterministicOverlappingPairs=1)
        self.pivot_height = params.swing.pivot_height if self.model != "pendulum" else params.pendulum.l_squat + 1.0
        path = Path(urdf_path) if urdf_path is not None else self._write_urdf()
        self.urdf_path = path
        try:
            with quiet_native_output():
                self.body = c.loadURDF(str(path), basePosition=[0, 0, self.pivot_height], useFixedBase=True,
                                       flags=pb.URDF_USE_INERTIA_FROM_FILE)
        except pb.error:
            raise UserError(f"URDF {path} could not be loaded by PyBullet: check that it exists and is valid "
                            f"URDF") from None
        self._index_names()
        self._configure_dynamics()
        self._setup_joints()
        self._grip_constraint = None
        if self.geometry.grip is not None:
            self._add_grip()
        self.last_damping_work = np.zeros(len(self.joints))  # J per joint, the last step's (see step)
        self._muscles: ImplicitMuscles | None = None
        self._kin: PlanarKinematics | None = None
        self._kin_src = None
        if sim.muscles == "bullet":  # the servo has no separate damping part: last_damping_work stays 0
            self._setup_implicit()
        self.reset(math.radians(sim.theta0_deg))
        self._saved = None

    # ------------------------------------------------------------------ set-up
    def _write_urdf(self) -> Path:
        """The shipped file in urdf/ when it matches these parameters, else a cached build."""
        text = self.geometry.urdf
        shipped = Path(__file__).resolve().parents[1] / "urdf"
        if shipped.is_dir():
            for f in sorted(shipped.glob("*.urdf")):
                if f.read_text() == text:
                    return f
        digest = hashlib.sha1(text.encode()).hexdigest()[:16]
        cache = Path(os.environ.get("SWINGBULLET_CACHE", Path(tempfile.gettempdir()) / "swingbullet-urdf"))
        cache.mkdir(parents=True, exist_ok=True)
        path = cache / f"{self.model}-{digest}.urdf"
        if not path.exists():
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(text)
            os.replace(tmp, path)
        return path

    def _index_names(self) -> None:
        c = self._client
        self._joint_index: dict[str, int] = {}
        self._link_index: dict[str, int] = {"pivot": -1}
        for j in range(c.getNumJoints(self.body)):
            info = c.getJointInfo(self.body, j)
            self._joint_index[info[1].decode()] = j
            self._link_index[info[12].decode()] = j
        needed_links = self.geometry.rope_links + [self.geometry.seat_link] + self.geometry.rider_links
        needed_joints = self.geometry.body_joints
        for name in needed_links:
            if name not in self._link_index:
                raise UserError(f"URDF {self.urdf_path} has no link named {name!r}, which the {self.model} "
                                f"model needs")
        for name in needed_joints:
            if name not in self._joint_index:
                raise UserError(f"URDF {self.urdf_path} has no joint named {name!r}, which the {self.model} "
                                f"model needs")
        self._links = [j for j in range(c.getNumJoints(self.body))]
        self._mass = np.array([c.getDynamicsInfo(self.body, j)[0] for j in self._links])
        self._inertia = np.array([c.getDynamicsInfo(self.body, j)[2] for j in self._links])
        rider = set(self.geometry.rider_links)
        self._rider_mask = np.array([self._link_name(j) in rider for j in self._links])
        self.rider_mass = float(self._mass[self._rider_mask].sum())
        self.total_mass = float(self._mass.sum())
        self._seat = self._link_index[self.geometry.seat_link]

    def _link_name(self, j: int) -> str:
        for n, i in self._link_index.items():
            if i == j:
                return n
        raise KeyError(j)

    def _configure_dynamics(self) -> None:
        c = self._client
        for j in [-1] + self._links:
            c.changeDynamics(self.body, j, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0)
        for j in self._links:
            # The default joint-limit impulse cap lets a fast limb run 0.3 m or 20 deg into its stop.
            c.changeDynamics(self.body, j, jointLimitForce=_LIMIT_FORCE)
            c.changeDynamics(self.body, j, maxJointVelocity=_MAX_JOINT_SPEED)
        n = c.getNumJoints(self.body)
        # Default velocity motors off (otherwise every joint is a brake).
        c.setJointMotorControlArray(self.body, list(range(n)), pb.VELOCITY_CONTROL,
                                    targetVelocities=[0.0] * n, forces=[0.0] * n)

    def _setup_joints(self) -> None:
        c = self._client
        p = self.params
        caps = _joint_caps(p)
        self.joints: list[JointInfo] = []
        for name in [n for n in self.geometry.body_joints if n in caps]:
            info = c.getJointInfo(self.body, self._joint_index[name])
            lo, hi = float(info[8]), float(info[9])
            if lo > hi:  # no limit in the file (continuous): use the configured range for actions
                lo, hi = self._configured_range(name)
            unit = "m" if info[2] == pb.JOINT_PRISMATIC else "rad"
            self.joints.append(JointInfo(name, lo, hi, caps[name], unit, name == "flywheel"))
        self.joint_names = tuple(j.name for j in self.joints)
        self._jidx = [self._joint_index[n] for n in self.joint_names]
        self._lo = np.array([j.lower for j in self.joints])
        self._hi = np.array([j.upper for j in self.joints])
        self._cap = np.array([j.max_effort for j in self.joints])
        # PD targets span the joint range; the pendulum's length targets reach past its stops.
        od = p.pendulum.length_overdrive if self.model == "pendulum" else 0.0
        over = np.array([od if j.unit == "m" else 0.0 for j in self.joints])
        self._tlo, self._thi = self._lo - over, self._hi + over
        self._alo, self._ahi = self._lo, self._hi  # the range action_for maps onto [-1, 1]
        self._torque_mask = np.array([p.sim.control_mode == "torque" or j.torque_only for j in self.joints])
        if self.model == "pendulum":
            kp, kd = p.pendulum.length_kp, p.pendulum.length_kd
            visc, coul, body_fric = p.pendulum.pivot_viscous, p.pendulum.pivot_coulomb, 0.0
        else:
            s = p.standing if self.model == "standing" else p.seated
            kp, kd = s.kp, s.kd
            visc, coul, body_fric = p.swing.pivot_viscous, p.swing.pivot_coulomb, s.joint_friction
        speed = (p.pendulum.length_speed if p.sim.muscles == "bullet" else math.inf) if self.model == "pendulum" \
            else math.radians(s.max_speed_deg)
        self._ref_step = np.full(len(self.joints), speed * self.dt)  # rad per physics step
        self._kp = np.full(len(self.joints), kp)
        self._kd = np.full(len(self.joints), kd)
        if self.model == "standing":
            arm = np.array([j.name in ("shoulder", "elbow") for j in self.joints])
            self._kp[arm], self._kd[arm] = s.arm_kp, s.arm_kd
        # Ragdoll (seed ragdollEnabled): every body motor off; the pendulum's length muscle stays on.
        self._limp = bool(p.sim.ragdoll)
        self._limp_mask = np.array([self.model != "pendulum" for _ in self.joints])
        self._pivot = self._joint_index["pivot"]
        self._viscous = visc
        limp = [self._limp and bool(m) for m in self._limp_mask]
        self._loop_constants = (self._kp.tolist(), self._kd.tolist(), self._cap.tolist(),
                                self._ref_step.tolist(),
                                [not (bool(t) or lp) for t, lp in zip(self._torque_mask, limp)], limp)
        # Dry friction: a velocity motor with target 0 and the friction torque as its cap.
        fric_joints = [(self._pivot, coul)] if coul > 0 else []
        if body_fric > 0:
            fric_joints += [(self._joint_index[n], body_fric) for n in self.geometry.body_joints]
        self._fric = fric_joints
        # Joints whose state the hot loop reads: actuated, then the pivot, then friction joints.
        read = self._jidx + [self._pivot] + [j for j, _ in fric_joints]
        self._read = list(dict.fromkeys(read))
        pos = {j: k for k, j in enumerate(self._read)}
        self._pivot_pos = pos[self._pivot]
        self._fric_pos = [pos[j] for j, _ in fric_joints]
        self.observation_names = ("theta", "theta_dot") + tuple(f"{n}_q" for n in self.joint_names) + \
            tuple(f"{n}_qd" for n in self.joint_names)
        self.action_names = self.joint_names

    def _setup_implicit(self) -> None:
        """``sim.muscles = bullet``: PyBullet's motors as the muscles (swingbullet.muscles), planar
        kinematics for the swing angle and the hand gap (swingbullet.kinematics)."""
        c = self._client
        p = self.params
        movable = [j for j in range(c.getNumJoints(self.body)) if c.getJointInfo(self.body, j)[2] != pb.JOINT_FIXED]
        self._read = list(dict.fromkeys(self._read + movable))
        if self.model == "pendulum":
            tau = p.pendulum.length_tau
            margin = np.zeros(len(self.joints))  # the length servo slows onto its stops on its own
            accel = np.full(len(self.joints), p.pendulum.length_accel)
        else:
            r = p.standing if self.model == "standing" else p.seated
            tau = r.muscle_tau
            accel = np.full(len(self.joints), math.radians(r.max_accel_deg))
            margin = np.array([_TARGET_MARGIN if j.unit == "rad" else 0.0 for j in self.joints])
        self._tlo, self._thi = self._lo + margin, self._hi - margin
        self._alo, self._ahi = self._tlo, self._thi
        kp, kd, cap, rstep, pd_joint, limp = self._loop_constants
        pos = {j: k for k, j in enumerate(self._read)}
        fric = [(pos[j], f) for j, f in self._fric]
        self._muscles = ImplicitMuscles(c, self.body, self._jidx, self._read, self._cap,
                                        np.full(len(self.joints), tau), self._ref_step / self.dt, accel,
                                        self.substeps, self.dt, np.array(pd_joint), np.array(limp), fric,
                                        self._pivot_pos, self._viscous,
                                        exact_work=p.sim.work_rule == "physics")
        self._muscles.configure()
        if self.model != "pendulum":
            extra = []
            if self._grip_constraint is not None:
                hi, hp, ri, rp = self._grip_points
                extra = [(hi, hp), (ri, rp)]
            try:
                self._kin = PlanarKinematics(c, self.body, self._read, self._mass, extra)
            except ValueError as exc:  # not planar-revolute: keep getLinkStates
                log.info("planar kinematics not used (%s): swing angle from link states", exc)

    def _step_implicit(self, action: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        self._apply_action(action)
        out = self._muscles.step(self._target, self._direct)
        self._step_count += self.substeps
        states = self._muscles.states
        if not all(abs(s[1]) < _STATE_LIMIT for s in states):  # also False for NaN
            raise SimulationBlowup(f"joint rates not finite at t = {self.time:.3f} s")
        if self._grip_constraint is not None:
            gap = self.hand_gap()
            if not gap < _GRIP_BREAK:
                raise SimulationBlowup(f"hand came off the rope at t = {self.time:.3f} s (gap {gap:.3f} m)")
        return out

    def _kin_points(self) -> tuple[np.ndarray, np.ndarray]:
        """Fitted points (COM, hand, grip) from the muscles' last joint states; computed once per state."""
        states = self._muscles.states
        if self._kin_src is not states:
            self._kin_src = states
            self._kin_out = self._kin.points(np.array([s[0] for s in states]), np.array([s[1] for s in states]))
        return self._kin_out

    def _configured_range(self, name: str) -> tuple[float, float]:
        if self.model == "pendulum":  # the flywheel: torque-driven, no range
            return -math.pi, math.pi
        s = self.params.standing if self.model == "standing" else self.params.seated
        return math.radians(getattr(s, f"{name}_min_deg")), math.radians(getattr(s, f"{name}_max_deg"))

    def _add_grip(self) -> None:
        c = self._client
        hand_link, hand_pt, rope_link, rope_pt = self.geometry.grip
        hi, ri = self._link_index[hand_link], self._link_index[rope_link]
        # Constraint pivots are in each link's centre-of-mass frame.
        hand_com = np.array(c.getDynamicsInfo(self.body, hi)[3])
        rope_com = np.array(c.getDynamicsInfo(self.body, ri)[3])
        self._grip_points = (hi, np.array(hand_pt), ri, np.array(rope_pt))
        self._grip_constraint = c.createConstraint(
            self.body, hi, self.body, ri, pb.JOINT_POINT2POINT, [0, 0, 0],
            (np.array(hand_pt) - hand_com).tolist(), (np.array(rope_pt) - rope_com).tolist())
        c.changeConstraint(self._grip_constraint, maxForce=_GRIP_MAX_FORCE)

    # ------------------------------------------------------------- postures
    def posture(self, name: str) -> dict[str, float]:
        """Named body posture as joint angles (rad): ``stand``/``squat`` (standing), ``upright``/``lean`` (seated).

        Standing postures close the hand loop with the centre of mass over the feet.
        """
        if self.model == "standing":
            s = self.params.standing
            lim = {n: self._range_of(n) for n in ("ankle", "shoulder", "elbow")}
            knee, hip = (0.0, 0.0) if name == "stand" else (math.radians(s.squat_knee_deg),
                                                            math.radians(0.7 * s.squat_knee_deg))
            try:
                return solve_standing(self.geometry.segments, s.grip_height, knee, hip, lim)
            except ValueError as exc:
                raise UserError(f"{exc}: change standing.grip_height or standing.squat_knee_deg") from None
        if self.model == "seated":
            s = self.params.seated
            lean = math.radians(s.hip_min_deg) * 0.8
            if name == "upright":
                q = {"hip": 0.0, "knee": math.radians(90.0)}
            else:  # lean back, legs out
                q = {"hip": lean, "knee": math.radians(s.knee_min_deg) + 0.1}
            if s.arms:
                ex = self.geometry.extra
                lim = {n: self._range_of(n) for n in ("shoulder", "elbow")}
                # With the hands on the rope the lean is as deep as the arms allow.
                for frac in np.linspace(1.0, 0.0, 21):
                    try:
                        q["hip"] = frac * lean if name != "upright" else 0.0
                        q.update(solve_seated_arms(self.geometry.segments, ex["grip_height"], q["hip"],
                                                   (ex["hip_x"], ex["hip_z"]), ex["shoulder_z"], lim))
                        break
                    except ValueError as exc:
                        err = exc
                else:
                    raise UserError(f"{err}: change seated.height or swing.length") from None
            return q
        p = self.params.pendulum
        return {"length": p.l_stand if name == "stand" else p.l_squat, "flywheel": 0.0}

    def _range_of(self, name: str) -> tuple[float, float]:
        info = self._client.getJointInfo(self.body, self._joint_index[name])
        lo, hi = float(info[8]), float(info[9])
        return (lo, hi) if lo <= hi else self._configured_range(name)

    def action_for(self, q: dict[str, float]) -> np.ndarray:
        """The target-mode action that asks for joint positions ``q`` (missing joints: mid-range)."""
        a = np.zeros(len(self.joints))
        for k, j in enumerate(self.joints):
            if j.name in q and not j.torque_only:
                a[k] = 2.0 * (q[j.name] - self._alo[k]) / (self._ahi[k] - self._alo[k]) - 1.0
        return np.clip(a, -1.0, 1.0)

    # --------------------------------------------------------------- state
    def reset(self, theta0: float, theta_dot0: float = 0.0) -> np.ndarray:
        """Put the swing at ``theta0`` rad (chain straight), the body in its start posture, at rest."""
        c = self._client
        for j in range(c.getNumJoints(self.body)):
            c.resetJointState(self.body, j, 0.0, 0.0)
        start = self.posture("stand" if self.model in ("standing", "pendulum") else "upright")
        for name, val in start.items():
            if name in self._joint_index:
                c.resetJointState(self.body, self._joint_index[name], val, 0.0)
        c.resetJointState(self.body, self._pivot, theta0, theta_dot0)
        self._start_action = self.action_for(start)
        self._start_muscles()
        return self.observation()

    def _start_muscles(self) -> None:
        self._apply_action(self._start_action)
        self._ref = self._target.copy()
        if self._muscles is not None:
            self._muscles.reset(self._target)
        else:
            self._send_friction()
        self._step_count = 0

    def save(self) -> None:
        """Remember the current state (cheap to return to with :meth:`restore`)."""
        self._saved = self._client.saveState()

    def restore(self) -> None:
        """Return to the saved state and re-send motor targets (PyBullet forgets them)."""
        self._client.restoreState(self._saved)
        self._start_muscles()

    def close(self) -> None:
        try:
            self._client.disconnect()
        except pb.error:
            pass

    def __enter__(self) -> "SwingWorld":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def time(self) -> float:
        """Simulated time since the last reset, s."""
        return self._step_count * self.dt

    @property
    def start_action(self) -> np.ndarray:
        return self._start_action.copy()

    # ------------------------------------------------------------- control
    def _apply_action(self, action: np.ndarray) -> None:
        """Turn an action into PD targets (target mode) or torque commands (torque mode)."""
        a = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
        self._target = self._tlo + (a + 1.0) * 0.5 * (self._thi - self._tlo)
        self._direct = a * self._cap  # torque-mode command, N m (N)

    def _send_friction(self) -> None:
        for j, tau_f in self._fric:
            self._client.setJointMotorControl2(self.body, j, pb.VELOCITY_CONTROL, targetVelocity=0.0, force=tau_f)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """Advance one control step (``substeps`` physics steps) with ``action``.

        Every physics step the PD law turns targets into torques from the state
        after the previous step, applied with TORQUE_CONTROL (so the commanded
        torque is the applied torque, and is logged). Returns (mean torque per
        joint over the step, work per joint, integral of torque^2 dt, friction
        work), in N m (N), J, N^2 m^2 s, J. Work is tau * (v_before + v_after) / 2 * dt
        per physics step, which matches the energy change (DESIGN.md section 4).
        Raises SimulationBlowup on NaN or a loop coming apart.
        """
        if self._muscles is not None:
            return self._step_implicit(action)
        c = self._client
        self._apply_action(action)
        nj = len(self._jidx)
        dt = self.dt
        body, read, jidx = self.body, self._read, self._jidx
        fric = self._fric_pos
        visc, pivot_k, pivot = self._viscous, self._pivot_pos, self._pivot
        # Plain Python floats: for 1-5 joints this loop is several times faster than numpy.
        kp, kd, cap, rstep, pd_joint, limp = self._loop_constants
        target = self._target.tolist()
        direct = [0.0 if limp[k] else float(self._direct[k]) for k in range(nj)]
        ref = self._ref.tolist()
        inv_dt = 1.0 / dt
        states = c.getJointStates(body, read)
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
            c.setJointMotorControlArray(body, jidx, torque_mode, forces=tau)
            if visc > 0:
                tv = -visc * v_before[pivot_k]
                c.setJointMotorControl2(body, pivot, torque_mode, force=tv)
            c.stepSimulation()
            states = c.getJointStates(body, read)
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
        self.last_damping_work = np.array(dwork)
        tau_sum_a = np.array(tau_sum)
        work_a, tau_sq_a = np.array(work), np.array(tau_sq)
        self._step_count += self.substeps
        if not all(abs(v) < _STATE_LIMIT for v in v_before):  # also False for NaN
            raise SimulationBlowup(f"joint rates not finite at t = {self.time:.3f} s")
        if self._grip_constraint is not None:
            gap = self.hand_gap()
            if not gap < _GRIP_BREAK:
                raise SimulationBlowup(f"hand came off the rope at t = {self.time:.3f} s (gap {gap:.3f} m)")
        return tau_sum_a / self.substeps, work_a, tau_sq_a, fwork

    # ---------------------------------------------------------- read-outs
    def joint_positions(self) -> np.ndarray:
        """Actuated joint positions (rad, or m for the length), in ``joint_names`` order."""
        return np.array([s[0] for s in self._client.getJointStates(self.body, self._jidx)])

    def joint_velocities(self) -> np.ndarray:
        return np.array([s[1] for s in self._client.getJointStates(self.body, self._jidx)])

    def all_joint_angles(self) -> dict[str, float]:
        """Every non-fixed joint's position by name (rad or m)."""
        c = self._client
        out = {}
        for name, j in self._joint_index.items():
            if c.getJointInfo(self.body, j)[2] != pb.JOINT_FIXED:
                out[name] = c.getJointState(self.body, j)[0]
        return out

    @property
    def target(self) -> np.ndarray:
        """Current PD targets (nan for torque-driven joints)."""
        t = self._target.copy()
        t[self._torque_mask] = np.nan
        return t

    def swing_angle(self) -> tuple[float, float]:
        """(theta rad in (-pi, pi], theta_dot rad/s): the swing angle, + forward.

        Pendulum: the rope angle. Standing and seated: the angle from vertical of
        the line from the pivot to the centre of mass of the whole swing (rope,
        seat and rider). Unlike the seat's own angle, it does not jump when the
        rider's joint torques kick the seat, so turning points and zero crossings
        are clean.
        """
        c = self._client
        if self.model == "pendulum":
            s = self._muscles.states[self._pivot_pos] if self._muscles is not None else \
                c.getJointState(self.body, self._pivot)
            return math.atan2(math.sin(s[0]), math.cos(s[0])), float(s[1])  # wrapped to (-pi, pi]
        if self._kin is not None:
            pos, vel = self._kin_points()
            px, pz, vx, vz = pos[0, 0], pos[0, 1] - self.pivot_height, vel[0, 0], vel[0, 1]
            return math.atan2(px, -pz), (-pz * vx + px * vz) / (px * px + pz * pz)
        ls = c.getLinkStates(self.body, self._links, computeLinkVelocity=1)
        m = self._mass
        px = sum(mk * s[0][0] for mk, s in zip(m, ls)) / self.total_mass
        pz = sum(mk * s[0][2] for mk, s in zip(m, ls)) / self.total_mass - self.pivot_height
        vx = sum(mk * s[6][0] for mk, s in zip(m, ls)) / self.total_mass
        vz = sum(mk * s[6][2] for mk, s in zip(m, ls)) / self.total_mass
        theta = math.atan2(px, -pz)
        theta_dot = (-pz * vx + px * vz) / (px * px + pz * pz)
        return theta, theta_dot

    def observation(self) -> np.ndarray:
        """(theta, theta_dot, q..., qd...) as in ``observation_names``."""
        th, thd = self.swing_angle()
        if self._muscles is not None:
            states = self._muscles.states[:len(self._jidx)]
        else:
            states = self._client.getJointStates(self.body, self._jidx)
        return np.array([th, thd] + [s[0] for s in states] + [s[1] for s in states])

    def link_states(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """COM positions (n,3) m, COM velocities (n,3) m/s, angular velocities (n,3) rad/s, orientations (n,4)."""
        # With numSubSteps PyBullet's cached link states are from an earlier physics step: recompute.
        ls = self._client.getLinkStates(self.body, self._links, computeLinkVelocity=1,
                                        computeForwardKinematics=int(self._muscles is not None))
        pos = np.array([s[0] for s in ls])
        orn = np.array([s[1] for s in ls])
        vel = np.array([s[6] for s in ls])
        omega = np.array([s[7] for s in ls])
        return pos, vel, omega, orn

    def energy(self) -> float:
        """Total mechanical energy: kinetic (translation + rotation) + gravitational (ground z = 0), J."""
        pos, vel, omega, orn = self.link_states()
        ke = 0.5 * float(self._mass @ np.einsum("ij,ij->i", vel, vel))
        for k in range(len(self._links)):
            r = np.array(self._client.getMatrixFromQuaternion(orn[k])).reshape(3, 3)
            w_local = r.T @ omega[k]
            ke += 0.5 * float(w_local @ (self._inertia[k] * w_local))
        pe = G * float(self._mass @ pos[:, 2])
        return ke + pe

    @property
    def link_masses(self) -> np.ndarray:
        """(n,) mass of every link in ``link_states`` order, kg."""
        return self._mass.copy()

    @property
    def link_inertias(self) -> np.ndarray:
        """(n, 3) principal moments of inertia of every link about its COM, in its inertial frame, kg m^2."""
        return self._inertia.copy()

    def rider_com(self) -> np.ndarray:
        """Rider (or bob) centre of mass, world (x, y, z), m."""
        pos = self.link_states()[0]
        m = self._mass * self._rider_mask
        return (m @ pos) / m.sum()

    def com_radius(self) -> float:
        """Distance from the pivot to the rider's centre of mass, m."""
        com = self.rider_com()
        return float(math.hypot(com[0], com[2] - self.pivot_height))

    def out_of_plane(self) -> float:
        """Largest |y| of any link COM, m (0 for an exactly planar model)."""
        return float(np.max(np.abs(self.link_states()[0][:, 1])))

    def hand_gap(self) -> float:
        """Distance between the hand and its grip point on the rope, m (0 without a grip)."""
        if self._grip_constraint is None:
            return 0.0
        if self._kin is not None:
            pts = self._kin_points()[0]
            return float(math.hypot(pts[1, 0] - pts[2, 0], pts[1, 1] - pts[2, 1]))
        hi, hp, ri, rp = self._grip_points
        c = self._client
        hs = c.getLinkState(self.body, hi, computeForwardKinematics=1)
        rs = c.getLinkState(self.body, ri, computeForwardKinematics=1)
        ph = np.array(hs[4]) + np.array(c.getMatrixFromQuaternion(hs[5])).reshape(3, 3) @ hp
        pr = np.array(rs[4]) + np.array(c.getMatrixFromQuaternion(rs[5])).reshape(3, 3) @ rp
        return float(np.linalg.norm(ph - pr))

    def inertia_about_com(self) -> tuple[float, float, np.ndarray]:
        """Rider mass (kg), moment of inertia about its COM about y (kg m^2), COM (x, z) world, m."""
        pos, _, _, orn = self.link_states()
        m = self._mass * self._rider_mask
        com = (m @ pos) / m.sum()
        inertia = 0.0
        for k in range(len(self._links)):
            if not self._rider_mask[k]:
                continue
            r = np.array(self._client.getMatrixFromQuaternion(orn[k])).reshape(3, 3)
            inertia += float((r @ np.diag(self._inertia[k]) @ r.T)[1, 1])
            d = pos[k] - com
            inertia += float(self._mass[k] * (d[0] ** 2 + d[2] ** 2))
        return float(m.sum()), inertia, np.array([com[0], com[2]])

    @property
    def client(self) -> BulletClient:
        """The BulletClient (for rendering; do not index joints outside this module)."""
        return self._client

    def link_index(self, name: str) -> int:
        return self._link_index[name]
