"""Shared pieces of the scipy models: trajectories, parameters, drives, integration.

A model is a function ``run(params) -> Trajectory``. Its parameters are a frozen
dataclass whose fields carry a unit, a description and a validity rule
(:func:`swingbullet.params.param`, the same fields as the world's parameters);
:func:`build_params` turns command-line strings into one.
A *drive* is the prescribed quantity (rope length, body angle): a callable
``drive(t) -> (q, q_dot, q_ddot)`` that accepts floats or arrays.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from ..errors import UserError
from ..params import check_field, convert_field

RTOL = 1e-9  # relative tolerance of every model integration
ATOL = 1e-11  # absolute tolerance (rad, rad/s)
MAX_ANGLE_DEG = 180.0  # deg: the size of an angle parameter (start angle, rotation, phase), as simulate bounds it

Drive = Callable[[Any], tuple[Any, Any, Any]]


# --------------------------------------------------------------------------- trajectory

@dataclass
class Trajectory:
    """A model run sampled on a uniform time grid, SI units.

    Attributes:
        model: registry name.
        t: (N,) time, s.
        theta: (N,) swing angle from vertical, rad (+ forward).
        theta_dot: (N,) its rate, rad/s.
        energy: (N,) total mechanical energy, J (datum stated by each model).
        drive: (N,) the prescribed quantity: rope length (m) or body angle (rad).
        drive_dot: (N,) its rate (m/s or rad/s).
        drive_power: (N,) power delivered by the actuator that imposes the drive, W.
        friction_power: (N,) power of the modelled friction (<= 0), W.
        drive_name, drive_unit: e.g. ``"length"``, ``"m"``.
        extra: further named columns; the key carries the unit (``"theta2_rad"``).
        events: named arrays of event times, s (e.g. length switches).
        params: the parameters as a plain dict.
    """
    model: str
    t: np.ndarray
    theta: np.ndarray
    theta_dot: np.ndarray
    energy: np.ndarray
    drive: np.ndarray
    drive_dot: np.ndarray
    drive_power: np.ndarray
    friction_power: np.ndarray
    drive_name: str
    drive_unit: str
    extra: dict[str, np.ndarray] = field(default_factory=dict)
    events: dict[str, np.ndarray] = field(default_factory=dict)
    params: dict[str, Any] = field(default_factory=dict)

    def columns(self) -> dict[str, np.ndarray]:
        """Every column keyed by a name that carries its unit."""
        rate = "m_s" if self.drive_unit == "m" else "rad_s"
        cols = {
            "t_s": self.t, "theta_rad": self.theta, "theta_dot_rad_s": self.theta_dot,
            "energy_J": self.energy, f"{self.drive_name}_{self.drive_unit}": self.drive,
            f"{self.drive_name}_rate_{rate}": self.drive_dot, "drive_power_W": self.drive_power,
            "friction_power_W": self.friction_power,
        }
        cols.update(self.extra)
        return cols

    def write_csv(self, path: str | Path) -> None:
        """Write ``trajectory.csv``: one row per sample, units in the header."""
        cols = self.columns()
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(list(cols))
            for row in np.column_stack(list(cols.values())):
                w.writerow([f"{v:.10g}" for v in row])

    def work_balance_error(self) -> np.ndarray:
        """(N,) E(t) - E(0) - integral of (drive + friction) power: zero for exact physics, J."""
        p = self.drive_power + self.friction_power
        w = np.concatenate([[0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(self.t))])
        return self.energy - self.energy[0] - w


# --------------------------------------------------------------------------- parameters

def describe_params(cls: type) -> list[tuple[str, Any, str, str]]:
    """Rows ``(name, default, unit, description)`` of a params dataclass."""
    return [(f.name, f.default, f.metadata["unit"], f.metadata["doc"]) for f in dataclasses.fields(cls)]


def build_params(cls: type, overrides: dict[str, Any] | None = None) -> Any:
    """Construct ``cls`` from ``{name: value}`` (strings are converted), checking every rule.

    Raises:
        UserError: unknown name, wrong type, or a value outside its rule.
    """
    fields = {f.name: f for f in dataclasses.fields(cls)}
    kwargs = {}
    for key, raw in (overrides or {}).items():
        if key not in fields:
            raise UserError(f"unknown parameter {key!r}: choose from {', '.join(fields)}")
        kwargs[key] = convert_field(fields[key], raw, key)
    obj = cls(**kwargs)
    check_params(obj)
    return obj


def check_params(obj: Any) -> None:
    """Apply every field's rules (:func:`swingbullet.params.check_field`; an angle, unit deg, without its own
    bounds within +-:data:`MAX_ANGLE_DEG`, as ``simulate``'s start angle), then ``obj.check()``; UserError."""
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        check_field(f, v, f.name)
        md = f.metadata
        if md.get("unit") == "deg" and md.get("minimum") is None and md.get("maximum") is None \
                and abs(v) > MAX_ANGLE_DEG:
            raise UserError(f"parameter {f.name} must be within +-{MAX_ANGLE_DEG:g} deg, got {v:g}")
    post = getattr(obj, "check", None)
    if callable(post):
        post()


# --------------------------------------------------------------------------- drives

def constant_drive(q0: float) -> Drive:
    """q(t) = q0."""
    def d(t):
        z = np.zeros_like(np.asarray(t, dtype=float))
        return q0 + z, z, z
    return d


