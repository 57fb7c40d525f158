"""Simple and variable-length pendulum models (report sections 2.4, 2.6.1-2.6.5).

Point mass ``m`` on a massless rod of prescribed length l(t) (pivot to bob), viscous
damping ``gamma`` (1/s) on the swing angle. Equation of motion (the report's
eq. 13/14 corrected, see below)::

    theta'' = -(g/l) sin(theta) - 2 (l'/l) theta' - gamma theta'

from d/dt(m l^2 theta') = -m g l sin(theta). **Report erratum**: eq. 13 writes the
Lagrangian with l^2 theta''^2 where it should be l'^2 (the radial kinetic
energy), and eq. 14 (theta' = sqrt((l'' - g cos theta)/(2 l))) is not an
equation of motion of this system at all; neither is used here.

Energy datum: the lowest point the bob can reach, ``l_max`` below the pivot, so
E = m/2 (l'^2 + l^2 theta'^2) + m g (l_max - l cos theta) >= 0. The length
actuator delivers power P = m (l'' - l theta'^2 - g cos theta) l' (the radial
generalised force times l'); damping dissipates gamma m l^2 theta'^2.
"""

from __future__ import annotations

import csv
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..constants import G
from ..errors import UserError
from ..params import param
from .base import (Drive, Trajectory, constant_drive, integrate, sine_drive,
                   smooth_square_drive, spline_drive, time_grid)
from .switching import run_switched, sample


def pendulum_rhs(drive: Drive, gamma: float, g: float = G):
    """rhs(t, y) of the variable-length pendulum, y = (theta rad, theta_dot rad/s)."""
    def f(t, y):
        l, ld, _ = drive(t)
        return [y[1], -g / l * math.sin(y[0]) - (2.0 * ld / l + gamma) * y[1]]
    return f


def pendulum_trajectory(model: str, t: np.ndarray, y: np.ndarray, l: np.ndarray, ld: np.ndarray,
                        ldd: np.ndarray, mass: float, gamma: float, l_max: float, params: dict,
                        events: dict | None = None, g: float = G) -> Trajectory:
    """Energy and powers of a sampled pendulum run (see the module docstring)."""
    th, w = y
    energy = 0.5 * mass * (ld ** 2 + l ** 2 * w ** 2) + mass * g * (l_max - l * np.cos(th))
    power = mass * (ldd - l * w ** 2 - g * np.cos(th)) * ld
    fric = -gamma * mass * l ** 2 * w ** 2
    return Trajectory(model, t, th, w, energy, l, ld, power, fric, "length", "m",
                      events=events or {}, params=params)


def _run_driven(model: str, p, drive: Drive, l_max: float, max_step: float = np.inf) -> Trajectory:
    t = time_grid(p.duration, p.sample_hz)
    y = integrate(pendulum_rhs(drive, p.gamma), [math.radians(p.theta0_deg), p.theta_dot0], t, max_step)
    l, ld, ldd = drive(t)
    return pendulum_trajectory(model, t, y, l, ld, ldd, p.mass, p.gamma, l_max, asdict(p))


# --------------------------------------------------------------------------- damped pendulum

@dataclass(frozen=True)
class DampedPendulumParams:
    """Damped simple pendulum (report 2.6.1, figure 7)."""
    length: float = param(2.5, "m", "pivot to bob", positive=True)
    mass: float = param(70.0, "kg", "bob mass", positive=True)
    gamma: float = param(0.1, "1/s", "viscous damping rate: theta'' += -gamma theta'", nonneg=True)
    theta0_deg: float = param(30.0, "deg", "initial angle")
    theta_dot0: float = param(0.0, "rad/s", "initial rate")
    duration: float = param(30.0, "s", "simulated time", positive=True)
    sample_hz: float = param(100.0, "Hz", "output sample rate", positive=True)


def run_damped_pendulum(p: DampedPendulumParams) -> Trajectory:
    """theta'' = -(g/l) sin(theta) - gamma theta' (report 2.6.1)."""
    return _run_driven("damped_pendulum", p, constant_drive(p.length), p.length)


# --------------------------------------------------------------------------- sinusoidal and square wave

