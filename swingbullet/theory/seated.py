"""Seated models: the rotating barbell of eq. 56-58 (report 2.10) and the report's Lagrangian model (2.8).

**Barbell (eq. 57-58, right as written).** A rigid body of mass M hangs on a
massless rope of length l (pivot to the body's centre of mass); it turns by
alpha *relative to the rope*, so its absolute angle is theta + alpha::

    L = 1/2 I1 theta'^2 + 1/2 I2 (theta' + alpha')^2 + M g l cos(theta),
    I1 = M l^2,  I2 = body inertia about its centre (barbell: 2 m a^2),
    (I1 + I2) theta'' = -I2 alpha'' - M g l sin(theta) - gamma (I1 + I2) theta'.

Eq. 56 (the unsimplified form) has typos (a theta without a dot, a cos(theta)
that cannot be there); eq. 57 is what it should simplify to and is used. The
report's barbell has three equal masses, M = 3 m; here the central mass is a
parameter. The body motor exerts tau = I2 (theta'' + alpha'') and delivers
P = tau alpha'. Energy datum: the body's centre at its lowest,
E = 1/2 I1 theta'^2 + 1/2 I2 (theta' + alpha')^2 + M g l (1 - cos theta).

**Report drives (eq. 59-60).** The report prescribes alpha'' = -A sin(w0 t)
(A = 1 rad/s^2) or the smooth square wave -A atan(sin(w0 t)/0.01)/atan(100);
started with alpha' = 0 the body angle then drifts at -A/w0 rad/s. Only alpha''
enters the swing equation, so ``centred = true`` (default) starts with the
alpha' that makes the body oscillate about its start instead; theta(t) is the same.

**The report's Lagrangian model (2.8).** Its positions (x2 = l sin th - a sin(al - th),
...) make alpha - theta the barbell's *absolute* angle, so alpha is not the
body-rope angle fig. 20 says it is. Taking the coordinates as written, eq. 33
(V = -3 m g l cos th) and eq. 35-36 are right once the alpha^2 there is read as
a^2 (typo). Errata: eq. 37 is wrong (L depends on alpha only through alpha',
so dL/dalpha = 0), eq. 39 and 45 add a spurious 4 m alpha' (...) term from
differentiating alpha^2 as if it were a^2(t), so eq. 40-42 and 46-48 are wrong.
The correct equation (eq. 47 without that term) is::

    theta'' = (2 a^2 alpha'' - 3 g l sin(theta)) / (3 l^2 + 2 a^2).

Eq. 50 (angular momentum m (l^2 + a^2) theta' + m a^2 alpha') is not that of
the three-mass barbell either; see swingbullet.analytic.seed_eq54_increment.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..constants import G
from ..params import param
from .base import Trajectory, integrate, ramp_drive, sine_drive, spline_drive, time_grid
from .pendulum import run_from_history


def body_rhs(i1: float, i2: float, mgl: float, gamma: float, alpha_ddot):
    """rhs(t, y), y = (theta, theta', alpha, alpha'), of eq. 58 with alpha''(t) prescribed."""
    def f(t, y):
        add = float(alpha_ddot(t))
        thdd = -(i2 * add + mgl * math.sin(y[0])) / (i1 + i2) - gamma * y[1]
        return [y[1], thdd, y[3], add]
    return f


def body_trajectory(model: str, t: np.ndarray, y: np.ndarray, alpha_ddot: np.ndarray, i1: float, i2: float,
                    mgl: float, gamma: float, params: dict, events: dict | None = None) -> Trajectory:
    """Energy and powers of a sampled eq. 58 run (module docstring)."""
    th, w, al, ald = y
    thdd = -(i2 * alpha_ddot + mgl * np.sin(th)) / (i1 + i2) - gamma * w
    energy = 0.5 * i1 * w ** 2 + 0.5 * i2 * (w + ald) ** 2 + mgl * (1 - np.cos(th))
    torque = i2 * (thdd + alpha_ddot)
    return Trajectory(model, t, th, w, energy, al, ald, torque * ald, -gamma * (i1 + i2) * w ** 2,
                      "body_angle", "rad", extra={"body_torque_Nm": torque}, events=events or {},
                      params=params)


# --------------------------------------------------------------------------- barbell, report drives

@dataclass(frozen=True)
class BarbellParams:
    """Seated barbell of report eq. 56-58 (figs 20-25): end masses at +-arm, a central mass."""
    length: float = param(2.0, "m", "pivot to the barbell centre", positive=True)
    arm: float = param(0.4, "m", "centre to each end mass (a)", positive=True)
    end_mass: float = param(20.0, "kg", "each end mass (m)", positive=True)
    central_mass: float = param(20.0, "kg", "central mass (the report: equal to end_mass)", nonneg=True)
    gamma: float = param(0.0, "1/s", "air resistance / friction rate of eq. 58", nonneg=True)
    drive: str = param("sine", "-", "sine: eq. 59; square: eq. 60; fast: one quick rotation by d_beta_deg",
                       choices=("sine", "square", "fast"))
    accel: float = param(1.0, "rad/s^2", "peak alpha'' of the sine / square drive (report: 1)", positive=True)
    drive_ratio: float = param(1.0, "-", "drive angular frequency / sqrt(g/length)", positive=True)
    delta: float = param(0.01, "-", "square-wave sharpness (report eq. 60: 0.01)", positive=True)
    centred: bool = param(True, "-", "start alpha' so the body oscillates about its start (false: seed, drifts)")
    d_beta_deg: float = param(-90.0, "deg", "rotation of the fast drive (relative to the rope)")
    rotation_time: float = param(0.05, "s", "duration of the fast rotation", positive=True)
    t_start: float = param(0.0, "s", "start of the fast rotation", nonneg=True)
    theta0_deg: float = param(0.0, "deg", "initial swing angle (report: 0, from rest)")
    theta_dot0: float = param(0.0, "rad/s", "initial swing rate")
    duration: float = param(60.0, "s", "simulated time", positive=True)
    sample_hz: float = param(100.0, "Hz", "output sample rate", positive=True)

    @property
    def total_mass(self) -> float:
        """M = M_c + 2 m, kg."""
        return self.central_mass + 2.0 * self.end_mass

    @property
    def i_body(self) -> float:
        """I2 = 2 m a^2, kg m^2."""
        return 2.0 * self.end_mass * self.arm ** 2


def _square_profile(delta: float):
    """g(u) = atan(sin u / delta) / atan(1/delta): peak 1, the shape of eq. 60."""
    k = math.atan(1.0 / delta)
    return lambda u: np.arctan(np.sin(u) / delta) / k


def run_barbell(p: BarbellParams) -> Trajectory:
    """Eq. 58 driven by the report's sine (eq. 59) or square (eq. 60) alpha'', or one fast rotation."""
    i1 = p.total_mass * p.length ** 2
    i2 = p.i_body
    mgl = p.total_mass * G * p.length
    w = p.drive_ratio * math.sqrt(G / p.length)
    alpha0 = alpha_dot0 = 0.0
    max_step = np.inf
    if p.drive == "sine":
        def add(t):
            return -p.accel * np.sin(w * np.asarray(t, dtype=float))
        if p.centred:
            alpha_dot0 = p.accel / w
    elif p.drive == "square":
        prof = _square_profile(p.delta)

        def add(t):
            return -p.accel * prof(w * np.asarray(t, dtype=float))
        if p.centred:  # alpha' = alpha'_0 - (A/w) G(u), G = integral of g: start at the mean of G
            u = np.linspace(0.0, 2 * math.pi, 20001)
            gcum = np.concatenate([[0.0], np.cumsum(0.5 * (prof(u[1:]) + prof(u[:-1])) * np.diff(u))])
            alpha_dot0 = p.accel / w * float(np.trapezoid(gcum, u) / (2 * math.pi))
        max_step = p.delta / w
    else:
        ramp = ramp_drive(p.t_start, p.rotation_time, 0.0, math.radians(p.d_beta_deg))

        def add(t):
            return ramp(t)[2]
        max_step = p.rotation_time / 8
    t = time_grid(p.duration, p.sample_hz)
    y0 = [math.radians(p.theta0_deg), p.theta_dot0, alpha0, alpha_dot0]
    y = integrate(body_rhs(i1, i2, mgl, p.gamma, add), y0, t, max_step)
    return body_trajectory(f"barbell_{p.drive}", t, y, add(t), i1, i2, mgl, p.gamma, asdict(p))


