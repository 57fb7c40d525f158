"""Hinged (double-pendulum) standing model with a driven lower length (report 2.5, 2.6.6, figs 16-17).

A massless upper rod of length l1 from the pivot to a hinge of mass m1; from
the hinge a massless lower rod of prescribed length l2(t) to the rider, mass m2.
Angles theta1, theta2 are absolute, from the downward vertical. With
d = theta1 - theta2, s = sin d, c = cos d, the Lagrangian is the report's eq. 15
(which is right), and the Euler-Lagrange equations, derived here afresh, are::

    (m1+m2) l1^2 th1'' + m2 l1 l2 c th2'' = -m2 l1 l2 s th2'^2 - 2 m2 l1 l2' c th2'
                                           + m2 l1 l2'' s - (m1+m2) g l1 sin th1 + Q1
    m2 l1 l2 c th1'' + m2 l2^2 th2''      =  m2 l1 l2 s th1'^2 - 2 m2 l2 l2' th2'
                                           - m2 g l2 sin th2 + Q2

with viscous friction Q1 = -c_pivot th1' + c_hinge (th2' - th1'),
Q2 = -c_hinge (th2' - th1'). **Report erratum**: eq. 16 (th1'' = -(g/l1) sin th1)
drops every coupling term, as if the rider did not hang from the hinge, and
eq. 17 inherits that; the l2'' s term (the rider's push along the lower rod
acting on the hinge) is missing from both.

Energy datum: hinge and rider at their lowest, E = T + (m1+m2) g l1 (1 - cos th1)
+ m2 g (l2_max - l2 cos th2). The length actuator delivers
P = m2 (l2'' - l1 th1'' s - l1 th1'^2 c - l2 th2'^2 - g cos th2) l2'.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..constants import G
from ..errors import UserError
from ..params import param
from .base import Drive, Trajectory, constant_drive, integrate, smooth_square_drive, time_grid
from .switching import run_switched, sample


def hinged_accel(th1, th2, w1, w2, l2, l2d, l2dd, m1, m2, l1, c_pivot, c_hinge, g=G):
    """(theta1'', theta2'') of the hinged model, rad/s^2; accepts floats or arrays."""
    d = th1 - th2
    s, c = np.sin(d), np.cos(d)
    q1 = -c_pivot * w1 + c_hinge * (w2 - w1)
    q2 = -c_hinge * (w2 - w1)
    a11 = (m1 + m2) * l1 ** 2
    a12 = m2 * l1 * l2 * c
    a22 = m2 * l2 ** 2
    b1 = (-m2 * l1 * l2 * s * w2 ** 2 - 2 * m2 * l1 * l2d * c * w2 + m2 * l1 * l2dd * s
          - (m1 + m2) * g * l1 * np.sin(th1) + q1)
    b2 = m2 * l1 * l2 * s * w1 ** 2 - 2 * m2 * l2 * l2d * w2 - m2 * g * l2 * np.sin(th2) + q2
    det = a11 * a22 - a12 * a12
    return (a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det


@dataclass(frozen=True)
class HingedParams:
    """Hinged standing swing: rope hinged at l1, rider at the end of a driven lower rod."""
    l1: float = param(1.25, "m", "pivot to hinge", positive=True)
    l_stand: float = param(1.0, "m", "hinge to rider standing (short)", positive=True)
    l_squat: float = param(1.4, "m", "hinge to rider squatting (long)", positive=True)
    m1: float = param(5.0, "kg", "hinge mass", positive=True)
    m2: float = param(70.0, "kg", "rider mass", positive=True)
    c_pivot: float = param(0.0, "N m s/rad", "viscous friction at the pivot", nonneg=True)
    c_hinge: float = param(50.0, "N m s/rad", "viscous friction at the hinge (the report needed a lot)", nonneg=True)
    drive: str = param("adaptive", "-", "square: eq. 18 at twice the small-amplitude frequency (fig. 16); "
                       "adaptive: switch on the rider's zero crossings and turning points (fig. 17); "
                       "constant: l2 = l_stand (for energy checks)", choices=("square", "adaptive", "constant"))
    delta: float = param(0.1, "-", "square-wave sharpness (drive=square)", positive=True)
    switch_time: float = param(0.2, "s", "duration of one stand or squat (drive=adaptive)", positive=True)
    theta0_deg: float = param(10.0, "deg", "initial angle of both rods")
    duration: float = param(30.0, "s", "simulated time", positive=True)
    sample_hz: float = param(100.0, "Hz", "output sample rate", positive=True)

    def check(self) -> None:
        if self.l_squat <= self.l_stand:
            raise UserError(f"l_squat ({self.l_squat:g} m) must be longer than l_stand ({self.l_stand:g} m)")


def _rhs(p: HingedParams, drive: Drive):
    def f(t, y):
        l2, l2d, l2dd = drive(t)
        a1, a2 = hinged_accel(y[0], y[1], y[2], y[3], float(l2), float(l2d), float(l2dd),
                              p.m1, p.m2, p.l1, p.c_pivot, p.c_hinge)
        return [y[2], y[3], a1, a2]
    return f


def run_hinged(p: HingedParams) -> Trajectory:
    """Integrate the hinged model; ``theta`` is the upper rod, ``extra`` holds the rider's rod."""
    th0 = math.radians(p.theta0_deg)
    y0 = np.array([th0, th0, 0.0, 0.0])
    t = time_grid(p.duration, p.sample_hz)
    events = {}
    if p.drive == "adaptive":
        run = run_switched(lambda d: _rhs(p, d), y0, p.duration, p.l_stand, p.l_squat, p.switch_time, 1, 3)
        y, l2, l2d, l2dd = sample(run, t)
        events = {"stand_s": run.stand_times, "squat_s": run.squat_times}
    else:
        if p.drive == "square":
            mean = 0.5 * (p.l_stand + p.l_squat)
            w = 2.0 * math.sqrt(G / (p.l1 + mean))
            drive = smooth_square_drive(mean, 0.5 * (p.l_squat - p.l_stand), w, p.delta)
            max_step = p.delta / w / 4
        else:
            drive, max_step = constant_drive(p.l_stand), np.inf
        y = integrate(_rhs(p, drive), y0, t, max_step)
        l2, l2d, l2dd = drive(t)
    return hinged_trajectory(t, y, l2, l2d, l2dd, p, events)


