"""Cutting a recorded episode into movements and half periods: the report's "Delta" quantities.

Pure functions of plain arrays, SI units (used by :mod:`swingbullet.effort` and
:mod:`swingbullet.pump_metrics`):

- A *movement* of a joint (or of the centre-of-mass radius) is a stretch
  between two turning points of that coordinate, found with hysteresis
  ``threshold`` (smaller wiggles are not movements). Its size Delta q is the
  difference of the two turning values; its duration Delta t is the time spent
  between 2 % and 98 % of the way, divided by 0.96 (exact for a movement at
  constant speed, and blind to the dwell before and after).
- A *stand* is a movement that shortens ``com_radius`` (pivot to rider's
  centre of mass) by Delta h = -Delta r >= ``min_dh``; a *squat* lengthens it.
- A *half period* of the swing runs between two zero crossings of theta for
  the standing terms (:func:`half_periods`, as in
  :func:`swingbullet.recording.half_cycle_peaks`) and between two turning points
  for the seated eq. 61/62 (:func:`swings`), where the report's Delta cos(theta)
  runs "from the beginning to the end of one half period".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MOVE_FRACTION = 0.02  # a movement's duration is timed from 2 % to 98 % of its size


@dataclass(frozen=True)
class Movement:
    """One monotonic movement of a coordinate.

    ``t_start``/``t_end`` (s) are where a constant-speed motion through the 2 % and 98 %
    points would begin and end (the dwell at the turning values is excluded), so
    ``t_end - t_start == duration``.
    """
    t_start: float
    t_end: float
    delta: float  # change of the coordinate (rad or m), signed
    duration: float  # s, see the module docstring

    @property
    def t_mid(self) -> float:
        return 0.5 * (self.t_start + self.t_end)


def movements(t: np.ndarray, q: np.ndarray, threshold: float) -> list[Movement]:
    """Monotonic movements of ``q`` (rad or m) sampled at ``t`` (s), hysteresis ``threshold``."""
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    if q.size < 2:
        return []
    pivots = [0]
    direction = 0
    ext = 0  # index of the running extremum since the last pivot
    for k in range(1, q.size):
        if direction == 0:
            if q[k] - q[0] >= threshold:
                direction, ext = 1, k
            elif q[0] - q[k] >= threshold:
                direction, ext = -1, k
            continue
        if direction * (q[k] - q[ext]) > 0:
            ext = k
        elif direction * (q[ext] - q[k]) >= threshold:
            pivots.append(ext)
            direction, ext = -direction, k
    if direction != 0:
        pivots.append(ext)
    out = []
    for a, b in zip(pivots[:-1], pivots[1:]):
        dq = q[b] - q[a]
        if abs(dq) < threshold:
            continue
        seg_t, seg_q = t[a:b + 1], (q[a:b + 1] - q[a]) / dq  # 0 -> 1
        t_lo = _first_crossing(seg_t, seg_q, MOVE_FRACTION)
        t_hi = _first_crossing(seg_t, seg_q, 1.0 - MOVE_FRACTION)
        dur = (t_hi - t_lo) / (1.0 - 2.0 * MOVE_FRACTION)
        out.append(Movement(t_lo - MOVE_FRACTION * dur, t_hi + MOVE_FRACTION * dur, float(dq), dur))
    return out


def _first_crossing(t: np.ndarray, x: np.ndarray, level: float) -> float:
    """First time x (rising from 0 to 1) reaches ``level``, linearly interpolated, s."""
    i = int(np.argmax(x >= level))
    if i == 0:
        return float(t[0])
    x0, x1 = x[i - 1], x[i]
    return float(t[i - 1] + (level - x0) / (x1 - x0) * (t[i] - t[i - 1]))


def half_periods(theta: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges (start, end) between successive zero crossings of theta (plus the ends).

    A crossing is placed on whichever of the two samples around the sign change is nearer zero.
    """
    theta = np.asarray(theta, dtype=float)
    s = np.sign(theta)
    cross = []
    for k in range(1, theta.size):
        if s[k] != 0 and s[k - 1] != 0 and s[k] != s[k - 1]:
            cross.append(k if abs(theta[k]) < abs(theta[k - 1]) else k - 1)
    return _ranges([0] + cross + [theta.size - 1])


def swings(theta: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges (start, end) between successive turning points of theta (plus the ends).

    The "half period" of eq. 61/62: from one extreme of the swing to the next.
    """
    theta = np.asarray(theta, dtype=float)
    d = np.diff(theta)
    turns = []
    last = 0.0
    for k in range(1, theta.size - 1):
        if d[k - 1] != 0:
            last = d[k - 1]
        if last * d[k] < 0:
            turns.append(k)
    return _ranges([0] + turns + [theta.size - 1])


def _ranges(edges: list[int]) -> list[tuple[int, int]]:
    return [(a, b) for a, b in zip(edges[:-1], edges[1:]) if b > a]
