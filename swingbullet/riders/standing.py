"""Standing stickman on the seat, hands on the rope (report tables 1 and 2), and the report's makeDecision."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..controllers import BangBangController, TwoPostureController
from ..errors import UserError
from ..params import StandingSimParams, StandingSwingParams, param
from ..posture import solve_standing
from ..urdf_builder import build_standing
from .base import EpisodeDefaults, PhaseStatement, SwingRider, max_accel_param, max_speed_param, muscle_tau_param


@dataclass(frozen=True)
class StandingParams:
    """Standing stickman (report tables 1 and 2), scaled to height and mass."""
    height: float = param(1.75, "m", "rider height (sets all segment lengths, report table 1)", positive=True)
    mass: float = param(70.0, "kg", "rider mass (sets all segment masses, report table 1)", positive=True)
    grip_height: float = param(1.9, "m", "height of the hands on the rope above the seat", positive=True)
    kp: float = param(3000.0, "N m/rad", "PD stiffness of ankle, knee and hip (target mode)", nonneg=True)
    kd: float = param(20.0, "N m s/rad", "PD damping of ankle, knee and hip (explicit: keep kd*physics_dt/I < 2)",
                      nonneg=True)
    muscle_tau: float = muscle_tau_param()
    max_accel_deg: float = max_accel_param()
    max_speed_deg: float = max_speed_param()
    ankle_torque: float = param(300.0, "N m", "ankle torque cap (both feet)", positive=True)
    knee_torque: float = param(600.0, "N m", "knee torque cap (both legs)", positive=True)
    hip_torque: float = param(600.0, "N m", "hip torque cap (both legs)", positive=True)
    shoulder_torque: float = param(150.0, "N m", "shoulder torque cap", positive=True)
    elbow_torque: float = param(150.0, "N m", "elbow torque cap", positive=True)
    arm_kp: float = param(500.0, "N m/rad", "PD stiffness of shoulder and elbow: compliant, since with the hands "
                          "on the rope the legs already fix the loop's 3 degrees of freedom", nonneg=True)
    arm_kd: float = param(2.0, "N m s/rad", "PD damping of shoulder and elbow", nonneg=True)
    joint_friction: float = param(0.0, "N m", "dry friction torque in every body joint", nonneg=True)
    ankle_min_deg: float = param(-20.0, "deg", "ankle limit: plantarflexion (shank tilted back)")
    ankle_max_deg: float = param(45.0, "deg", "ankle limit: dorsiflexion (shank tilted forward)")
    knee_min_deg: float = param(-15.0, "deg", "knee limit: extension (table 2)")
    knee_max_deg: float = param(130.0, "deg", "knee limit: flexion (table 2)")
    hip_min_deg: float = param(-30.0, "deg", "hip limit: extension (table 2)")
    hip_max_deg: float = param(120.0, "deg", "hip limit: flexion (table 2, 110-130)")
    shoulder_min_deg: float = param(-60.0, "deg", "shoulder limit: extension (table 2)")
    shoulder_max_deg: float = param(180.0, "deg", "shoulder limit: flexion (table 2)")
    elbow_min_deg: float = param(0.0, "deg", "elbow limit: full extension (table 2)")
    elbow_max_deg: float = param(150.0, "deg", "elbow limit: flexion (table 2)")
    squat_knee_deg: float = param(80.0, "deg", "knee flexion of the squat posture (heuristic, action scale)")
    arm_targets: str = param("free", "-", "free: every joint's servo chases its own target (five servos on the "
                             "hand loop's 3 degrees of freedom fight one another); loop: ankle, knee and hip move "
                             "in step and the shoulder and elbow follow them by the loop's kinematics (the arm "
                             "actions are not used; needs swing.kind = rod and sim.muscles = bullet)",
                             choices=("free", "loop"))


_DEAD_BAND = 0.01  # rad: the vertical counts as passed only beyond this angle (filters chain jitter)
_SQUAT_FRACTION = 0.9  # report makeDecision: squat once |theta| passes this share of the last peak
_SQUAT_HIP_RATIO = 0.7  # hip flexion of the squat posture, share of the knee's
_ARM_JOINTS = ("shoulder", "elbow")


class StandingHeuristic(TwoPostureController):
    """``heuristic`` (standing): the report's makeDecision, with Wirkus, Rand & Ruina's (1998) phases.

    Stand when the swing passes the vertical (the bottom); squat near the turning point (the extreme),
    i.e. once |theta| reaches 90 % of the previous peak or the swing starts to fall (theta * theta_dot
    < 0), and stay squatting until the next pass. Both tests use only the sign and ratio of the swing
    angle and rate, so they fire at any amplitude. (The falling test used to need |theta * theta_dot|
    above 0.01 rad^2/s, which a 2.2 m swing only reaches above about 6 deg: from 5 deg the rider then
    squatted once per cycle, at 90 % of the previous peak, and on the rod at 300 Hz the swing decayed
    from 5 to 0.3 deg in 15 s.)
    """

    def reset(self) -> None:
        super().reset()
        self._last_peak = 0.0
        self._peak = 0.0
        self._side = 0

    def act(self, obs: np.ndarray) -> np.ndarray:
        theta, theta_dot = obs[0], obs[1]
        side = 1 if theta > _DEAD_BAND else (-1 if theta < -_DEAD_BAND else 0)
        if side != 0 and side != self._side:  # passed the vertical: stand up
            self._side = side
            self._last_peak, self._peak = self._peak, 0.0
            return self._out(False)
        self._peak = max(self._peak, abs(theta))
        falling = theta * theta_dot < 0.0
        near_top = self._last_peak > 0 and abs(theta) >= _SQUAT_FRACTION * self._last_peak
        if falling or near_top:
            return self._out(True)
        return self._out(self._low_now)


class StandingRider(SwingRider):
    """Shank, thigh, torso, head, upper arm, forearm; feet on the seat, hands on the rope."""

    name = "standing"
    description = "stickman standing on the seat, hands on the rope"
    sections = {"sim": StandingSimParams, "swing": StandingSwingParams, "standing": StandingParams}
    postures = ("stand", "squat")
    start_posture = "stand"
    pump_event = "stand"
    reference_controller = "bangbang"
    controllers = {"heuristic": StandingHeuristic, "bangbang": BangBangController}
    episode_defaults = EpisodeDefaults("effort", 60.0, 5.0)
    target_amplitude_deg = 60.0
    phase_statement = PhaseStatement("Wirkus, Rand & Ruina 1998: the exact-map optimum stands at the bottom (angle 0) and "
                                     "squats at the extremes, at every amplitude", "bottom")

    def check(self, params) -> None:
        super().check(params)
        sw = params.swing
        if params.standing.grip_height >= sw.length:
            raise UserError(f"standing.grip_height ({params.standing.grip_height:g} m) must be below the "
                            f"pivot: less than swing.length ({sw.length:g} m)")
        if params.standing.arm_targets == "loop" and (sw.kind != "rod" or params.sim.muscles != "bullet"):
            raise UserError("standing.arm_targets = loop needs swing.kind = rod and sim.muscles = bullet "
                            f"(got {sw.kind} and {params.sim.muscles}): set them, or standing.arm_targets = free")

    def build(self, params):
        return build_standing(params)

    def joint_caps(self, params) -> dict[str, float]:
        s = params.standing
        return {"ankle": s.ankle_torque, "knee": s.knee_torque, "hip": s.hip_torque,
                "shoulder": s.shoulder_torque, "elbow": s.elbow_torque}

    def gains(self, params, joints):
        s = params.standing
        arm = [j in _ARM_JOINTS for j in joints]
        return self._humanoid_gains(s, joints, kp=[s.arm_kp if a else s.kp for a in arm],
                                    kd=[s.arm_kd if a else s.kd for a in arm])

    def reference_coupling(self, params, geometry, joints, lower, upper):
        """``standing.arm_targets = loop`` in target mode: the hand loop's references (:mod:`..hand_loop`)."""
        if params.standing.arm_targets != "loop" or params.sim.control_mode != "target":
            return None
        from ..hand_loop import loop_coupling
        ranges = {n: (float(lower[joints.index(n)]), float(upper[joints.index(n)])) for n in ("shoulder", "elbow")}
        return loop_coupling(geometry.segments, params.standing.grip_height, joints, ranges)

    def posture(self, world, name: str) -> dict[str, float]:
        """``stand`` / ``squat``: the hand loop closed with the centre of mass over the feet."""
        s = world.params.standing
        lim = {n: world.joint_range(n) for n in ("ankle", "shoulder", "elbow")}
        knee, hip = (0.0, 0.0) if name == "stand" else (math.radians(s.squat_knee_deg),
                                                        math.radians(_SQUAT_HIP_RATIO * s.squat_knee_deg))
        try:
            return solve_standing(world.geometry.segments, s.grip_height, knee, hip, lim)
        except ValueError as exc:
            raise UserError(f"{exc}: change standing.grip_height or standing.squat_knee_deg") from None

    def model_effort(self, rec) -> float:
        """Report eq. 19 (thigh = hip joint, arm = shoulder joint, radii half the segment lengths, feet at the seat)."""
        from .. import effort
        seg = rec.meta["segments"]
        return effort.standing_effort(
            rec, mass=rec.meta["rider_mass_kg"], thigh_radius=0.5 * seg["thigh"]["length_m"],
            arm_radius=0.5 * seg["upper_arm"]["length_m"],
            seat_distance=rec.meta["parameters"]["swing"]["length"]).total
