"""What a GA network sees and what its outputs mean (``inputs`` and ``output`` of ``[GA]``).

Inputs (``inputs``):

- ``full``: the world's whole observation (swing angle and rate, every actuated
  joint's position and rate), centred and scaled to order one
  (:func:`.network.input_transform`).
- ``seed``: the report's four sign-free inputs (its section 3.7):
  ``|theta|``, ``|theta - theta_prev|`` (the change over one control step),
  ``|theta_prev|`` and the running maximum of ``|theta|`` over the episode.
  With ``seed_scale = radians`` they are in radians, as the seed fed them;
  with ``seed_scale = unit`` the angles are divided by pi/2 and the step
  change by pi * dt (dt the control step, so it reads |theta_dot| / pi), all of
  order one. At the first step of an episode theta_prev = theta.
- ``rising``: what a rider feels of the swing's phase, four inputs:
  ``rising`` (+1 while |theta| grows, theta * theta_dot > 0, i.e. moving away
  from the bottom; -1 otherwise), ``|theta|`` / (pi/2), ``|theta_dot|`` / pi
  and the running maximum of ``|theta|`` over the episode / (pi/2). The
  exact-map optimum of the standing pumper is a function of ``rising`` alone:
  stand at the bottom and stay up while moving out, squat at the extremes
  (Wirkus, Rand & Ruina 1998, College Math. J. 29, 266); the maximum lets a
  rider stop pumping once high enough.
- ``phase``: where in its cycle the swing is, whatever its amplitude, three
  inputs: ``theta`` / (the largest |theta| so far) and ``theta_dot`` / (the
  largest |theta_dot| so far), a point going round the unit square once per
  swing cycle (each maximum at least 0.5 deg and 3 deg/s, so the swing from
  rest reads at once), and the largest |theta| so far / (pi/2). A network of
  one link from each of the first two to a tanh output moves a joint through
  the same cycle at every amplitude, at a phase and depth the weights set and
  smoothly at small gains (the seated rider's lean: issue 12).

Outputs (``output``):

- ``continuous``: one output per actuated joint, clipped to [-1, 1], is the
  joint's action (its target across the joint range).
- ``binary``: the rider takes one of its two named postures (pendulum and
  standing rider: stand / squat; seated rider: upright / lean), the decision
  read from the network as ``binary_read = sign`` (one output: > 0 stands /
  sits up, otherwise squats / leans back) or ``argmax`` (two outputs, the report's
  softmax pair: the larger one wins, output 0 = stand, ties go to output 0).

The controller (:class:`RepresentedController`) is rebuilt from the ``inputs``
and ``outputs`` blocks of best.json alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from ..errors import UserError

INPUTS = ("full", "seed", "rising", "phase")
SEED_SCALES = ("radians", "unit")
OUTPUTS = ("continuous", "binary")
BINARY_READS = ("sign", "argmax")
SEED_INPUT_NAMES = ("abs_theta", "abs_dtheta_step", "abs_theta_prev", "max_abs_theta")
RISING_INPUT_NAMES = ("rising", "abs_theta", "abs_theta_dot", "max_abs_theta")
PHASE_INPUT_NAMES = ("theta_over_max", "theta_dot_over_max", "max_abs_theta")
_PHASE_FLOOR = (math.radians(0.5), math.radians(3.0))  # rad, rad/s: least maxima of the phase inputs
_ANGLE_UNIT = math.pi / 2  # rad: an angle of 90 deg reads 1 with seed_scale = unit
_RATE_UNIT = math.pi  # rad/s: a step change of pi * dt reads 1 with seed_scale = unit


@dataclass(frozen=True)
class Representation:
    """The GA network's inputs and outputs (see the module docstring)."""
    inputs: str = "full"
    seed_scale: str = "unit"
    output: str = "continuous"
    binary_read: str = "sign"

    def __post_init__(self) -> None:
        for name, allowed in (("inputs", INPUTS), ("seed_scale", SEED_SCALES), ("output", OUTPUTS),
                              ("binary_read", BINARY_READS)):
            if getattr(self, name) not in allowed:
                raise UserError(f"[GA] {name} must be one of {' | '.join(allowed)}, got {getattr(self, name)!r}")

    def n_inputs(self, n_observations: int) -> int:
        if self.inputs == "seed":
            return len(SEED_INPUT_NAMES)
        if self.inputs == "phase":
            return len(PHASE_INPUT_NAMES)
        return len(RISING_INPUT_NAMES) if self.inputs == "rising" else n_observations

    def n_outputs(self, n_actions: int) -> int:
        if self.output == "continuous":
            return n_actions
        return 2 if self.binary_read == "argmax" else 1

    @property
    def decoding(self) -> str:
        return "continuous" if self.output == "continuous" else f"binary_{self.binary_read}"