def sine_drive(mean: float, amplitude: float, omega: float, phase: float = 0.0) -> Drive:
    """q(t) = mean + amplitude sin(omega t + phase); omega in rad/s."""
    def d(t):
        x = omega * np.asarray(t, dtype=float) + phase
        return (mean + amplitude * np.sin(x), amplitude * omega * np.cos(x),
                -amplitude * omega ** 2 * np.sin(x))
    return d


def smooth_square_drive(mean: float, half_range: float, omega: float, delta: float,
                        phase: float = 0.0) -> Drive:
    """Report eq. 18: q = A atan(sin(omega t + phase)/delta) + q0, normalised so q spans mean +- half_range.

    The report's A is ``half_range / atan(1/delta)``; smaller delta is a sharper square wave.
    """
    c = half_range / math.atan(1.0 / delta)

    def d(t):
        x = omega * np.asarray(t, dtype=float) + phase
        u = np.sin(x) / delta
        ud = omega * np.cos(x) / delta
        udd = -omega ** 2 * np.sin(x) / delta
        den = 1.0 + u * u
        return (mean + c * np.arctan(u), c * ud / den, c * (udd / den - 2.0 * u * ud * ud / den ** 2))
    return d


def ramp_drive(t0: float, duration: float, q_from: float, q_to: float) -> Drive:
    """Quintic smoothstep from q_from at t0 to q_to at t0 + duration (rate and acceleration 0 at both ends)."""
    dq = q_to - q_from

    def d(t):
        u = np.clip((np.asarray(t, dtype=float) - t0) / duration, 0.0, 1.0)
        s = u ** 3 * (10 - 15 * u + 6 * u * u)
        sd = 30 * u * u * (1 - u) ** 2 / duration
        sdd = 60 * u * (1 - u) * (1 - 2 * u) / duration ** 2
        return q_from + dq * s, dq * sd, dq * sdd
    return d


def spline_drive(t_samples: np.ndarray, q_samples: np.ndarray) -> Drive:
    """A sampled history q(t_k) interpolated by a not-a-knot cubic spline (C2: rate and acceleration exist).

    Outside the sampled interval the end values are held (rate and acceleration 0).
    Raises ValueError for fewer than 4 samples, non-increasing times or non-finite values.
    """
    t_samples = np.asarray(t_samples, dtype=float)
    q_samples = np.asarray(q_samples, dtype=float)
    if t_samples.ndim != 1 or t_samples.shape != q_samples.shape or t_samples.size < 4:
        raise ValueError("need matching 1-D time and value arrays with at least 4 samples")
    if not (np.all(np.isfinite(t_samples)) and np.all(np.isfinite(q_samples))):
        raise ValueError("history contains non-finite values")
    if np.any(np.diff(t_samples) <= 0):
        raise ValueError("history times must be strictly increasing")
    cs = CubicSpline(t_samples, q_samples)
    c1, c2 = cs.derivative(1), cs.derivative(2)
    lo, hi = t_samples[0], t_samples[-1]

    def d(t):
        t = np.asarray(t, dtype=float)
        tc = np.clip(t, lo, hi)
        inside = (t >= lo) & (t <= hi)
        return cs(tc), np.where(inside, c1(tc), 0.0), np.where(inside, c2(tc), 0.0)
    return d


# --------------------------------------------------------------------------- integration

MAX_SAMPLES = 10_000_000  # output rows of one model run (about 1 GiB of a few columns)


def time_grid(duration: float, sample_hz: float) -> np.ndarray:
    """Uniform output grid 0 .. duration inclusive, s (UserError beyond MAX_SAMPLES rows)."""
    if not (math.isfinite(duration) and math.isfinite(sample_hz) and duration * sample_hz <= MAX_SAMPLES):
        raise UserError(f"duration {duration:g} s at {sample_hz:g} Hz gives more than {MAX_SAMPLES} samples: "
                        f"shorten duration or lower the sample rate")
    n = int(round(duration * sample_hz))
    return np.linspace(0.0, n / sample_hz, n + 1)


def integrate(rhs: Callable, y0: np.ndarray, t_eval: np.ndarray, max_step: float = np.inf) -> np.ndarray:
    """solve_ivp (DOP853, RTOL/ATOL) of ``rhs`` sampled at ``t_eval``; returns y of shape (n, len(t_eval))."""
    sol = solve_ivp(rhs, (float(t_eval[0]), float(t_eval[-1])), np.asarray(y0, dtype=float),
                    method="DOP853", t_eval=t_eval, rtol=RTOL, atol=ATOL, max_step=max_step)
    if not sol.success:
        raise RuntimeError(f"integration failed: {sol.message}")
    return sol.y


@dataclass(frozen=True)
class ModelSpec:
    """One entry of the model registry.

    Attributes:
        name: registry key (``swingbullet model NAME``).
        summary: one line, with the report section it reproduces.
        params: the params dataclass (fields with units).
        run: ``run(params) -> Trajectory``.
        plot: ``plot(trajectory, out_dir) -> list[Path]`` writing PNGs.
    """
    name: str
    summary: str
    params: type
    run: Callable[[Any], Trajectory]
    plot: Callable[[Trajectory, Path], list[Path]]
