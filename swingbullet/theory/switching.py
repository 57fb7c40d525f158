"""Adaptive bang-bang length switching driven by events found on the trajectory (report 2.6.5).

The rule is the time-optimal one (Piccoli & Kulkarni 2005, IEEE Control Systems Mag. 25(4), 48): the
rider is *short* (standing) while the swing rises (theta * theta_dot > 0) and
*long* (squatting) while it falls. Switches are located with solve_ivp events:
a zero crossing of the angle (stand up) and a turning point, theta_dot = 0
(squat). Each switch is a quintic ramp of ``ramp_time`` seconds started at the
event (no events are looked for during a ramp), or, with ``ramp_time = 0`` and
a ``jump`` function, an instantaneous change.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp

from .base import ATOL, RTOL, Drive, constant_drive, ramp_drive


@dataclass
class Piece:
    """One stretch of the integration with a single drive."""
    t0: float
    t1: float
    drive: Drive
    sol: Callable[[np.ndarray], np.ndarray] | None  # dense output y(t); None for a zero-length piece
    y0: np.ndarray


@dataclass
class SwitchedRun:
    """Pieces of an adaptive run and the switch times (s)."""
    pieces: list[Piece]
    stand_times: np.ndarray
    squat_times: np.ndarray


def run_switched(make_rhs: Callable[[Drive], Callable], y0: np.ndarray, t_end: float,
                 q_short: float, q_long: float, ramp_time: float, angle_idx: int, rate_idx: int,
                 jump: Callable[[np.ndarray, float, float], np.ndarray] | None = None) -> SwitchedRun:
    """Integrate with bang-bang switching until ``t_end`` (s).

    Args:
        make_rhs: drive -> rhs(t, y) of the ODE.
        y0: initial state. The rider starts in the posture the rule asks for
            (short if theta*theta_dot > 0, otherwise long), without a switch.
        q_short, q_long: standing and squatting values of the driven length, m.
        ramp_time: duration of each switch, s (0 needs ``jump``).
        angle_idx, rate_idx: indices in y of the swing angle and its rate whose
            zero crossings and turning points trigger the switches.
        jump: (y, q_old, q_new) -> y after an instantaneous switch.
    """
    if ramp_time <= 0 and jump is None:
        raise ValueError("this model needs ramp_time > 0 (no instantaneous jump is defined)")
    y = np.asarray(y0, dtype=float).copy()
    t = 0.0
    rising = y[angle_idx] * y[rate_idx] > 0
    q = q_short if rising else q_long
    pieces: list[Piece] = []
    stands: list[float] = []
    squats: list[float] = []
    at_rest_bottom = y[angle_idx] == 0.0 and y[rate_idx] == 0.0
    while t < t_end:
        drive = constant_drive(q)
        events = None
        if not at_rest_bottom:
            idx = angle_idx if q == q_long else rate_idx

            def ev(tt, yy, i=idx):
                return yy[i]
            ev.terminal = True
            ev.direction = -np.sign(y[idx]) if y[idx] != 0 else 0
            events = ev
        sol = solve_ivp(make_rhs(drive), (t, t_end), y, method="DOP853", rtol=RTOL, atol=ATOL,
                        events=events, dense_output=True)
        if not sol.success:
            raise RuntimeError(f"integration failed: {sol.message}")
        pieces.append(Piece(t, float(sol.t[-1]), drive, sol.sol, y.copy()))
        t, y = float(sol.t[-1]), sol.y[:, -1].copy()
        if sol.status != 1 or t >= t_end:
            break
        q_new = q_short if q == q_long else q_long
        (stands if q_new == q_short else squats).append(t)
        if ramp_time <= 0:
            y = jump(y, q, q_new)
        else:
            t1 = min(t + ramp_time, t_end)
            drive = ramp_drive(t, ramp_time, q, q_new)
            sol = solve_ivp(make_rhs(drive), (t, t1), y, method="DOP853", rtol=RTOL, atol=ATOL,
                            dense_output=True, max_step=ramp_time / 8)
            if not sol.success:
                raise RuntimeError(f"integration failed: {sol.message}")
            pieces.append(Piece(t, t1, drive, sol.sol, y.copy()))
            t, y = t1, sol.y[:, -1].copy()
        q = q_new
    return SwitchedRun(pieces, np.asarray(stands), np.asarray(squats))


def sample(run: SwitchedRun, t_out: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Evaluate the state and the drive of a switched run on ``t_out``.

    Returns ``(y, q, q_dot, q_ddot)`` with y of shape (n_state, len(t_out)). A time
    that falls on a switch takes the state after the switch.
    """
    n = len(run.pieces[0].y0)
    y = np.zeros((n, len(t_out)))
    q = np.zeros(len(t_out))
    qd = np.zeros(len(t_out))
    qdd = np.zeros(len(t_out))
    starts = np.array([p.t0 for p in run.pieces])
    which = np.clip(np.searchsorted(starts, t_out, side="right") - 1, 0, len(run.pieces) - 1)
    for k, piece in enumerate(run.pieces):
        sel = which == k
        if not np.any(sel):
            continue
        tt = np.clip(t_out[sel], piece.t0, piece.t1)
        y[:, sel] = piece.sol(tt) if piece.t1 > piece.t0 else piece.y0[:, None]
        q[sel], qd[sel], qdd[sel] = piece.drive(tt)
    return y, q, qd, qdd
