"""Controllers: objects with one method from observation to action.

A controller sees the world's observation vector (``SwingWorld.observation_names``:
theta, theta_dot, then each actuated joint's position and rate) and returns one
action in [-1, 1] per actuated joint (``SwingWorld.action_names``). Evolved
networks (``swingbullet.evolution``) plug into the same interface. The rider-
specific heuristics live with their riders (:mod:`swingbullet.riders`), which
name the controllers they offer; here are the ones every rider shares.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

import numpy as np

from .errors import EpisodeStopped, UserError

if TYPE_CHECKING:  # hints only: the world imports the riders, which import these controllers
    from .world import SwingWorld

NAMES = ("none", "heuristic", "bangbang", "keyboard")


class Controller(Protocol):
    """Observation (rad, rad/s, ...) -> action in [-1, 1] per actuated joint."""

    def reset(self) -> None: ...

    def act(self, obs: np.ndarray) -> np.ndarray: ...


class HoldController:
    """``none``: hold the start posture (motors keep the body still; the rider does not pump)."""

    def __init__(self, world: SwingWorld) -> None:
        self._a = world.start_action

    def reset(self) -> None:
        pass

    def act(self, obs: np.ndarray) -> np.ndarray:
        return self._a


class TwoPostureController:
    """Switches between the rider's two postures (``rider.postures``): high (stand / sit up) and low
    (squat / lean back)."""

    def __init__(self, world: SwingWorld) -> None:
        high, low = world.rider.postures
        self._high = world.action_for(world.posture(high))
        self._low = world.action_for(world.posture(low))
        self.reset()

    def reset(self) -> None:
        self._low_now = False

    def _out(self, low: bool) -> np.ndarray:
        self._low_now = low
        return self._low if low else self._high


class BangBangController(TwoPostureController):
    """``bangbang``: stand while rising (theta * theta_dot > 0), squat while falling.

    Time-optimal for the variable-length pendulum (Piccoli & Kulkarni 2005).
    """

    def act(self, obs: np.ndarray) -> np.ndarray:
        theta, theta_dot = obs[0], obs[1]
        return self._out(not theta * theta_dot > 0)


class KeyboardController:
    """``keyboard`` (needs ``--gui``): the report's arrow keys.

    Up: stand / sit up. Down: squat / lean back. Left / right: lean the torso
    back / forward. Space: motors off (go limp) until the next arrow key. q: stop the
    episode here (raises EpisodeStopped; the run keeps what it recorded).
    """

    _LEAN_STEP = 0.1  # action units per key press

    def __init__(self, world: SwingWorld) -> None:
        self._world = world
        names = world.rider.postures
        self._high = world.action_for(world.posture(names[0]))
        self._low = world.action_for(world.posture(names[1]))
        self._hip = world.joint_names.index("hip") if "hip" in world.joint_names else None
        self.reset()

    def reset(self) -> None:
        self._a = self._high.copy()
        self._lean = 0.0
        self._limp = False

    def act(self, obs: np.ndarray) -> np.ndarray:
        from ._bullet import pb
        keys = self._world.client.getKeyboardEvents()
        down = pb.KEY_WAS_TRIGGERED
        if keys.get(pb.B3G_UP_ARROW, 0) & down:
            self._a, self._limp = self._high.copy(), False
        if keys.get(pb.B3G_DOWN_ARROW, 0) & down:
            self._a, self._limp = self._low.copy(), False
        if keys.get(pb.B3G_LEFT_ARROW, 0) & down:
            self._lean -= self._LEAN_STEP
        if keys.get(pb.B3G_RIGHT_ARROW, 0) & down:
            self._lean += self._LEAN_STEP
        if keys.get(ord(" "), 0) & down:
            self._limp = True
        if keys.get(ord("q"), 0) & down:
            raise EpisodeStopped("q pressed")
        a = self._a.copy()
        if self._hip is not None:
            a[self._hip] = float(np.clip(a[self._hip] + self._lean, -1, 1))
        if self._limp:
            return np.asarray(obs[2:2 + len(a)] * 0 + self._world.action_for(
                dict(zip(self._world.joint_names, obs[2:2 + len(a)]))))
        return a


def make_controller(name: str, world: SwingWorld, gui: bool = False) -> Controller:
    """Build the controller ``name`` for ``world``; raises UserError when it does not fit."""
    if name == "none":
        return HoldController(world)
    if name == "keyboard":
        if not gui:
            raise UserError("the keyboard controller needs a window: add --gui")
        return KeyboardController(world)
    if name not in NAMES:
        raise UserError(f"unknown controller {name!r}: choose one of {', '.join(NAMES)}")
    return world.rider.make_controller(name, world)