@dataclass(frozen=True)
class SinePendulumParams:
    """Pendulum with sinusoidal length l = l_mean + l_amplitude sin(2 w t + phase) (report 2.6.2, figs 8-9).

    w = drive_ratio sqrt(g / l_mean): the length period is half the pendulum
    period. With phase 0 and a release from rest the rider is longest an eighth
    of a period after each turning point and shortest after each bottom pass,
    the growing phase of the parametric resonance.
    """
    l_mean: float = param(3.0, "m", "mean pivot-to-bob length", positive=True)
    l_amplitude: float = param(0.5, "m", "length amplitude", nonneg=True)
    drive_ratio: float = param(1.0, "-", "pendulum frequency assumed by the drive / sqrt(g/l_mean)", positive=True)
    phase_deg: float = param(0.0, "deg", "phase of the length wave")
    mass: float = param(70.0, "kg", "bob mass", positive=True)
    gamma: float = param(0.05, "1/s", "viscous damping rate", nonneg=True)
    theta0_deg: float = param(10.0, "deg", "initial angle")
    theta_dot0: float = param(0.0, "rad/s", "initial rate")
    duration: float = param(60.0, "s", "simulated time", positive=True)
    sample_hz: float = param(100.0, "Hz", "output sample rate", positive=True)

    def check(self) -> None:
        if self.l_amplitude >= self.l_mean:
            raise UserError(f"l_amplitude ({self.l_amplitude:g} m) must be less than l_mean ({self.l_mean:g} m)")


def run_sine_pendulum(p: SinePendulumParams) -> Trajectory:
    """Variable-length pendulum driven by a sinusoidal length (report 2.6.2)."""
    w = 2.0 * p.drive_ratio * math.sqrt(G / p.l_mean)
    drive = sine_drive(p.l_mean, p.l_amplitude, w, math.radians(p.phase_deg))
    return _run_driven("pendulum_sine", p, drive, p.l_mean + p.l_amplitude)


@dataclass(frozen=True)
class SquarePendulumParams(SinePendulumParams):
    """Pendulum with the smooth square-wave length of report eq. 18 (2.6.3-2.6.4, figs 10-14).

    l = l_mean + l_amplitude atan(sin(2 w t + phase)/delta) / atan(1/delta); the
    report's A = l_amplitude / atan(1/delta). The report's cases: delta = 0.01, 0.1, 0.5.
    """
    delta: float = param(0.1, "-", "sharpness of the square wave (smaller = sharper)", positive=True)


def run_square_pendulum(p: SquarePendulumParams) -> Trajectory:
    """Variable-length pendulum driven by the smooth square wave of eq. 18."""
    w = 2.0 * p.drive_ratio * math.sqrt(G / p.l_mean)
    drive = smooth_square_drive(p.l_mean, p.l_amplitude, w, p.delta, math.radians(p.phase_deg))
    # the steepest part of the wave lasts ~ delta / w: keep the step below it
    return _run_driven("pendulum_square", p, drive, p.l_mean + p.l_amplitude, max_step=p.delta / w / 4)


# --------------------------------------------------------------------------- adaptive switching

@dataclass(frozen=True)
class AdaptivePendulumParams:
    """Pendulum whose length switches on its own turning points and zero crossings (report 2.6.5, fig. 15).

    Bang-bang: l_stand while rising, l_squat while falling; each switch is a
    quintic ramp of switch_time started at the event, or instantaneous for
    switch_time = 0 (then the stand conserves m l^2 theta' and the run follows
    the exact half-cycle map of swingbullet.analytic.standing_half_cycle).
    """
    l_stand: float = param(2.5, "m", "pivot-to-bob length standing (short)", positive=True)
    l_squat: float = param(3.5, "m", "pivot-to-bob length squatting (long)", positive=True)
    switch_time: float = param(0.2, "s", "duration of one stand or squat (0 = instantaneous)", nonneg=True)
    mass: float = param(70.0, "kg", "bob mass", positive=True)
    gamma: float = param(0.05, "1/s", "viscous damping rate", nonneg=True)
    theta0_deg: float = param(10.0, "deg", "initial angle")
    theta_dot0: float = param(0.0, "rad/s", "initial rate")
    duration: float = param(60.0, "s", "simulated time", positive=True)
    sample_hz: float = param(100.0, "Hz", "output sample rate", positive=True)

    def check(self) -> None:
        if self.l_squat <= self.l_stand:
            raise UserError(f"l_squat ({self.l_squat:g} m) must be longer than l_stand ({self.l_stand:g} m)")


def _jump(y: np.ndarray, l_old: float, l_new: float) -> np.ndarray:
    """Instantaneous length change: the radial impulse has no torque, m l^2 theta' is conserved."""
    return np.array([y[0], y[1] * (l_old / l_new) ** 2])