FULL = Representation()


def posture_pair(world: Any) -> tuple[str, str]:
    """The rider's (high, low) named postures (``Rider.postures``: stand / squat, upright / lean)."""
    return tuple(world.rider.postures)


def io_blocks(rep: Representation, world: Any, centre: np.ndarray, scale: np.ndarray) -> tuple[dict, dict]:
    """best.json ``inputs`` and ``outputs`` blocks for a network of ``rep`` in ``world``.

    ``names`` stay the world's observation / action names (what the controller
    reads and writes); ``network_names`` name the network's own inputs / outputs.
    """
    inputs: dict[str, Any] = {"names": list(world.observation_names), "centre": list(map(float, centre)),
                              "scale": list(map(float, scale)), "encoding": rep.inputs}
    if rep.inputs == "seed":
        inputs.update(network_names=list(SEED_INPUT_NAMES), seed_scale=rep.seed_scale,
                      control_dt=float(world.control_dt))
    elif rep.inputs == "rising":
        inputs["network_names"] = list(RISING_INPUT_NAMES)
    elif rep.inputs == "phase":
        inputs["network_names"] = list(PHASE_INPUT_NAMES)
    else:
        inputs["network_names"] = list(world.observation_names)
    outputs: dict[str, Any] = {"names": list(world.action_names), "decoding": rep.decoding}
    if rep.output == "binary":
        high, low = posture_pair(world)
        outputs["postures"] = {"names": [high, low],
                               "actions": [world.action_for(world.posture(high)).tolist(),
                                           world.action_for(world.posture(low)).tolist()]}
        outputs["network_names"] = ([f"{high}_if_positive"] if rep.binary_read == "sign"
                                    else [f"{high}_score", f"{low}_score"])
    else:
        outputs["network_names"] = list(world.action_names)
    return inputs, outputs


class SeedFeatures:
    """The report's four sign-free inputs from the observation (theta = obs[0], rad); keeps theta_prev and the max."""

    memoryless = False

    def __init__(self, seed_scale: str, control_dt: float) -> None:
        unit = seed_scale == "unit"
        self._scale = np.array([1 / _ANGLE_UNIT, 1 / (_RATE_UNIT * control_dt), 1 / _ANGLE_UNIT, 1 / _ANGLE_UNIT]) \
            if unit else np.ones(4)
        self.reset()

    @property
    def scale(self) -> np.ndarray:
        """The four inputs' scales (each input = its raw value, rad, times this)."""
        return self._scale.copy()

    def reset(self) -> None:
        self._prev: float | None = None
        self._max = 0.0

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        theta = float(obs[0])
        prev = theta if self._prev is None else self._prev
        self._max = max(self._max, abs(theta))
        self._prev = theta
        return np.array([abs(theta), abs(theta - prev), abs(prev), self._max]) * self._scale


class RisingFeatures:
    """The ``rising`` inputs from the observation (theta = obs[0], rad; theta_dot = obs[1], rad/s); keeps the max."""

    memoryless = False

    def __init__(self) -> None:
        self._scale = np.array([1.0, 1 / _ANGLE_UNIT, 1 / _RATE_UNIT, 1 / _ANGLE_UNIT])
        self.reset()

    @property
    def scale(self) -> np.ndarray:
        """The four inputs' scales (rising: 1; the angles' and rate's raw values, rad and rad/s, times this)."""
        return self._scale.copy()

    def reset(self) -> None:
        self._max = 0.0

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        theta, rate = float(obs[0]), float(obs[1])
        self._max = max(self._max, abs(theta))
        return np.array([1.0 if theta * rate > 0.0 else -1.0, abs(theta), abs(rate), self._max]) * self._scale


class PhaseFeatures:
    """The ``phase`` inputs from the observation (theta = obs[0], rad; theta_dot = obs[1], rad/s); keeps the maxima."""

    memoryless = False

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self._max_theta, self._max_rate = _PHASE_FLOOR

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        theta, rate = float(obs[0]), float(obs[1])
        self._max_theta = max(self._max_theta, abs(theta))
        self._max_rate = max(self._max_rate, abs(rate))
        return np.array([theta / self._max_theta, rate / self._max_rate, self._max_theta / _ANGLE_UNIT])


