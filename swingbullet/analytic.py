"""Closed-form swing physics: the anchors the simulators are held to.

Pure functions, SI units (m, kg, s, rad). Every result cites the group's report
(README, References: section and equation numbers) or a published source, or is
derived in its docstring, and says where the report is wrong.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.special

from .constants import G


# --------------------------------------------------------------------------- period

def small_period(length: float, g: float = G) -> float:
    """Small-amplitude period T0 = 2 pi sqrt(l/g), s (length in m, g in m/s^2)."""
    _positive(length=length, g=g)
    return 2.0 * math.pi * math.sqrt(length / g)


def exact_period(length: float, theta0: float, g: float = G) -> float:
    """Exact period of a simple pendulum released from rest at ``theta0``, s.

    T = 4 sqrt(l/g) K(m), m = sin^2(theta0/2) (the exact pendulum period); K is the
    complete elliptic integral of the first kind, and ``scipy.special.ellipk``
    takes the *parameter* m (not the modulus k = sqrt(m)).

    Args:
        length: pivot to bob, m.
        theta0: amplitude, rad, with ``|theta0| < pi``.
        g: gravitational acceleration, m/s^2.
    """
    _positive(length=length, g=g)
    if not abs(theta0) < math.pi:
        raise ValueError(f"theta0 must satisfy |theta0| < pi, got {theta0}")
    m = math.sin(theta0 / 2.0) ** 2
    return 4.0 * math.sqrt(length / g) * float(scipy.special.ellipk(m))


def period_ratio(theta0: float) -> float:
    """T / T0 at amplitude ``theta0`` (rad): 1.00191 at 10 deg ... 1.18034 at 90 deg."""
    return exact_period(1.0, theta0, 1.0) / small_period(1.0, 1.0)


# --------------------------------------------------------------------------- standing pump

def standing_half_cycle(theta_n: float, l_squat: float, l_stand: float) -> float:
    """Amplitude after one half cycle of ideal standing pumping, rad.

    Point-mass rider, instantaneous length changes: squat (l_stand -> l_squat)
    at the turning point theta_n, where theta_dot = 0 so no energy changes; fall
    to the bottom; stand (l_squat -> l_stand) at theta = 0 conserving the angular
    momentum m l^2 theta_dot (report eq. 4-7); rise to theta_{n+1}. Energy on each
    leg gives the exact map (Wirkus, Rand & Ruina 1998, College Math. J. 29, 266)::

        1 - cos(theta_{n+1}) = (l_squat / l_stand)^3 (1 - cos(theta_n)).

    The report's eq. 7 is the angular-velocity step of this map; its small
    amplitude form is theta_{n+1} = (l_squat/l_stand)^(3/2) theta_n
    (:func:`standing_small_amplitude_factor`). If the right-hand side exceeds 2
    the swing goes over the top and ``pi`` is returned.

    Args:
        theta_n: turning-point amplitude, rad (sign ignored; result >= 0).
        l_squat: pivot-to-centre-of-mass length squatting (long), m.
        l_stand: pivot-to-centre-of-mass length standing (short), m.
    """
    _positive(l_squat=l_squat, l_stand=l_stand)
    return _from_one_minus_cos((l_squat / l_stand) ** 3 * (1.0 - math.cos(theta_n)))


def standing_small_amplitude_factor(l_squat: float, l_stand: float) -> float:
    """theta_{n+1}/theta_n per half cycle at small amplitude: (l_squat/l_stand)^(3/2), -."""
    _positive(l_squat=l_squat, l_stand=l_stand)
    return (l_squat / l_stand) ** 1.5


def rigid_rider_ratio(l_squat: float, l_stand: float, k: float) -> float:
    """(1 - cos theta) ratio per half cycle for a rigid rider, -.

    The rider is a rigid body of radius of gyration ``k`` (m) about its own
    centre of mass, turning with the rope; ``l_squat``/``l_stand`` are the pivot
    to centre-of-mass distances (m). Angular momentum M (l^2 + k^2) theta_dot is
    conserved through the stand at the bottom, so::

        ratio = (l_s / l_t) (l_s^2 + k^2) / (l_t^2 + k^2),

    which is (l_s/l_t)^3 for k = 0.
    """
    _positive(l_squat=l_squat, l_stand=l_stand)
    if k < 0:
        raise ValueError(f"k must be >= 0, got {k}")
    return (l_squat / l_stand) * (l_squat ** 2 + k ** 2) / (l_stand ** 2 + k ** 2)


def rigid_rider_half_cycle(theta_n: float, l_squat: float, l_stand: float, k: float) -> float:
    """Amplitude after one half cycle for a rigid rider (see :func:`rigid_rider_ratio`), rad."""
    return _from_one_minus_cos(rigid_rider_ratio(l_squat, l_stand, k) * (1.0 - math.cos(theta_n)))


@dataclass(frozen=True)
class PumpCount:
    """How many pumps an ideal standing rider needs.

    Attributes:
        half_cycles: number of half cycles (one squat at a turning point plus one
            stand at the bottom each) until the amplitude reaches the target.
        length_changes: the report's n (eq. 70/71, ML1 section 3): the number of
            length changes, squats plus stands, = 2 * half_cycles for a rider who
            starts standing at rest at theta0 (the first act is the squat).
    """
    half_cycles: int
    length_changes: int


def pumps_to_reach(theta0: float, theta_target: float, l_squat: float, l_stand: float,
                   max_half_cycles: int = 100_000) -> PumpCount:
    """Fewest pumps of the exact map :func:`standing_half_cycle` from ``theta0`` to ``theta_target``.

    Args:
        theta0: starting amplitude (rider standing, at rest), rad, > 0.
        theta_target: amplitude to reach, rad, 0 < theta_target <= pi.
        l_squat, l_stand: pivot-to-centre-of-mass lengths, m (l_squat > l_stand).
    Raises:
        ValueError: if the target cannot be reached (theta0 = 0: a variable
            length pendulum cannot start from rest; or l_squat <= l_stand).
    """
    if not 0.0 < theta_target <= math.pi:
        raise ValueError(f"theta_target must be in (0, pi], got {theta_target}")
    th = abs(theta0)
    if th >= theta_target:
        return PumpCount(0, 0)
    if th == 0.0 or l_squat <= l_stand:
        raise ValueError("target unreachable: need theta0 != 0 and l_squat > l_stand")
    for n in range(1, max_half_cycles + 1):
        th = standing_half_cycle(th, l_squat, l_stand)
        if th >= theta_target * (1.0 - 1e-12):
            return PumpCount(n, 2 * n)
    raise ValueError(f"target not reached in {max_half_cycles} half cycles")


def sinusoidal_growth_rate(eps: float, omega0: float) -> float:
    """Exponential growth rate s of the amplitude under l = l0 (1 + eps cos(2 omega0 t)), 1/s.

    Small amplitude, small eps, best phase: theta ~ exp(s t) with
    s = (3/4) eps omega0 (averaging the corrected equation
    theta'' + 2 (l'/l) theta' + (g/l) theta = 0: the Mathieu term gives eps w0/4,
    the Coriolis term 2 (l'/l) theta' gives eps w0/2).

    Args:
        eps: relative length modulation, -.
        omega0: sqrt(g/l0), rad/s.
    """
    return 0.75 * eps * omega0


# --------------------------------------------------------------------------- seated pump

def seated_increment(d_beta: float, i_body: float, total_mass: float, length: float) -> float:
    """Change of swing angle when the body turns fast by ``d_beta`` relative to the rope, rad.

    Angular momentum about the pivot, (M l^2 + I_b) theta_dot + I_b beta_dot, is
    conserved through a rotation too fast for gravity to act (report eq. 49-53,
    corrected), so::

        d_theta = -d_beta I_b / (I_b + M l^2).

    Done at a turning point, |d_theta| is the gain in amplitude; the sign says
    the rope swings opposite to the body (Case & Swanson 1990, Am. J. Phys. 58,
    463, give the magnitude).

    Args:
        d_beta: body rotation relative to the rope, rad.
        i_body: moment of inertia of the body about its own centre of mass, kg m^2.
        total_mass: everything at the end of the rope (body), kg.
        length: pivot to the body's centre of mass, m.
    """
    _positive(total_mass=total_mass, length=length)
    if i_body < 0:
        raise ValueError(f"i_body must be >= 0, got {i_body}")
    return -d_beta * i_body / (i_body + total_mass * length ** 2)


def barbell_increment(d_beta: float, end_mass: float, arm: float, length: float,
                      central_mass: float = 0.0) -> float:
    """:func:`seated_increment` for a barbell: central mass M_c, end masses m at +-a, rad.

    d_theta = -d_beta 2 m a^2 / ((M_c + 2 m) l^2 + 2 m a^2) (Case & Swanson 1990).
    The report's barbell (fig. 20) has three equal masses, i.e. M_c = m.

    Args:
        d_beta: body rotation relative to the rope, rad.
        end_mass: each end mass m, kg.
        arm: distance a of each end mass from the centre, m.
        length: pivot to the centre of the barbell, m.
        central_mass: M_c, kg.
    """
    if central_mass < 0:
        raise ValueError(f"central_mass must be >= 0, got {central_mass}")
    return seated_increment(d_beta, 2.0 * end_mass * arm ** 2, central_mass + 2.0 * end_mass, length)


def seed_eq54_increment(arm: float, length: float, d_beta: float = math.pi / 2) -> float:
    """The report's eq. 54, |d_theta| = d_beta a^2 / (l^2 + a^2), rad (d_beta = pi/2 in the report).

    Erratum: eq. 50 writes the angular momentum as m (l^2 + a^2) theta_dot + m a^2
    alpha_dot, which is the barbell *without* its central mass; the report's own
    barbell has three equal masses. Eq. 54 is therefore the special case M_c = 0
    of :func:`barbell_increment` and overstates the gain otherwise (with M_c = m
    the right answer is d_beta 2 a^2 / (3 l^2 + 2 a^2)).
    """
    return abs(barbell_increment(d_beta, 1.0, arm, length, 0.0))


# --------------------------------------------------------------------------- double pendulum

@dataclass(frozen=True)
class NormalModes:
    """Normal modes of a linearised two-link chain.

    Attributes:
        omega: (2,) angular frequencies, rad/s, ascending (slow in-phase, fast out-of-phase).
        shapes: (2, 2) column j is the mode shape (theta1, theta2) of omega[j], theta1 = 1.
        mass_matrix: (2, 2) M at theta = 0, kg m^2.
        stiffness_matrix: (2, 2) K, N m/rad.
    """
    omega: np.ndarray
    shapes: np.ndarray
    mass_matrix: np.ndarray
    stiffness_matrix: np.ndarray

    @property
    def frequency_hz(self) -> np.ndarray:
        """(2,) frequencies, Hz."""
        return self.omega / (2.0 * math.pi)


def double_pendulum_modes(m1: float, m2: float, l1: float, l2: float, I1: float, I2: float,
                          c1: float, c2: float, g: float = G) -> NormalModes:
    """Normal modes of a compound double pendulum about the hanging rest state.

    Link 1 hangs from a fixed pivot; link 2 hangs from a hinge at distance l1
    from the pivot on link 1. Angles theta1, theta2 are absolute (from vertical).
    Linearising T and V about theta = 0 gives M theta'' + K theta = 0 with::

        M = [[I1 + m1 c1^2 + m2 l1^2, m2 l1 c2],
             [m2 l1 c2,               I2 + m2 c2^2]]
        K = diag((m1 c1 + m2 l1) g, m2 c2 g)

    and det(K - w^2 M) = 0 is solved as a generalised symmetric eigenproblem
    (scipy.linalg.eigh).

    Args:
        m1, m2: link masses, kg.
        l1, l2: link lengths (pivot to hinge, hinge to tip), m. l2 does not
            enter the linear dynamics (only c2 and I2 do); it is checked for
            consistency (c2 <= l2).
        I1, I2: moments of inertia about each link's own centre of mass, kg m^2.
        c1: pivot to link 1 centre of mass, m. c2: hinge to link 2 centre of mass, m.
        g: m/s^2.
    """
    _positive(m1=m1, m2=m2, l1=l1, l2=l2, c2=c2, g=g)
    if c1 < 0 or I1 < 0 or I2 < 0 or c2 > l2 * (1 + 1e-12) or c1 > l1 * (1 + 1e-12):
        raise ValueError("need 0 <= c1 <= l1, 0 < c2 <= l2, I1, I2 >= 0")
    M = np.array([[I1 + m1 * c1 ** 2 + m2 * l1 ** 2, m2 * l1 * c2],
                  [m2 * l1 * c2, I2 + m2 * c2 ** 2]])
    K = np.diag([(m1 * c1 + m2 * l1) * g, m2 * c2 * g])
    w2, vec = scipy.linalg.eigh(K, M)
    shapes = vec / vec[0:1, :]
    return NormalModes(np.sqrt(w2), shapes, M, K)


# --------------------------------------------------------------------------- damping laws

def damping_ratio(viscous: float, inertia: float, stiffness: float) -> float:
    """zeta = c / (2 sqrt(k I)) for I theta'' + c theta' + k theta = 0, -.

    Args:
        viscous: c, N m s/rad. inertia: I about the pivot, kg m^2.
        stiffness: k = m g d (gravitational stiffness of a compound pendulum), N m/rad.
    """
    _positive(inertia=inertia, stiffness=stiffness)
    return viscous / (2.0 * math.sqrt(stiffness * inertia))


def viscous_decay_ratio(zeta: float) -> float:
    """Ratio of successive same-side peaks per cycle under viscous damping, -.

    exp(-2 pi zeta / sqrt(1 - zeta^2)) (the damped harmonic oscillator), 0 <= zeta < 1.
    """
    if not 0.0 <= zeta < 1.0:
        raise ValueError(f"zeta must be in [0, 1), got {zeta}")
    return math.exp(-2.0 * math.pi * zeta / math.sqrt(1.0 - zeta ** 2))


def coulomb_drop_per_cycle(tau_f: float, mass: float, d: float, g: float = G) -> float:
    """Constant drop in amplitude per full cycle under dry pivot friction, rad.

    For a compound pendulum I theta'' + m g d theta + tau_f sign(theta') = 0
    each half cycle is a harmonic half-oscillation about the offset
    -+tau_f/(m g d), so the amplitude falls by 2 tau_f/(m g d) per half cycle and
    by 4 tau_f / (m g d) per cycle (m g d is the
    gravitational stiffness, N m/rad). Small-amplitude (linear) result; the swing
    sticks once the amplitude is below tau_f/(m g d).

    Args:
        tau_f: friction torque, N m. mass: total mass m, kg.
        d: pivot to centre of mass, m. g: m/s^2.
    """
    _positive(mass=mass, d=d, g=g)
    if tau_f < 0:
        raise ValueError(f"tau_f must be >= 0, got {tau_f}")
    return 4.0 * tau_f / (mass * g * d)


def quadratic_drag_amplitude(theta0: float, t: np.ndarray | float, beta: float,
                             omega: float) -> np.ndarray | float:
    """Amplitude under quadratic drag, theta'' + omega^2 theta + beta theta' |theta'| = 0, rad.

    Averaging the energy loss over a cycle (<|sin|^3> = 4/(3 pi)) gives
    dA/dt = -(4/(3 pi)) beta omega A^2, so A(t) = A0 / (1 + c t) with
    c = 4 beta omega A0 / (3 pi): a 1/(1 + c t) decay.

    Args:
        theta0: initial amplitude A0, rad. t: time, s.
        beta: drag coefficient, 1/rad. omega: angular frequency, rad/s.
    """
    c = 4.0 * beta * omega * abs(theta0) / (3.0 * math.pi)
    return abs(theta0) / (1.0 + c * np.asarray(t, dtype=float))


# --------------------------------------------------------------------------- helpers

def _from_one_minus_cos(x: float) -> float:
    """theta >= 0 with 1 - cos(theta) = x, capped at pi (over the top)."""
    if x >= 2.0:
        return math.pi
    return math.acos(1.0 - x)


def _positive(**values: float) -> None:
    for name, v in values.items():
        if not v > 0:
            raise ValueError(f"{name} must be positive, got {v}")
