"""Env actions -> world actions, and observation bounds: shared by the env and the policy replayer."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium import spaces

from ..constants import G
from ..errors import UserError
from ..params import Params
from ..world import SwingWorld

THETA_DOT_BOUND = 20.0  # rad/s: bound of the swing rate (about 5x the rate at the bottom after 180 deg)
JOINT_RATE_BOUND = 50.0  # rad/s or m/s: bound of the joint rates
JOINT_MARGIN = 0.5  # rad or m: position bound beyond each joint limit (stops can be penetrated slightly)
FREE_JOINT_BOUND = 4 * math.pi  # rad: position bound of joints without limits


def observation_space(world: SwingWorld, params: Params) -> spaces.Box:
    """The documented bounds of ``world.observation()`` (see swingbullet.envs.swing_env)."""
    lo, hi = [-math.pi, -THETA_DOT_BOUND], [math.pi, THETA_DOT_BOUND]
    for j in world.joints:
        if not j.limited or j.torque_only:
            lo.append(-FREE_JOINT_BOUND), hi.append(FREE_JOINT_BOUND)
        else:
            lo.append(j.lower - JOINT_MARGIN), hi.append(j.upper + JOINT_MARGIN)
    lo += [-JOINT_RATE_BOUND] * len(world.joints)
    hi += [JOINT_RATE_BOUND] * len(world.joints)
    return spaces.Box(np.array(lo), np.array(hi), dtype=np.float64)


def clip_observation(obs: np.ndarray, space: spaces.Box) -> np.ndarray:
    o = np.nan_to_num(np.asarray(obs, dtype=np.float64), nan=0.0)
    return np.clip(o, space.low, space.high)


def _length(params: Params) -> float:
    """Pivot to seat (the pendulum: pivot to standing bob), m."""
    for section, name in (("swing", "length"), ("pendulum", "l_stand")):
        if section in params.sections:
            return float(getattr(params.sections[section], name))
    raise UserError(f"phase_obs needs the swing's length (swing.length or pendulum.l_stand); the {params.model} "
                    f"model has neither: leave phase_obs off")


PHASE_NAMES = ("phase_cos", "phase_sin")  # the phase observations appended with phase_obs=True


class ObservationMap:
    """The world's observation -> the env's: clipped to the documented bounds, and with
    ``phase=True`` two more entries, the swing's phase on the unit circle.

    With ``omega = sqrt(g / L)`` (rad/s, the small-angle rate of a point mass at
    ``L`` = ``swing.length``, the pivot to the seat; the pendulum's ``l_stand``)
    and ``a = sqrt(theta^2 + (theta_dot / omega)^2)`` (rad, the amplitude of a
    harmonic swing through this state): ``phase_cos = theta / a``,
    ``phase_sin = -theta_dot / (omega a)``, i.e. theta = a cos(psi) and
    theta_dot = -a omega sin(psi); both 0 at rest (a = 0). They do not shrink with
    the amplitude as theta and theta_dot do, so a policy that pumps by phase (stand
    at the bottom, squat at the ends: Wirkus, Rand & Ruina 1998) works alike at
    5 deg and at 60 deg. Shared by the env and the policy replayer.
    """

    def __init__(self, world: SwingWorld, params: Params, phase: bool = False) -> None:
        self.phase = bool(phase)
        self._raw = observation_space(world, params)
        self.omega = math.sqrt(G / _length(params)) if self.phase else math.nan  # rad/s
        self.names = tuple(world.observation_names) + (PHASE_NAMES if self.phase else ())
        if self.phase:
            lo, hi = np.append(self._raw.low, [-1.0, -1.0]), np.append(self._raw.high, [1.0, 1.0])
            self.space = spaces.Box(lo, hi, dtype=np.float64)
        else:
            self.space = self._raw

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        o = clip_observation(obs, self._raw)
        if not self.phase:
            return o
        x, y = float(o[0]), -float(o[1]) / self.omega
        a = math.hypot(x, y)
        c, s = (x / a, y / a) if a > 1e-12 else (0.0, 0.0)
        return np.append(o, [min(1.0, max(-1.0, c)), min(1.0, max(-1.0, s))])


class ActionMap:
    """Turns env actions into world actions (in [-1, 1] per joint).

    ``continuous``: the world's own actions. ``discrete``: the rider's ``rate_actions``
    (seated: the 2021 report's table 8; a joint's target moves at the muscle speed while
    its action is chosen, and holds otherwise: the map keeps state, reset it with
    :meth:`reset`), or where it has none its postures (pendulum and standing: stand / squat).
    """

    def __init__(self, world: SwingWorld, params: Params, action_type: str) -> None:
        if action_type not in ("continuous", "discrete"):
            raise UserError(f"action_type must be 'continuous' or 'discrete', got {action_type!r}")
        self.action_type = action_type
        self._start = world.start_action.astype(float)
        nj = len(world.joints)
        self.stateful = False
        if action_type == "continuous":
            self.space: spaces.Space = spaces.Box(-1.0, 1.0, (nj,), dtype=np.float32)
            self.names = tuple(world.action_names)
        elif world.rider.rate_actions:
            table = world.rider.rate_actions
            moved = {a.joint for a in table if a.joint is not None}
            still = [n for n in world.joint_names if n not in moved]
            if still:
                raise UserError(f"the {world.model} rider's discrete actions move {' and '.join(sorted(moved))} "
                                f"only, not {', '.join(still)}: use action_type='continuous'")
            speed = world.rider.servo(params, tuple(world.joint_names)).speed  # rad/s: the muscle speed
            self._rate = np.array([2.0 * v * world.control_dt / (j.upper - j.lower)  # action units per step
                                   for v, j in zip(speed, world.joints)])
            self._moves = {i: (world.joint_names.index(a.joint), a.direction) for i, a in enumerate(table)
                           if a.joint is not None}
            self.names = tuple(a.name for a in table)
            self.stateful = True
        else:
            self._postures = [world.action_for(world.posture(n)) for n in world.rider.postures]
            self.names = tuple(world.rider.postures)
        if action_type == "discrete":
            self.space = spaces.Discrete(len(self.names))
        self.reset()

    def reset(self) -> None:
        self._held = self._start.copy()

    def __call__(self, action: Any) -> np.ndarray:
        if self.action_type == "continuous":
            a = np.asarray(action, dtype=float).reshape(-1)
            if a.shape != (len(self.names),) or not np.isfinite(a).all():
                n = len(self.names)
                raise UserError(f"the action must hold {n} finite value{'s' if n != 1 else ''} "
                                f"({', '.join(self.names)}; clipped to [-1, 1]), got {a.tolist()}")
            return np.clip(a, -1.0, 1.0)
        a = int(np.asarray(action).reshape(-1)[0]) if np.ndim(action) else int(action)
        if not 0 <= a < len(self.names):
            raise ValueError(f"action {a} outside Discrete({len(self.names)})")
        if not self.stateful:
            return self._postures[a].copy()
        move = self._moves.get(a)
        if move is not None:
            j, sign = move
            self._held[j] = float(np.clip(self._held[j] + sign * self._rate[j], -1.0, 1.0))
        return self._held.copy()
