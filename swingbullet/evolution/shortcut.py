"""Exact early ends of evaluation episodes: a pendulum genome that provably never changes posture.

Eq. 70 and eq. 71 (:mod:`.fitness`) are 0 when the episode has no length change (n = 0),
whatever the amplitude. Most random genomes of the GA's binary representation never change
(196 of 200 in a first generation of ``neat_configs/ga_pendulum.ini``), so their 20 s episodes
are spent on a number known to be 0 once it is certain the decision will never flip. This module
gives that certainty and ends the episode there; the fitness and its terms are then exactly the
full episode's (``tests/test_shortcut.py`` compares both bit for bit over many random genomes).

The argument (:class:`IdleStop`, tried at crossings of the vertical):

1. So far every action was the same posture (n = 0).
2. Since the length last moved (by more than 1e-5 m) the window of angles holds two crossings of
   the vertical, so a whole half cycle: a turning point and a passage through the bottom. With the
   length held, the pendulum is a rigid pendulum whose energy is conserved (the shortcut is off
   in a world with friction), so it repeats the window's amplitude and speeds.
3. Every future network input therefore lies in one of ``BINS`` boxes (:func:`orbit_boxes`):
   |theta| in a bin of [0, 1.05 x the window's largest |theta|]; the step change between bounds
   read off the window by the orbit's monotone speed; |theta_prev| within |theta| -+ the change;
   the running max between its current value and the |theta| bound (the 5 % margins are ~10^4
   times the world's measured energy drift, ``swingbullet validate``, and cover the sampling of
   the peaks). With the ``rising`` inputs (+-1, |theta|, |theta_dot|, the running max) the rate
   is read directly: in a bin of |theta| it lies between the speeds observed further out and
   further in (:func:`rising_orbit_boxes`), and both signs of the rising input are boxes.
4. Interval arithmetic through the MLP (every activation is monotone) bounds the output over each
   box, with a rounding margin. If every box keeps the decision the genome is taking now, no input
   the episode can still produce changes it (by induction over the steps: while it does not change,
   the length stays held and steps 2-3 hold): n stays 0 and the fitness is 0.

Only the fitness and its terms are exact; the diagnostics (``info``: amplitude, pumps) are those of
the part that ran, so the runner replays such a genome in full when it is a generation's best
(:func:`needs_full_replay`).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from ..errors import EpisodeStopped
from .network import ACTIVATIONS, MLP

ZERO_WITHOUT_CHANGES = ("eq70", "eq71")  # presets whose value is 0 when the action never changes (n = 0)
STOP_PREFIX = "idle"  # EpisodeStopped message: the episode ended by this module
MAX_TRIES = 3  # certificates tried per episode (each at a crossing of the vertical)
_SETTLE_STEPS = 6  # control steps the window starts after the length last moved (the servo's tau: 1-2 steps)
MARGIN = 0.05  # relative margin on the window's largest |theta| and step change
_LENGTH_STILL_M = 1e-5  # m: the length counts as still within this of its last value
BINS = 24  # bins of |theta| the reachable inputs are split into
_ROUND_REL = 1e-9  # rounding margin of the interval bounds, relative to the magnitude of the sums
ENCODINGS = ("seed", "rising")  # input encodings whose reachable inputs on a fixed orbit are bounded here


def supported(spec: Any, n_actions: int) -> bool:
    """True when episodes of ``spec`` (an EvalSpec) may end early here.

    The GA on the pendulum (one actuated joint, the length, in target mode; no flywheel), seed or
    rising inputs, a binary output, and a fitness preset that is 0 without length changes.
    """
    rep = spec.representation or {}
    return (spec.algo == "ga" and spec.model == "pendulum" and n_actions == 1
            and spec.fitness in ZERO_WITHOUT_CHANGES and rep.get("inputs") in ENCODINGS
            and rep.get("output") == "binary")


def _layer_bounds(lo: np.ndarray, hi: np.ndarray, w: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bounds of ``x @ w + b`` for x in the box [lo, hi], widened by a rounding margin."""
    mid, rad = 0.5 * (lo + hi), 0.5 * (hi - lo)
    aw = np.abs(w)
    centre = mid @ w + b
    spread = rad @ aw
    slack = _ROUND_REL * (np.abs(mid) @ aw + spread + np.abs(b)) + 1e-300
    return centre - spread - slack, centre + spread + slack