def run_adaptive_pendulum(p: AdaptivePendulumParams) -> Trajectory:
    """Bang-bang variable-length pendulum with event-located switches (report 2.6.5)."""
    y0 = [math.radians(p.theta0_deg), p.theta_dot0]
    run = run_switched(lambda d: pendulum_rhs(d, p.gamma), y0, p.duration, p.l_stand, p.l_squat,
                       p.switch_time, 0, 1, _jump)
    t = time_grid(p.duration, p.sample_hz)
    y, l, ld, ldd = sample(run, t)
    return pendulum_trajectory("pendulum_adaptive", t, y, l, ld, ldd, p.mass, p.gamma, p.l_squat, asdict(p),
                               events={"stand_s": run.stand_times, "squat_s": run.squat_times})


# --------------------------------------------------------------------------- given length history

@dataclass(frozen=True)
class LengthHistoryParams:
    """Pendulum driven by a recorded length history l(t_k) (e.g. PyBullet's pendulum).

    The samples are joined by a cubic spline so l' and l'' exist. From the CLI the
    history is a CSV file with a time column and a length column (the defaults
    match ``trajectory.csv`` of ``swingbullet simulate`` for the pendulum).
    """
    history: str = param("", "-", "CSV file with the length history (CLI only)")
    time_column: str = param("t_s", "-", "CSV column holding time, s")
    length_column: str = param("length_q_m", "-", "CSV column holding the pivot-to-bob length, m")
    mass: float = param(70.0, "kg", "bob mass", positive=True)
    gamma: float = param(0.0, "1/s", "viscous damping rate", nonneg=True)
    theta0_deg: float = param(10.0, "deg", "initial angle")
    theta_dot0: float = param(0.0, "rad/s", "initial rate")
    duration: float = param(0.0, "s", "simulated time (0: the whole history)", nonneg=True)
    sample_hz: float = param(100.0, "Hz", "output sample rate", positive=True)


def run_length_history(p: LengthHistoryParams, t_samples: np.ndarray, l_samples: np.ndarray) -> Trajectory:
    """Variable-length pendulum driven by the sampled length ``l_samples`` (m) at ``t_samples`` (s).

    The integration starts at t = 0 (shift the samples if they start later),
    runs for ``p.duration`` or the whole history, and uses max_step = one sample
    interval so that no sharp change of the history is stepped over.
    """
    t_samples = np.asarray(t_samples, dtype=float)
    l_samples = np.asarray(l_samples, dtype=float)
    if l_samples.size and np.any(l_samples <= 0):
        raise ValueError("lengths must be positive")
    drive = spline_drive(t_samples, l_samples)
    duration = p.duration or float(t_samples[-1])
    t = time_grid(duration, p.sample_hz)
    y = integrate(pendulum_rhs(drive, p.gamma), [math.radians(p.theta0_deg), p.theta_dot0], t,
                  max_step=float(np.min(np.diff(t_samples))))
    l, ld, ldd = drive(t)
    return pendulum_trajectory("pendulum_history", t, y, l, ld, ldd, p.mass, p.gamma, float(np.max(l_samples)),
                               asdict(p))


def read_history_csv(path: str, time_column: str, value_column: str) -> tuple[np.ndarray, np.ndarray]:
    """Two columns of a CSV file as float arrays; UserError when the file or a column is missing."""
    file = Path(path)
    if not path or not file.is_file():
        raise UserError(f"history file {path!r} not found: give --param history=FILE.csv")
    with open(file, newline="") as fh:
        rows = list(csv.DictReader(fh))
    if not rows or time_column not in rows[0] or value_column not in rows[0]:
        cols = ", ".join(rows[0]) if rows else "none"
        raise UserError(f"history file {path} needs columns {time_column!r} and {value_column!r} (has: {cols})")
    try:
        t = np.array([float(r[time_column]) for r in rows])
        v = np.array([float(r[value_column]) for r in rows])
    except ValueError:
        raise UserError(f"history file {path}: non-numeric value in {time_column!r} or {value_column!r}") from None
    return t, v


def run_from_history(p: Any, run: Callable[[Any, np.ndarray, np.ndarray], Trajectory],
                     value_column: str) -> Trajectory:
    """CLI entry of a history-driven model: read ``p.history`` (``p.time_column``, ``value_column``), run from t = 0."""
    t, v = read_history_csv(p.history, p.time_column, value_column)
    try:
        return run(p, t - t[0], v)
    except ValueError as exc:
        raise UserError(f"history file {p.history}: {exc}") from None


def run_length_history_cli(p: LengthHistoryParams) -> Trajectory:
    """CLI entry: read ``p.history`` and run :func:`run_length_history`."""
    return run_from_history(p, run_length_history, p.length_column)
