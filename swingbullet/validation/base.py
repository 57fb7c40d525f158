"""Pieces every validation check shares: result rows, plot data, the registry, PyBullet helpers.

A check is a function ``check(quick: bool) -> CheckResult``; it runs PyBullet
scenarios and compares them with a closed form (``swingbullet.analytic``) or a
scipy model (``swingbullet.theory``). ``quick`` shortens the simulated time for
the test suite. Each result holds one or more :class:`Row` (measured value,
reference, error, tolerance, pass) and the curves a plot overlays.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Callable

import numpy as np

from ..episode import run_episode
from ..controllers import Controller
from ..params import load_params
from ..recording import Recording
from ..world import SwingWorld


@dataclass
class Row:
    """One compared number.

    Attributes:
        name: check name, with a suffix when a check gives several rows.
        measured: the PyBullet value, in ``unit``.
        reference: the closed-form or scipy value, in ``unit``.
        error: the compared error (relative, absolute or a share, as ``error_kind`` says).
        tolerance: the largest error that passes, same kind as ``error``; None for an
            informational row that cannot fail.
        passed: error <= tolerance (always True for informational rows).
        unit: unit of measured and reference ("s", "deg", "-", ...).
        error_kind: "rel" (|m - r| / |r|), "abs" (|m - r| in ``unit``), "share" (of the swing energy), ...
        notes: the scenario and its assumptions, one line.
    """
    name: str
    measured: float
    reference: float
    error: float
    tolerance: float | None
    passed: bool
    unit: str
    error_kind: str
    notes: str = ""

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass
class Curve:
    """One line of a plot: x (s or -), y, and whether it comes from PyBullet or the reference."""
    label: str
    x: np.ndarray
    y: np.ndarray
    reference: bool = False


@dataclass
class Plot:
    """Curves to overlay in one PNG."""
    title: str
    xlabel: str
    ylabel: str
    curves: list[Curve] = field(default_factory=list)
    markers: bool = False  # points (per half cycle, per cycle) rather than lines


@dataclass
class CheckResult:
    """What a check returns: its rows and the plots overlaying PyBullet and the reference."""
    rows: list[Row]
    plots: list[Plot] = field(default_factory=list)


@dataclass(frozen=True)
class Check:
    """A registered check: name, one-line summary, and the function that runs it."""
    name: str
    summary: str
    run: Callable[[bool], CheckResult]


def row(name: str, measured: float, reference: float, tolerance: float | None, unit: str,
        kind: str = "rel", notes: str = "", error: float | None = None) -> Row:
    """A :class:`Row` with the error computed from ``kind`` unless given ("rel" or "abs")."""
    if error is None:
        diff = abs(measured - reference)
        error = diff / abs(reference) if kind == "rel" else diff
    ok = True if tolerance is None else bool(np.isfinite(error) and error <= tolerance)
    return Row(name, float(measured), float(reference), float(error),
               None if tolerance is None else float(tolerance), ok, unit, kind, notes)


# --------------------------------------------------------------------------- PyBullet helpers

def make_world(model: str, **overrides: str) -> SwingWorld:
    """A world of ``model`` with dotted parameter overrides (strings, as on the command line)."""
    return SwingWorld(load_params(model, overrides=overrides))


def swing_energy(world: SwingWorld, theta0: float) -> float:
    """Energy of the swing released at ``theta0`` (rad) above its rest in the start posture, J.

    Leaves the world reset at ``theta0``.
    """
    world.reset(0.0)
    e_rest = world.energy()
    world.reset(theta0)
    return world.energy() - e_rest


def record(world: SwingWorld, controller: Controller, duration: float) -> Recording:
    """run_episode from the world's current state; raises RuntimeError if the run blew up."""
    rec = run_episode(world, controller, duration)
    if not rec.ok:
        raise RuntimeError(f"PyBullet run stopped early: {rec.status}")
    return rec


class FunctionController:
    """A controller from a function of time: ``action(t_s) -> action array``; counts control steps."""

    def __init__(self, world: SwingWorld, action: Callable[[float], np.ndarray]) -> None:
        self._dt = world.control_dt
        self._action = action
        self._k = 0

    def reset(self) -> None:
        self._k = 0

    def act(self, obs: np.ndarray) -> np.ndarray:
        a = self._action(self._k * self._dt)
        self._k += 1
        return a


def upward_crossings(t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Times where ``x`` crosses zero upwards, linearly interpolated, s."""
    idx = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    return t[idx] - x[idx] * (t[idx + 1] - t[idx]) / (x[idx + 1] - x[idx])


def turning_points(t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Local maxima of ``x`` refined by a parabola through the three samples around each: (t, x)."""
    i = np.flatnonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:])) + 1
    y0, y1, y2 = x[i - 1], x[i], x[i + 1]
    den = y0 - 2 * y1 + y2
    shift = np.where(den != 0, 0.5 * (y0 - y2) / np.where(den != 0, den, 1.0), 0.0)
    dt = t[1] - t[0]
    return t[i] + shift * dt, y1 - 0.25 * (y0 - y2) * shift


def system_com_state(world: SwingWorld) -> tuple[float, float, float, float, float]:
    """Whole-swing (rope, seat, rider) COM distance and spin about the COM, from link states.

    Returns (d m, theta rad, theta_dot rad/s, L_c kg m^2/s, I_c kg m^2): the pivot-to-COM
    distance, the angle of that line (as ``swing_angle``), its rate, the angular
    momentum about the system COM and the moment of inertia about it, both in the
    swing's sense (counter-clockwise seen from -y, i.e. about -y).

    Uses the world's per-link masses and inertias (``link_masses``, ``link_inertias``).
    """
    pos, vel, omega, orn = world.link_states()
    m = world.link_masses
    inertia_local = world.link_inertias
    mt = float(m.sum())
    rc = (m @ pos) / mt
    vc = (m @ vel) / mt
    px, pz = rc[0], rc[2] - world.pivot_height
    d2 = px * px + pz * pz
    theta = math.atan2(px, -pz)
    theta_dot = (-pz * vc[0] + px * vc[2]) / d2
    lc_y = 0.0
    ic = 0.0
    for k in range(len(m)):
        r = quaternion_matrix(orn[k])
        iw = r @ np.diag(inertia_local[k]) @ r.T
        dr, dv = pos[k] - rc, vel[k] - vc
        lc_y += float(m[k] * (dr[2] * dv[0] - dr[0] * dv[2]) + (iw @ omega[k])[1])
        ic += float(iw[1, 1] + m[k] * (dr[0] ** 2 + dr[2] ** 2))
    return math.sqrt(d2), theta, theta_dot, -lc_y, ic


def quaternion_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3) of a unit quaternion (x, y, z, w), PyBullet's order."""
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def deg(x: float | np.ndarray) -> float | np.ndarray:
    """Radians to degrees."""
    return np.degrees(x)
