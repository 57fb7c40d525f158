"""Fixed-structure MLP (the GA's chromosome) and the controller that drives a world with a network.

Network inputs are the world's observation, centred and scaled so every input
is of order one (see :func:`input_transform`); outputs are clipped to the
action range [-1, 1].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Protocol, Sequence

import numpy as np

from ..errors import UserError

ACTIVATIONS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "sigmoid": lambda x: 1.0 / (1.0 + np.exp(-np.minimum(np.maximum(x, -60.0), 60.0))),  # np.clip, faster
    "tanh": np.tanh,
    "relu": lambda x: np.maximum(x, 0.0),
    "identity": lambda x: x,
}

_THETA_SCALE = 1.0 / (math.pi / 2)  # 1/rad: 90 deg -> input 1
_THETA_DOT_SCALE = 1.0 / math.pi  # s/rad: pi rad/s -> input 1
_RATE_PER_RANGE = 0.5  # a joint rate of one range per 2 s gives input 1 (1/s)


@dataclass(frozen=True)
class MLPSpec:
    """Layer sizes and activations of a fully connected feed-forward network.

    ``sizes`` = (inputs, hidden..., outputs). Weights are one flat vector:
    for each layer the (n_in x n_out) matrix row-major, then the n_out biases.
    """
    sizes: tuple[int, ...]
    hidden_activation: str = "sigmoid"
    output_activation: str = "tanh"

    def __post_init__(self) -> None:
        for a in (self.hidden_activation, self.output_activation):
            if a not in ACTIVATIONS:
                raise UserError(f"unknown activation {a!r}: choose one of {', '.join(ACTIVATIONS)}")
        if len(self.sizes) < 2 or min(self.sizes) < 1:
            raise UserError(f"network layer sizes must be positive, got {list(self.sizes)}")

    @property
    def n_weights(self) -> int:
        return sum(a * b + b for a, b in zip(self.sizes[:-1], self.sizes[1:]))

    def as_dict(self) -> dict:
        return {"sizes": list(self.sizes), "hidden_activation": self.hidden_activation,
                "output_activation": self.output_activation}

    def node_keys(self) -> list[list[int]]:
        """Node keys per layer in neat-python's layout: inputs -1..-n, outputs 0..m-1, hidden nodes
        numbered layer by layer from m (what export and the network drawing share)."""
        n_out = self.sizes[-1]
        keys = [[-(i + 1) for i in range(self.sizes[0])]]
        nxt = n_out
        for size in self.sizes[1:-1]:
            keys.append(list(range(nxt, nxt + size)))
            nxt += size
        keys.append(list(range(n_out)))
        return keys


class MLP:
    """A fixed MLP evaluated with numpy; ``activate(x) -> y``."""

    def __init__(self, spec: MLPSpec, weights: np.ndarray) -> None:
        weights = np.asarray(weights, dtype=float)
        if weights.shape != (spec.n_weights,):
            raise ValueError(f"expected {spec.n_weights} weights, got {weights.shape}")
        self.spec = spec
        self.layers: list[tuple[np.ndarray, np.ndarray]] = []
        k = 0
        for a, b in zip(spec.sizes[:-1], spec.sizes[1:]):
            w = weights[k:k + a * b].reshape(a, b)
            k += a * b
            self.layers.append((w, weights[k:k + b]))
            k += b
        self._hidden = ACTIVATIONS[spec.hidden_activation]
        self._out = ACTIVATIONS[spec.output_activation]

    def activate(self, x: Sequence[float]) -> np.ndarray:
        h = np.asarray(x, dtype=float)
        last = len(self.layers) - 1
        for i, (w, b) in enumerate(self.layers):
            h = h @ w + b
            h = self._out(h) if i == last else self._hidden(h)
        return h


class Network(Protocol):
    def activate(self, x: Sequence[float]) -> Sequence[float]: ...


def input_transform(world) -> tuple[np.ndarray, np.ndarray]:
    """(centre, scale) so that ``(obs - centre) * scale`` is of order one.

    theta: rad / (pi/2); theta_dot: (rad/s) / pi; joint positions: mapped so the
    joint range spans [-1, 1]; joint rates: per half range, times 0.5 s.
    """
    joints = world.joints
    lo = np.array([j.lower for j in joints], dtype=float)
    hi = np.array([j.upper for j in joints], dtype=float)
    span = np.where(hi > lo, hi - lo, 2.0)
    mid = np.where(hi > lo, 0.5 * (hi + lo), 0.0)
    centre = np.concatenate([[0.0, 0.0], mid, np.zeros(len(joints))])
    scale = np.concatenate([[_THETA_SCALE, _THETA_DOT_SCALE], 2.0 / span, _RATE_PER_RANGE * 2.0 / span])
    return centre, scale


class NetworkController:
    """Controller (``reset`` / ``act``) around a network: scaled observation in, clipped action out.

    ``output_map`` turns network outputs into actions: "tanh" (outputs already
    in [-1, 1]) or "sigmoid" (outputs in [0, 1] -> 2 y - 1).
    """

    def __init__(self, net: Network, centre: np.ndarray, scale: np.ndarray, n_actions: int,
                 output_map: str = "tanh", reset_fn: Callable[[], None] | None = None) -> None:
        self._net = net
        self._centre = np.asarray(centre, dtype=float)
        self._scale = np.asarray(scale, dtype=float)
        self._n = n_actions
        self._sigmoid = output_map == "sigmoid"
        self._reset_fn = reset_fn

    def reset(self) -> None:
        if self._reset_fn is not None:
            self._reset_fn()

    def act(self, obs: np.ndarray) -> np.ndarray:
        x = (np.asarray(obs, dtype=float) - self._centre) * self._scale
        y = np.asarray(self._net.activate(x.tolist() if not isinstance(self._net, MLP) else x), dtype=float)
        if self._sigmoid:
            y = 2.0 * y - 1.0
        y = np.nan_to_num(y[: self._n], nan=0.0)
        return np.clip(y, -1.0, 1.0)
