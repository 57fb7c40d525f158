"""The report's variable-length pendulum (ML1, section 3.4): a bob on a prismatic length joint, optional flywheel."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..controllers import BangBangController
from ..errors import UserError
from ..params import SimParams, param
from ..urdf_builder import build_pendulum
from .base import Channel, EpisodeDefaults, Friction, MuscleGains, PhaseStatement, Rider, ServoConstants


@dataclass(frozen=True)
class PendulumParams:
    """The report's variable-length pendulum (ML1, section 3.4)."""
    l_stand: float = param(2.5, "m", "pivot-to-bob length when standing (short)", positive=True)
    l_squat: float = param(3.5, "m", "pivot-to-bob length when squatting (long)", positive=True)
    mass: float = param(70.0, "kg", "bob mass", positive=True)
    rope_mass: float = param(0.01, "kg", "mass of the rope link (kept small: an ideal massless rope)", positive=True)
    length_kp: float = param(20000.0, "N/m", "PD stiffness of the length muscle", nonneg=True)
    length_kd: float = param(2000.0, "N s/m", "PD damping of the length muscle", nonneg=True)
    length_overdrive: float = param(0.25, "m", "PD target beyond each length stop, so the muscle holds the bob "
                                    "against the stop instead of bouncing on its own spring", nonneg=True)
    length_force: float = param(5000.0, "N", "force cap of the length muscle", positive=True)
    length_speed: float = param(1e3, "m/s", "fastest the length muscle moves (sim.muscles = bullet)", positive=True)
    length_accel: float = param(30.0, "m/s^2", "fastest the length muscle speeds up or slows down (sim.muscles = "
                                "bullet): it slows before its target instead of hitting it", positive=True)
    length_tau: float = param(0.02, "s", "time constant of the length servo (sim.muscles = bullet): the muscle "
                              "closes its distance to the target at distance / tau", positive=True)
    flywheel: bool = param(False, "-", "add the report's rotating disk with a torque motor")
    flywheel_mass: float = param(10.0, "kg", "flywheel disk mass", positive=True)
    flywheel_radius: float = param(0.2, "m", "flywheel disk radius", positive=True)
    flywheel_torque: float = param(50.0, "N m", "flywheel motor torque cap", positive=True)
    pivot_viscous: float = param(0.0, "N m s/rad", "viscous pivot friction coefficient", nonneg=True)
    pivot_coulomb: float = param(0.0, "N m", "dry (Coulomb) pivot friction torque", nonneg=True)


_PIVOT_CLEARANCE = 1.0  # m: pivot height above the longest bob position


class PendulumRider(Rider):
    """A point-mass bob whose distance from the pivot the controller sets (stand 2.5 m, squat 3.5 m)."""

    name = "pendulum"
    description = "the report's variable-length pendulum"
    sections = {"sim": SimParams, "pendulum": PendulumParams}
    postures = ("stand", "squat")
    start_posture = "stand"
    pump_event = "stand"
    reference_controller = "bangbang"
    swing_angle_from_com = False  # the rope angle
    effort_needs_com = False  # effort: positive work
    controllers = {"heuristic": BangBangController, "bangbang": BangBangController}
    episode_defaults = EpisodeDefaults("eq71", 20.0, 10.0)
    target_amplitude_deg = 90.0
    phase_statement = PhaseStatement("Wirkus, Rand & Ruina 1998: the exact-map optimum stands at the bottom (angle 0) and "
                                     "squats at the extremes, at every amplitude", "bottom")

    def check(self, params) -> None:
        p = params.pendulum
        if p.l_squat <= p.l_stand:
            raise UserError(f"pendulum.l_squat ({p.l_squat:g} m) must be longer than pendulum.l_stand "
                            f"({p.l_stand:g} m): squatting lowers the centre of mass")

    def build(self, params):
        return build_pendulum(params)

    def muscle_tau(self, params):
        return params.pendulum.length_tau, "pendulum.length_tau"

    def servo(self, params, joints):
        """Length and flywheel: ``length_tau``, ``length_speed``, ``length_accel``; the length servo
        slows onto its stops on its own (no margin)."""
        p, n = params.pendulum, len(joints)
        return ServoConstants(tau=(p.length_tau,) * n, speed=(p.length_speed,) * n, accel=(p.length_accel,) * n,
                              margin=(0.0,) * n)

    def pivot_height(self, params) -> float:
        return params.pendulum.l_squat + _PIVOT_CLEARANCE

    def reach(self, params) -> float:
        return float(params.pendulum.l_squat)

    def visual_ropes(self, params) -> dict[str, float]:
        """The rope from the bob up to the short rope's end (the length joint's travel)."""
        p = params.pendulum
        return {"bob": p.l_squat - p.l_stand}

    def joint_caps(self, params) -> dict[str, float]:
        return {"length": params.pendulum.length_force, "flywheel": params.pendulum.flywheel_torque}

    def torque_only(self, params) -> frozenset[str]:
        return frozenset({"flywheel"})

    def gains(self, params, joints):
        p = params.pendulum
        n = len(joints)
        return MuscleGains(kp=(p.length_kp,) * n, kd=(p.length_kd,) * n, max_speed=(math.inf,) * n,
                           overdrive=tuple(p.length_overdrive if j == "length" else 0.0 for j in joints),
                           limp=(False,) * n)  # ragdoll: the length muscle stays on

    def friction(self, params) -> Friction:
        return Friction(params.pendulum.pivot_viscous, params.pendulum.pivot_coulomb, 0.0)

    def configured_range(self, params, joint: str) -> tuple[float, float]:
        return -math.pi, math.pi  # the flywheel: torque-driven, no range

    def posture(self, world, name: str) -> dict[str, float]:
        p = world.params.pendulum
        return {"length": p.l_stand if name == "stand" else p.l_squat, "flywheel": 0.0}

    def pump_channels(self, world) -> list[Channel]:
        hi, lo = world.action_for(world.posture("stand")), world.action_for(world.posture("squat"))
        mask = np.array([n == "length" for n in world.action_names])
        return [Channel("stand/squat", "stand", "squat", lo, hi, mask)]