def output_bounds(net: MLP, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(y_lo, y_hi, d_lo) for a batch of input boxes ``lo``, ``hi`` (B, n_in): bounds of the outputs
    (B, n_out), and the lower bound of z0 - z1 (the last layer's pre-activations; ``nan`` with one output)."""
    h_lo, h_hi = np.atleast_2d(np.asarray(lo, dtype=float)), np.atleast_2d(np.asarray(hi, dtype=float))
    hidden, out = ACTIVATIONS[net.spec.hidden_activation], ACTIVATIONS[net.spec.output_activation]
    last = len(net.layers) - 1
    d_lo = np.full(h_lo.shape[0], np.nan)
    for i, (w, b) in enumerate(net.layers):
        if i == last and w.shape[1] >= 2:
            d_lo = _layer_bounds(h_lo, h_hi, (w[:, 0] - w[:, 1])[:, None], np.array([b[0] - b[1]]))[0][:, 0]
        z_lo, z_hi = _layer_bounds(h_lo, h_hi, w, b)
        f = out if i == last else hidden
        h_lo, h_hi = f(z_lo), f(z_hi)  # every activation is monotone non-decreasing
    return h_lo, h_hi, d_lo


def decision_fixed(net: MLP, decoding: str, lo: np.ndarray, hi: np.ndarray) -> bool | None:
    """The binary decision taken for every input in every box [lo, hi] (rows): True (high posture),
    False (low), or None when the bounds cannot tell (RepresentedController.act's rule)."""
    y_lo, y_hi, d_lo = output_bounds(net, lo, hi)
    if not (np.all(np.isfinite(y_lo)) and np.all(np.isfinite(y_hi))):
        return None
    if decoding == "binary_sign":  # high iff y0 > 0 (NaN cannot occur: the bounds are finite)
        high, low = y_lo[:, 0] > 0.0, y_hi[:, 0] <= 0.0
    elif decoding == "binary_argmax":  # high iff y0 >= y1 (ties: high)
        high = (y_lo[:, 0] >= y_hi[:, 1]) | (d_lo > 0.0)
        low = y_hi[:, 0] < y_lo[:, 1]
    else:
        return None
    return True if bool(np.all(high)) else (False if bool(np.all(low)) else None)


def orbit_boxes(theta: np.ndarray, step0: float, bins: int = BINS) -> tuple[np.ndarray, np.ndarray] | None:
    """Boxes (lo, hi), rad, of (|theta|, |theta - theta_prev|, |theta_prev|) holding every future sample
    of a fixed-length pendulum whose window of angles is ``theta`` (rad, one per control step, at least
    two crossings of the vertical); ``step0``: |theta[0] - the angle before it|. None: no such window.

    On one orbit the speed falls with |theta| (energy conservation), and a step's change
    |theta_k - theta_{k-1}| is the speed at some angle xi within |theta_k| -+ the change. So a future
    sample with |theta| in a bin [a, b] changes by at most the change of any observed sample whose xi
    surely lies below a - s (s the largest change), and at least that of one surely above b + s.
    """
    side = np.sign(theta)
    side = side[side != 0]
    if np.count_nonzero(np.diff(side)) < 2:
        return None
    x0 = np.abs(theta)
    x1 = np.abs(np.diff(theta, prepend=theta[0] - step0 * (1.0 if theta[0] >= 0 else -1.0)))
    x1[0] = step0
    amp = (1.0 + MARGIN) * float(x0.max())
    s = (1.0 + MARGIN) * float(x1.max())
    edges = np.linspace(0.0, amp, bins + 1)
    a, b = edges[:-1], edges[1:]
    surely_below, surely_above = x0 + x1, x0 - x1  # the sample's xi is in [x0 - x1, x0 + x1]
    up = np.full(bins, s)
    down = np.zeros(bins)
    for j in range(bins):
        below = x1[surely_below <= a[j] - s]
        if below.size:
            up[j] = min(s, (1.0 + MARGIN) * float(below.min()))
        above = x1[surely_above >= b[j] + s]
        if above.size:
            down[j] = (1.0 - MARGIN) * float(above.max())
    lo = np.column_stack([a, down, np.maximum(a - up, 0.0)])
    hi = np.column_stack([b, up, np.minimum(b + up, amp)])
    return lo, hi


def rising_orbit_boxes(theta: np.ndarray, theta_dot: np.ndarray, bins: int = BINS) -> tuple[np.ndarray, np.ndarray] | None:
    """Boxes (lo, hi) of (|theta| rad, |theta_dot| rad/s) holding every future state of a fixed-length pendulum whose
    window of states is ``theta``, ``theta_dot`` (one per control step, at least two crossings of the vertical).
    None: no such window.

    On one orbit the speed is a decreasing function of |theta| (energy conservation), and every sample is an exact
    state. So a future state with |theta| in a bin [a, b] is no faster than any observed sample at |theta| <= a and
    no slower than any at |theta| >= b (with the 5 % margins).
    """
    side = np.sign(theta)
    side = side[side != 0]
    if np.count_nonzero(np.diff(side)) < 2:
        return None
    x, v = np.abs(theta), np.abs(theta_dot)
    amp = (1.0 + MARGIN) * float(x.max())
    vmax = (1.0 + MARGIN) * float(v.max())
    edges = np.linspace(0.0, amp, bins + 1)
    a, b = edges[:-1], edges[1:]
    up = np.full(bins, vmax)
    down = np.zeros(bins)
    for j in range(bins):
        inner = v[x <= a[j]]
        if inner.size:
            up[j] = min(vmax, (1.0 + MARGIN) * float(inner.min()))
        outer = v[x >= b[j]]
        if outer.size:
            down[j] = (1.0 - MARGIN) * float(outer.max())
    return np.column_stack([a, down]), np.column_stack([b, up])


class IdleStop:
    """Controller wrapper: ends the episode (EpisodeStopped) once the posture provably never changes.

    ``inner`` is the genome's RepresentedController (binary decoding, seed inputs; None when the
    actions come from elsewhere and only :meth:`done` is called: .batch); ``high`` the
    high posture's action; ``scale`` the seed encoder's four input scales. Checked at each crossing
    of the vertical once the window since the length last moved holds two of them (at most
    ``MAX_TRIES`` times per episode).
    """

    def __init__(self, inner: Any, net: MLP, decoding: str, high: Sequence[float], scale: Sequence[float],
                 encoding: str = "seed") -> None:
        if encoding not in ENCODINGS:
            raise ValueError(f"encoding must be one of {ENCODINGS}, got {encoding!r}")
        self._encoding = encoding
        self._inner = inner
        self._net = net
        self._decoding = decoding
        self._high = np.asarray(high, dtype=float).tolist()
        self._scale = np.asarray(scale, dtype=float)
        self.memoryless = False
        self.reset()

    def reset(self) -> None:
        if self._inner is not None:
            self._inner.reset()
        self._theta: list[float] = []
        self._rate: list[float] = []
        self._length: list[float] = []
        self._first: Sequence[float] | None = None
        self._changed = False
        self._max = 0.0
        self._side = 0
        self._crossings: list[int] = []
        self._tries = 0
        self.reason = ""

    def act(self, obs: np.ndarray) -> np.ndarray:
        a = self._inner.act(obs)
        if self.done(obs, a):
            raise EpisodeStopped(self.reason)
        return a

    @property
    def exhausted(self) -> bool:
        """True once :meth:`done` can never again return True (the posture changed, or every try was made)."""
        return self._changed or self._tries >= MAX_TRIES

    def done(self, obs: np.ndarray, a: np.ndarray) -> bool:
        """Watch one step (``obs`` and the action ``a`` the genome takes on it); True: end the episode here."""
        k = len(self._theta)
        theta = float(obs[0])
        self._theta.append(theta)
        self._rate.append(float(obs[1]))
        self._length.append(float(obs[2]))
        self._max = max(self._max, abs(theta))
        if self._changed:
            return False
        if self._first is None:
            self._first = a
        elif not _equal(a, self._first):
            self._changed = True
            return False
        side = 1 if theta > 0.0 else (-1 if theta < 0.0 else 0)
        if side and side != self._side:
            if self._side:
                self._crossings.append(k)
                if len(self._crossings) >= 2 and self._tries < MAX_TRIES:
                    d = self._decision()
                    if d is not None and d == _equal(a, self._high):
                        self.reason = f"{STOP_PREFIX}: no length change so far and none possible, at step {k}"
                        return True
            self._side = side
        return False

    def _decision(self) -> bool | None:
        """The decision every input the episode can still produce gets (None: not certain)."""
        length = np.asarray(self._length)
        moved = np.flatnonzero(np.abs(length - length[-1]) > _LENGTH_STILL_M)
        start = int(moved[-1]) + 1 + _SETTLE_STEPS if moved.size else 1
        if sum(1 for c in self._crossings if c > start) < 2:  # the window holds a whole half cycle
            return None
        self._tries += 1
        th = np.asarray(self._theta[start:])
        if self._encoding == "rising":
            return self._rising_decision(th, np.asarray(self._rate[start:]))
        boxes = orbit_boxes(th, abs(self._theta[start] - self._theta[start - 1]))
        if boxes is None:
            return None
        lo3, hi3 = boxes
        m = self._max
        top = max(m, float(hi3[:, 0].max()))
        lo = np.column_stack([lo3, np.full(len(lo3), m)]) * self._scale
        hi = np.column_stack([hi3, np.full(len(hi3), top)]) * self._scale
        return decision_fixed(self._net, self._decoding, lo, hi)


    def _rising_decision(self, th: np.ndarray, rate: np.ndarray) -> bool | None:
        """:meth:`_decision` for the rising inputs (+-1, |theta|, |theta_dot|, max|theta|): every box with both signs."""
        boxes = rising_orbit_boxes(th, rate)
        if boxes is None:
            return None
        lo2, hi2 = boxes
        m = self._max
        top = max(m, float(hi2[:, 0].max()))
        n = len(lo2)
        lo = np.vstack([np.column_stack([np.full(n, r), lo2, np.full(n, m)]) for r in (-1.0, 1.0)]) * self._scale
        hi = np.vstack([np.column_stack([np.full(n, r), hi2, np.full(n, top)]) for r in (-1.0, 1.0)]) * self._scale
        return decision_fixed(self._net, self._decoding, lo, hi)


def _equal(a: Sequence[float], b: Sequence[float]) -> bool:
    """``np.array_equal`` of two actions (1-D, ndarray or list; NaN equals nothing), without numpy's ~3 us."""
    if len(a) != len(b):
        return False
    for x, y in zip(a, b):
        if not x == y:
            return False
    return True


def stopped_idle(status: str) -> bool:
    """True for the status of an episode this module ended."""
    return status.startswith(f"stopped: {STOP_PREFIX}:")


def needs_full_replay(result: Any) -> bool:
    """True for an EvalResult whose ``info`` covers only the part of the episode that ran."""
    return getattr(result, "shortcut", "") != ""