def hinged_trajectory(t, y, l2, l2d, l2dd, p: HingedParams, events: dict) -> Trajectory:
    """Energy and powers of a sampled hinged run (module docstring)."""
    th1, th2, w1, w2 = y
    d = th1 - th2
    s, c = np.sin(d), np.cos(d)
    m1, m2, l1 = p.m1, p.m2, p.l1
    kin = 0.5 * (m1 + m2) * l1 ** 2 * w1 ** 2 + 0.5 * m2 * (
        l2d ** 2 + l2 ** 2 * w2 ** 2 + 2 * l1 * l2 * w1 * w2 * c - 2 * l1 * w1 * l2d * s)
    l2max = p.l_squat if p.drive != "constant" else p.l_stand
    pot = (m1 + m2) * G * l1 * (1 - np.cos(th1)) + m2 * G * (l2max - l2 * np.cos(th2))
    a1, _ = hinged_accel(th1, th2, w1, w2, l2, l2d, l2dd, m1, m2, l1, p.c_pivot, p.c_hinge)
    power = m2 * (l2dd - l1 * a1 * s - l1 * w1 ** 2 * c - l2 * w2 ** 2 - G * np.cos(th2)) * l2d
    fric = -p.c_pivot * w1 ** 2 - p.c_hinge * (w2 - w1) ** 2
    return Trajectory("hinged_standing", t, th1, w1, kin + pot, l2, l2d, power, fric, "length", "m",
                      extra={"theta2_rad": th2, "theta2_dot_rad_s": w2}, events=events, params=asdict(p))
