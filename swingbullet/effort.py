"""Effort of a recorded episode: the modelling group's equations and mechanical work.

Pure functions of a :class:`~swingbullet.recording.Recording` (or of plain
arrays), SI units. Each returns an :class:`Effort`: named terms (J unless
stated) and their total, which is their sum.

The episode is cut into movements, stands / squats and half periods by
:mod:`swingbullet.segmentation` (see there for the definitions).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping, Sequence

import numpy as np

from .constants import G, MUSCLE_EFFICIENCY_SEED, NEGATIVE_WORK_EFFICIENCY
from .recording import Recording, split_work
from .segmentation import Movement, half_periods, movements, swings

THIGH_MASS_FRACTION = 0.21  # report eq. 19: 21/100 of body mass, both thighs (Winter table 4.1: 2 x 10.5 %)
ARM_MASS_FRACTION = 0.114  # report eq. 19: 57/500 of body mass, both arms (2 x 5.7 %)
DEFAULT_MOVE_THRESHOLD = math.radians(2.0)  # rad: smaller joint wiggles are not movements
DEFAULT_MIN_DH = 0.01  # m: smaller centre-of-mass radius changes are not stands or squats


@dataclass(frozen=True)
class Effort:
    """Named effort terms and their total (the sum of the terms).

    Attributes:
        terms: read-only mapping name -> value.
        total: sum of the terms.
        unit: unit of every term and of the total.
    """
    terms: Mapping[str, float]
    total: float
    unit: str = "J"

    @classmethod
    def of(cls, terms: Mapping[str, float], unit: str = "J") -> "Effort":
        clean = {k: float(v) for k, v in terms.items()}
        return cls(MappingProxyType(clean), float(sum(clean.values())), unit)


def _kinetic_movement_term(mass: float, radius: float, moves: Sequence[Movement]) -> float:
    """sum m r^2 Dq^2 / Dt^2 over movements, J (the rotation terms of eq. 19 and 61)."""
    return float(sum(mass * radius ** 2 * m.delta ** 2 / m.duration ** 2 for m in moves if m.duration > 0))


def _joint(rec: Recording, name: str) -> int:
    try:
        return rec.joint_names.index(name)
    except ValueError:
        raise ValueError(f"joint {name!r} not in recording (has {', '.join(rec.joint_names)})") from None


# --------------------------------------------------------------------------- standing, eq. 19

def standing_effort_arrays(t: np.ndarray, theta: np.ndarray, com_radius: np.ndarray, thigh_angle: np.ndarray,
                           arm_angle: np.ndarray, *, mass: float, thigh_radius: float, arm_radius: float,
                           seat_distance: float, efficiency: float = MUSCLE_EFFICIENCY_SEED,
                           move_threshold: float = DEFAULT_MOVE_THRESHOLD, min_dh: float = DEFAULT_MIN_DH,
                           g: float = G) -> Effort:
    """Standing effort, report eq. 19, from arrays; every term is divided by ``efficiency``.

    Terms (J, metabolic):

    - ``thigh_rotation``: sum over thigh movements of 0.21 m r_th^2 Dtheta^2 / Dt^2;
    - ``arm_rotation``: sum over arm movements of 0.114 m r_a^2 Dtheta^2 / Dt^2;
    - ``stand``: sum over stands of m g (3 - 2 cos theta_max) Dh (eq. 27), theta_max
      the largest |theta| of the last half period that ended before the stand began
      (the previous amplitude; |theta| at the start if there is none);
    - ``squat``: sum over squats of m (a_s + g cos theta) Dh (eq. 29), theta at the
      squat's midpoint and a_s = 4 Dh / Dt^2 (speed up then slow down uniformly);
    - ``balance``: eq. 31 integrated step by step, sum of m g (h/2) |cos th_k+1 - cos th_k|
      with h/2 = seat_distance - com_radius the height of the centre of mass above the
      feet. (Eq. 32, (h/2) m g (1 - cos Dtheta), is this integral only for a swing that
      starts at the vertical; the step sum counts 1 - cos A for a swing 0 -> A as the report does.)

    Args:
        t: (T,) s. theta: (T,) swing angle, rad. com_radius: (T,) pivot to centre of mass, m.
        thigh_angle, arm_angle: (T,) angles of thigh and upper arm (any fixed reference), rad.
        mass: rider mass m, kg. thigh_radius, arm_radius: r_th and r_a, m (joint to segment
            centre of mass, the radius of the rotation). seat_distance: pivot to feet, m.
        efficiency: muscle efficiency, - (report 0.15: the factor 100/15).
        move_threshold: rad; min_dh: m (see the module docstring).
    """
    if not 0 < efficiency <= 1:
        raise ValueError(f"efficiency must be in (0, 1], got {efficiency}")
    t = np.asarray(t, dtype=float)
    theta = np.asarray(theta, dtype=float)
    r = np.asarray(com_radius, dtype=float)
    thigh = _kinetic_movement_term(THIGH_MASS_FRACTION * mass, thigh_radius, movements(t, thigh_angle, move_threshold))
    arm = _kinetic_movement_term(ARM_MASS_FRACTION * mass, arm_radius, movements(t, arm_angle, move_threshold))
    halves = half_periods(theta)
    stand = squat = 0.0
    for mv in movements(t, r, min_dh):
        dh = abs(mv.delta)
        if mv.delta < 0:  # radius shortens: stand up
            k0 = int(np.searchsorted(t, mv.t_start))
            done = [(a, b) for a, b in halves if b <= k0]
            th_max = float(np.max(np.abs(theta[done[-1][0]:done[-1][1] + 1]))) if done else abs(theta[k0])
            stand += mass * g * (3.0 - 2.0 * math.cos(th_max)) * dh
        else:
            a_s = 4.0 * dh / mv.duration ** 2 if mv.duration > 0 else 0.0
            th = float(np.interp(mv.t_mid, t, theta))
            squat += mass * (a_s + g * math.cos(th)) * dh
    half_h = seat_distance - r
    hmid = 0.5 * (half_h[1:] + half_h[:-1])
    balance = float(np.sum(mass * g * hmid * np.abs(np.diff(np.cos(theta)))))
    k = 1.0 / efficiency
    return Effort.of({"thigh_rotation": k * thigh, "arm_rotation": k * arm, "stand": k * stand,
                      "squat": k * squat, "balance": k * balance})


def standing_effort(rec: Recording, *, mass: float, thigh_radius: float, arm_radius: float,
                    seat_distance: float, thigh_joint: str = "hip", arm_joint: str = "shoulder",
                    efficiency: float = MUSCLE_EFFICIENCY_SEED, move_threshold: float = DEFAULT_MOVE_THRESHOLD,
                    min_dh: float = DEFAULT_MIN_DH) -> Effort:
    """Eq. 19 of a recorded standing episode (see :func:`standing_effort_arrays`).

    The thigh angle is the recorded ``thigh_joint`` position and the arm angle the
    ``arm_joint`` position (rad); the stand/squat events come from ``rec.com_radius``.
    """
    return standing_effort_arrays(rec.t, rec.theta, rec.com_radius, rec.q[:, _joint(rec, thigh_joint)],
                                  rec.q[:, _joint(rec, arm_joint)], mass=mass, thigh_radius=thigh_radius,
                                  arm_radius=arm_radius, seat_distance=seat_distance, efficiency=efficiency,
                                  move_threshold=move_threshold, min_dh=min_dh)


# --------------------------------------------------------------------------- seated, eq. 61 / 62

@dataclass(frozen=True)
class Limb:
    """A body segment for eq. 61.

    Attributes:
        name: label of the terms (``legs``, ``body``).
        joint: recorded joint whose position is the segment angle relative to the rope, rad.
        mass: segment mass m_i, kg.
        radius: r_i, half the segment length (joint to centre), m.
        offset: angle added to the joint position so that 0 means hanging straight down
            along the rope, rad.
    """
    name: str
    joint: str
    mass: float
    radius: float
    offset: float = 0.0


def seated_effort_arrays(t: np.ndarray, theta: np.ndarray, limb_angles: Mapping[str, np.ndarray],
                         limbs: Sequence[Limb], *, efficiency: float = 1.0,
                         move_threshold: float = DEFAULT_MOVE_THRESHOLD, g: float = G) -> Effort:
    """Seated effort, report eq. 61: sum_i m_i (r_i^2 Dtheta_i^2/Dt_i^2 + g r_i Dcos(theta'_i)).

    For each limb i two terms (J): ``<name>_rotation``, the sum over its movements of
    m_i r_i^2 Dtheta_i^2 / Dt_i^2, and ``<name>_gravity``, the sum over half periods
    of m_i g r_i |Dcos theta'_i|, theta'_i = limb angle (+ offset) + theta, the change
    taken from the start to the end of each half period, i.e. between successive
    turning points of theta (:func:`swings`; the report's signed Dcos would telescope to
    a single difference over an episode, so the work against gravity is counted
    positive in each half period). The report applies no muscle efficiency; ``efficiency`` (default 1)
    divides every term.

    Args:
        t: (T,) s. theta: (T,) swing angle, rad.
        limb_angles: limb name -> (T,) angle relative to the rope, rad.
    """
    if not 0 < efficiency <= 1:
        raise ValueError(f"efficiency must be in (0, 1], got {efficiency}")
    t = np.asarray(t, dtype=float)
    theta = np.asarray(theta, dtype=float)
    terms: dict[str, float] = {}
    halves = swings(theta)
    for limb in limbs:
        q = np.asarray(limb_angles[limb.name], dtype=float)
        rot = _kinetic_movement_term(limb.mass, limb.radius, movements(t, q, move_threshold))
        c = np.cos(q + limb.offset + theta)
        grav = sum(limb.mass * g * limb.radius * abs(c[b] - c[a]) for a, b in halves)
        terms[f"{limb.name}_rotation"] = rot / efficiency
        terms[f"{limb.name}_gravity"] = grav / efficiency
    return Effort.of(terms)


def seated_effort(rec: Recording, limbs: Sequence[Limb], *, efficiency: float = 1.0,
                  move_threshold: float = DEFAULT_MOVE_THRESHOLD) -> Effort:
    """Eq. 61 of a recorded seated episode; each limb's angle is ``rec.q`` of its joint."""
    angles = {limb.name: rec.q[:, _joint(rec, limb.joint)] for limb in limbs}
    return seated_effort_arrays(rec.t, rec.theta, angles, limbs, efficiency=efficiency,
                                move_threshold=move_threshold)


def barbell_effort(t: np.ndarray, theta: np.ndarray, alpha: np.ndarray, *, end_mass: float, arm: float,
                   efficiency: float = 1.0, move_threshold: float = DEFAULT_MOVE_THRESHOLD,
                   g: float = G) -> Effort:
    """Report eq. 62 for the barbell: e = m (2 a^2 Dalpha^2/Dt^2 + 2 g a Dcos(theta)), J.

    Terms: ``rotation``, the sum over body movements of 2 m a^2 Dalpha^2/Dt^2 (two end
    masses m at radius a), and ``gravity``, the sum over half periods (turning point to
    turning point, :func:`swings`) of 2 m g a |Dcos theta|.
    ``efficiency`` (default 1, as the report) divides both.

    Args:
        t: (T,) s. theta: (T,) swing angle, rad. alpha: (T,) body angle relative to the rope, rad.
        end_mass: m, kg. arm: a, m.
    """
    theta = np.asarray(theta, dtype=float)
    rot = _kinetic_movement_term(2.0 * end_mass, arm, movements(t, alpha, move_threshold))
    c = np.cos(theta)
    grav = sum(2.0 * end_mass * g * arm * abs(c[b] - c[a]) for a, b in swings(theta))
    return Effort.of({"rotation": rot / efficiency, "gravity": grav / efficiency})


# --------------------------------------------------------------------------- per step, eq. 72 / 74

def joint_accelerations(rec: Recording) -> np.ndarray:
    """(T, J) joint accelerations by backward difference of ``rec.qd``, row 0 = 0 (rad/s^2 or m/s^2)."""
    acc = np.zeros_like(rec.qd, dtype=float)
    if len(rec.t) > 1:
        acc[1:] = np.diff(rec.qd, axis=0) / np.diff(rec.t)[:, None]
    return acc


def step_effort(rec: Recording, b: Mapping[str, float], c: Mapping[str, float]) -> Effort:
    """Report eq. 72 summed over the episode: sum_t sum_i (B_i alpha_dot_i^2 + C_i alpha_ddot_i^2).

    Terms ``B_<joint>`` = B_i sum_t alpha_dot^2 and ``C_<joint>`` = C_i sum_t alpha_ddot^2
    for each joint named in ``b`` / ``c`` (joints not named carry no weight). The sum is
    over control steps, as in the seed, so it depends on the control rate; B_i is in
    effort units s^2/rad^2 and C_i in effort units s^4/rad^2 (unit "-": the report's
    weights are tuned, not physical).

    Raises:
        ValueError: a weight names a joint that is not in the recording.
    """
    acc = joint_accelerations(rec)
    terms: dict[str, float] = {}
    for name, w in b.items():
        terms[f"B_{name}"] = w * float(np.sum(rec.qd[:, _joint(rec, name)] ** 2))
    for name, w in c.items():
        terms[f"C_{name}"] = w * float(np.sum(acc[:, _joint(rec, name)] ** 2))
    return Effort.of(terms, unit="-")


def hand_foot_penalty(rec: Recording, weight: float = 1.0) -> float:
    """sum_t weight |Dd_t| of eq. 74, with Dd_t = ``rec.hand_gap`` (m): 0 for an empty gap record.

    Erratum: eq. 74 writes F = A theta_max^2 - sum_t (E_t - Dd_t), which *rewards* a
    hand-foot mismatch; the penalty must add to the effort, F = A theta_max^2 -
    sum_t (E_t + weight |Dd_t|). Units: weight's unit per metre.
    """
    gap = np.asarray(rec.hand_gap, dtype=float)
    return float(weight * np.sum(np.abs(gap))) if gap.size else 0.0


# --------------------------------------------------------------------------- work and torque

def mechanical_work(rec: Recording) -> Effort:
    """Actuator work from ``rec.work``: terms ``positive`` (>= 0) and ``negative`` (<= 0), J.

    Each control step's work of each joint is counted as positive or negative as a
    whole; the total is the net work.
    """
    positive, negative = split_work(rec.work)
    return Effort.of({"positive": float(positive), "negative": float(negative)})


def metabolic_energy(rec: Recording, efficiency: float = MUSCLE_EFFICIENCY_SEED,
                     negative_efficiency: float = NEGATIVE_WORK_EFFICIENCY) -> Effort:
    """Metabolic estimate W+/efficiency + |W-|/1.2 (Margaria), J.

    Terms ``positive`` = W+/efficiency and ``negative`` = |W-|/negative_efficiency.
    Default efficiency is the report's 0.15 (Margaria used 0.25; cycling 0.20-0.26).
    """
    if not 0 < efficiency <= 1 or negative_efficiency <= 0:
        raise ValueError("efficiencies must be positive (and efficiency <= 1)")
    mw = mechanical_work(rec)
    return Effort.of({"positive": mw.terms["positive"] / efficiency,
                      "negative": abs(mw.terms["negative"]) / negative_efficiency})


def torque_squared(rec: Recording) -> Effort:
    """Integral of tau^2 dt per joint from ``rec.tau_sq``, N^2 m^2 s (N^2 s for prismatic joints)."""
    tsq = np.asarray(rec.tau_sq, dtype=float)
    return Effort.of({name: float(tsq[:, j].sum()) for j, name in enumerate(rec.joint_names)}, unit="N^2 m^2 s")
