"""The servo reference's speed profile (``sim.muscles = bullet``, :mod:`.servo_reference`): a trapezoid per joint.

Plain floats, one joint at a time: the one implementation both :class:`.servo_reference.ServoReference` paths
(with and without the standing rider's hand loop) call at every control step.
"""

from __future__ import annotations

import math

_INF = math.inf


def trapezoid(e: float, v0: float, a: float, vmax: float, T: float) -> tuple[float, float]:
    """A servo reference's move (rad or m) over one control step ``T`` s toward a target ``e`` away, and its
    rate at the step's end, from rate ``v0``: a trapezoidal speed profile.

    Speed at most ``vmax``, changing by at most ``a`` x T, and never faster than the speed from which it can
    still stop at the target braking at ``a`` (discrete: from speed v it travels v^2 / (2 a) + v T / 2 while
    braking), so the reference slows down before the target and stops there. Plain floats: several times
    faster than numpy for 1-5 joints. At the target (``e`` = 0, the usual case between posture changes) the
    result is ``(e, 0.0)`` whatever the rate, since any finite move reaches it: returned at once (the same
    numbers, without the square root), unless an input is not finite or ``a`` is 0 (then as below).
    """
    if e == 0.0 and a != 0.0 and -_INF < a * T + v0 + vmax < _INF:
        return e, 0.0
    return profile_step(e, v0, a, vmax, T)


def profile_step(e: float, v0: float, a: float, vmax: float, T: float) -> tuple[float, float]:
    """:func:`trapezoid` without its shortcut at the target (the arithmetic it stands for)."""
    vs = min(vmax, a * (math.sqrt(0.25 * T * T + 2.0 * abs(e) / a) - 0.5 * T))
    vs = vs if e >= 0 else -vs
    dv = a * T
    v1 = v0 + dv if vs > v0 + dv else (v0 - dv if vs < v0 - dv else vs)
    dr = 0.5 * (v0 + v1) * T
    if abs(dr) >= abs(e):  # reaches or passes the target in this step: end there, at rest
        return e, 0.0
    return dr, v1