# --------------------------------------------------------------------------- given body-angle history

@dataclass(frozen=True)
class BodyHistoryParams:
    """Eq. 58 for a rigid body driven by a recorded body angle beta(t) relative to the rope.

    The defaults are the report's barbell (M = 60 kg, I2 = 2 * 20 kg * (0.4 m)^2);
    the validator passes PyBullet's rider mass, inertia about its centre of mass
    and pivot-to-centre distance.
    """
    history: str = param("", "-", "CSV file with the body-angle history (CLI only)")
    time_column: str = param("t_s", "-", "CSV column holding time, s")
    angle_column: str = param("body_angle_rad", "-", "CSV column holding the body angle relative to the rope, rad")
    length: float = param(2.0, "m", "pivot to the body's centre of mass", positive=True)
    total_mass: float = param(60.0, "kg", "body mass M", positive=True)
    i_body: float = param(6.4, "kg m^2", "body inertia about its own centre of mass (I2)", nonneg=True)
    gamma: float = param(0.0, "1/s", "friction rate of eq. 58", nonneg=True)
    theta0_deg: float = param(0.0, "deg", "initial swing angle")
    theta_dot0: float = param(0.0, "rad/s", "initial swing rate")
    duration: float = param(0.0, "s", "simulated time (0: the whole history)", nonneg=True)
    sample_hz: float = param(100.0, "Hz", "output sample rate", positive=True)