class ScaledObservation:
    """(obs - centre) * scale: the full, memoryless input encoding."""

    memoryless = True

    def __init__(self, centre: Sequence[float], scale: Sequence[float]) -> None:
        self._centre = np.asarray(centre, dtype=float)
        self._scale = np.asarray(scale, dtype=float)

    def reset(self) -> None:
        pass

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return (np.asarray(obs, dtype=float) - self._centre) * self._scale


def encoder_from(inputs: dict[str, Any]) -> SeedFeatures | RisingFeatures | PhaseFeatures | ScaledObservation:
    """The input encoder a best.json ``inputs`` block describes (no ``encoding``: full)."""
    enc = inputs.get("encoding", "full")
    if enc == "seed":
        return SeedFeatures(inputs.get("seed_scale", "unit"), float(inputs["control_dt"]))
    if enc == "rising":
        return RisingFeatures()
    if enc == "phase":
        return PhaseFeatures()
    return ScaledObservation(inputs["centre"], inputs["scale"])


class RepresentedController:
    """Controller (``reset`` / ``act``) around a network with an input encoder and an output decoding.

    ``decoding``: "continuous" (outputs clipped to [-1, 1] are the actions),
    "binary_sign" or "binary_argmax" (the posture actions ``postures`` =
    (high, low) chosen by the outputs).
    """

    def __init__(self, net: Any, encoder: SeedFeatures | RisingFeatures | ScaledObservation, n_actions: int,
                 decoding: str = "continuous", postures: Sequence[Sequence[float]] | None = None,
                 reset_fn: Callable[[], None] | None = None, list_input: bool = False,
                 observation_names: Sequence[str] | None = None) -> None:
        self._net = net
        self._names = tuple(observation_names) if observation_names is not None else None  # given: act checks
        self._enc = encoder
        self._n = n_actions
        self._decoding = decoding
        self._reset_fn = reset_fn
        self._list = list_input  # neat-python networks want a list
        if decoding != "continuous":
            if postures is None:
                raise ValueError("a binary decoding needs the two posture actions")
            self._high, self._low = (np.asarray(p, dtype=float) for p in postures)
        self.memoryless = encoder.memoryless

    def reset(self) -> None:
        self._enc.reset()
        if self._reset_fn is not None:
            self._reset_fn()

    def check_observation(self, obs: Any) -> np.ndarray:
        """``obs`` as a float array of the observation names' length, finite; UserError naming them otherwise."""
        names = self._names or ()
        try:
            x = np.asarray(obs, dtype=float)
        except (TypeError, ValueError):
            x = None
        if x is None or x.shape != (len(names),):
            got = f"shape {x.shape}" if x is not None else repr(obs)[:60]
            raise UserError(f"act() takes {len(names)} observation values ({', '.join(names)}), got {got}")
        if not np.isfinite(x).all():
            raise UserError(f"act(): every observation value ({', '.join(names)}) must be finite, got {x.tolist()}")
        return x

    def act(self, obs: np.ndarray) -> np.ndarray:
        if self._names is not None:  # the API's controller; evolution's own skips the check
            obs = self.check_observation(obs)
        x = self._enc(obs)
        y = np.asarray(self._net.activate(x.tolist() if self._list else x), dtype=float)
        if y.size and not y.sum() == y.sum():  # NaN -> 0 (np.nan_to_num's infinities change no decision here)
            y = np.where(np.isnan(y), 0.0, y)
        if self._decoding == "binary_sign":
            return self._high if y[0] > 0.0 else self._low
        if self._decoding == "binary_argmax":
            return self._high if y[0] >= y[1] else self._low
        return np.minimum(np.maximum(y[: self._n], -1.0), 1.0)


def controller_from_blocks(net: Any, inputs: dict[str, Any], outputs: dict[str, Any],
                           list_input: bool = False, checked: bool = False) -> RepresentedController:
    """The controller best.json's ``inputs`` / ``outputs`` blocks describe, around ``net``; ``checked``:
    its ``act`` refuses an observation of the wrong length or with a non-finite value (UserError)."""
    decoding = outputs.get("decoding", "continuous")
    postures = outputs["postures"]["actions"] if decoding != "continuous" else None
    return RepresentedController(net, encoder_from(inputs), len(outputs["names"]), decoding, postures,
                                 reset_fn=getattr(net, "reset", None), list_input=list_input,
                                 observation_names=inputs["names"] if checked else None)