def run_body_history(p: BodyHistoryParams, t_samples: np.ndarray, beta_samples: np.ndarray) -> Trajectory:
    """Eq. 58 driven by the sampled body angle ``beta_samples`` (rad, relative to the rope) at ``t_samples`` (s).

    beta is joined by a cubic spline; beta'' drives the swing. Starts at t = 0.
    """
    drive = spline_drive(t_samples, beta_samples)
    i1 = p.total_mass * p.length ** 2
    mgl = p.total_mass * G * p.length
    duration = p.duration or float(np.asarray(t_samples)[-1])
    t = time_grid(duration, p.sample_hz)
    b0, bd0, _ = drive(0.0)
    y0 = [math.radians(p.theta0_deg), p.theta_dot0, float(b0), float(bd0)]

    def add(tt):
        return drive(tt)[2]
    y = integrate(body_rhs(i1, p.i_body, mgl, p.gamma, add), y0, t,
                  max_step=float(np.min(np.diff(t_samples))))
    y[2], y[3], _ = drive(t)  # the prescribed angle itself, not its double integral
    return body_trajectory("body_history", t, y, add(t), i1, p.i_body, mgl, p.gamma, asdict(p))


def run_body_history_cli(p: BodyHistoryParams) -> Trajectory:
    """CLI entry: read ``p.history`` and run :func:`run_body_history`."""
    return run_from_history(p, run_body_history, p.angle_column)


# --------------------------------------------------------------------------- the report's Lagrangian model

@dataclass(frozen=True)
class SeedSeatedParams:
    """The report's three-mass barbell Lagrangian (section 2.8, eq. 33-47 corrected), alpha prescribed.

    alpha(t) = alpha_amp sin(w t + phase), w = drive_ratio sqrt(g/l); alpha is the
    report's coordinate (barbell absolute angle + theta), see the module docstring.
    """
    length: float = param(2.0, "m", "pivot to the central mass (l)", positive=True)
    arm: float = param(0.4, "m", "central to end mass (a)", positive=True)
    mass: float = param(20.0, "kg", "each of the three masses (m)", positive=True)
    alpha_amp_deg: float = param(30.0, "deg", "amplitude of alpha(t)", nonneg=True)
    drive_ratio: float = param(1.0, "-", "drive angular frequency / sqrt(g/length)", positive=True)
    phase_deg: float = param(0.0, "deg", "phase of alpha(t)")
    theta0_deg: float = param(0.0, "deg", "initial swing angle")
    theta_dot0: float = param(0.0, "rad/s", "initial swing rate")
    duration: float = param(60.0, "s", "simulated time", positive=True)
    sample_hz: float = param(100.0, "Hz", "output sample rate", positive=True)


def run_seed_seated(p: SeedSeatedParams) -> Trajectory:
    """theta'' = (2 a^2 alpha'' - 3 g l sin theta)/(3 l^2 + 2 a^2) (eq. 47 corrected)."""
    l, a, m = p.length, p.arm, p.mass
    w = p.drive_ratio * math.sqrt(G / l)
    drive = sine_drive(0.0, math.radians(p.alpha_amp_deg), w, math.radians(p.phase_deg))
    den = 3 * l * l + 2 * a * a

    def f(t, y):
        add = float(drive(t)[2])
        return [y[1], (2 * a * a * add - 3 * G * l * math.sin(y[0])) / den]

    t = time_grid(p.duration, p.sample_hz)
    th, w_ = integrate(f, [math.radians(p.theta0_deg), p.theta_dot0], t)
    al, ald, aldd = drive(t)
    thdd = (2 * a * a * aldd - 3 * G * l * np.sin(th)) / den
    energy = 0.5 * m * (3 * l * l * w_ ** 2 + 2 * a * a * (ald - w_) ** 2) + 3 * m * G * l * (1 - np.cos(th))
    q_alpha = 2 * m * a * a * (aldd - thdd)
    return Trajectory("seated_seed_lagrangian", t, th, w_, energy, al, ald, q_alpha * ald, np.zeros_like(t),
                      "alpha", "rad", extra={"alpha_torque_Nm": q_alpha}, params=asdict(p))
