"""Per-step rewards whose episode return is a whole-episode fitness preset.

A fitness preset (:mod:`swingbullet.evolution.fitness`) scores a finished
episode. For reinforcement learning the same number is split over the steps:
with ``F_k`` the preset's value of the episode *had it ended after k control
steps* (the prefix recording, exactly what ``run_episode`` would have recorded),
the reward of step k is ``F_k - R_{k-1}``, ``R_{k-1}`` the sum of the rewards
already given (summed in order, as an agent sums them). The return after step
k is therefore ``F_k`` up to one rounding, and the episode's return is the
preset's fitness of the episode (tested to 1e-9 relative). Maxima and caps
need no special care: ``F_k`` is evaluated as the preset defines it, so a new
amplitude record is rewarded when it happens and nothing once the cap is hit.

Evaluating a preset on every prefix costs O(T) per step. :class:`PrefixScore`
keeps running state instead for the presets built from the amplitude, the pump
count and per-step sums (``eq70``, ``eq71``, ``eq73``, ``eq74``): O(1) per step.
Presets without such a form (``effort``: movements segmented over the whole
episode) are evaluated on the prefix every ``interval`` steps and on the last
step; the steps between get reward 0 and the evaluation step the change since
the last one. The return is the preset's fitness either way.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from ..evolution.fitness import FitnessResult, FitnessWeights, get_preset, smoothed_angle
from ..recording import Recording

STREAMING = ("eq70", "eq71", "eq73", "eq74")  # presets with an O(1)-per-step form here


class _Sum:
    """Neumaier-compensated running sum (error ~1 ulp of the total, independent of length)."""

    __slots__ = ("s", "c")

    def __init__(self) -> None:
        self.s = 0.0
        self.c = 0.0

    def add(self, x: float) -> None:
        t = self.s + x
        if abs(self.s) >= abs(x):
            self.c += (self.s - t) + x
        else:
            self.c += (x - t) + self.s
        self.s = t

    @property
    def value(self) -> float:
        return self.s + self.c


class AmplitudeTracker:
    """Turning-point amplitude of a growing swing-angle record, rad (uncapped), O(1) per sample.

    Equal to :func:`swingbullet.evolution.fitness.amplitude` of the prefix: the
    largest half-cycle peak of the smoothed angle is the largest ``|smoothed
    theta|`` (every sample lies in some half cycle), and a smoothed sample is
    final once ``n`` newer samples exist; the last ``n`` are re-smoothed with the
    prefix's shrinking edge window each time.
    """

    def __init__(self, smooth_s: float) -> None:
        self.smooth_s = smooth_s
        self.reset()

    def reset(self) -> None:
        self._final = 0.0  # max |s_i| over final samples
        self._raw = 0.0  # max |theta_i| (used while the record is shorter than the window)
        self._n_final = 0  # samples folded into _final

    def value(self, t: np.ndarray, theta: np.ndarray) -> float:
        """Amplitude of ``theta`` (the whole prefix so far, one sample longer than last call)."""
        size = theta.size
        self._raw = max(self._raw, abs(float(theta[-1])))
        dt = float(t[1] - t[0]) if size > 1 else 0.0
        n = int(round(self.smooth_s / dt)) if dt > 0 else 1
        if n <= 1 or size < n:
            return self._raw
        start = max(0, size - 3 * n)
        s = smoothed_angle(theta[start:], dt, self.smooth_s)
        valid = 0 if start == 0 else n  # window samples with their full left context
        while self._n_final <= size - 1 - n:  # fold newly final samples
            self._final = max(self._final, abs(float(s[self._n_final - start])))
            self._n_final += 1
        tail = np.abs(s[max(valid, self._n_final - start):])
        return max(self._final, float(tail.max())) if tail.size else self._final


class PrefixScore:
    """``F_k`` of one fitness preset over a growing episode record.

    Call :meth:`reset` at the start of an episode and :meth:`update` after each
    control step with the prefix recording (views of the env's buffers, rows
    0..k); it returns the preset's :class:`FitnessResult` of that prefix, or
    None when this step is not an evaluation step (generic presets).
    """

    def __init__(self, preset: str, weights: FitnessWeights, interval: int = 1) -> None:
        self.name = preset
        self.weights = weights
        self._fn: Callable[[Recording, FitnessWeights], FitnessResult] = get_preset(preset)
        self.streaming = preset in STREAMING
        self.interval = max(1, int(interval))
        self.amp = AmplitudeTracker(weights.smooth_s)
        self.reset()

    def reset(self) -> None:
        self.amp.reset()
        self._sign = 0.0
        self._pumps = 0
        self._qd2: list[_Sum] = []
        self._acc2: list[_Sum] = []
        self._gap = _Sum()
        self._k = 0
        self._amp = 0.0

    @property
    def amplitude(self) -> float:
        """Uncapped turning-point amplitude of the prefix so far, rad."""
        return self._amp

    def update(self, rec: Recording, final: bool = False) -> FitnessResult | None:
        """Fold in the newest row of ``rec`` (the prefix so far); the prefix's fitness, or None."""
        k = len(rec.t) - 1
        self._k = k
        self._amp = self.amp.value(rec.t, rec.theta)
        if self.streaming:
            self._fold(rec, k)
            return self._streaming_result(rec)
        if final or k % self.interval == 0:
            return self._fn(rec, self.weights)
        return None

    # ------------------------------------------------------------------ streaming presets
    def _fold(self, rec: Recording, k: int) -> None:
        nj = rec.qd.shape[1]
        if not self._qd2:
            self._qd2 = [_Sum() for _ in range(nj)]
            self._acc2 = [_Sum() for _ in range(nj)]
        rows = range(k, k + 1) if k > 0 else range(0, 1)
        for i in rows:
            if i >= 1 and rec.action.shape[0] > 0:  # action row i-1 is final once row i exists
                self._count_pump(float(rec.action[i - 1, 0]))
            for j in range(nj):
                self._qd2[j].add(float(rec.qd[i, j]) ** 2)
                if i >= 1:
                    a = (float(rec.qd[i, j]) - float(rec.qd[i - 1, j])) / (float(rec.t[i]) - float(rec.t[i - 1]))
                    self._acc2[j].add(a * a)
            if rec.hand_gap.size:
                self._gap.add(abs(float(rec.hand_gap[i])))

    def _count_pump(self, a: float) -> None:
        s = float(np.sign(a))
        if s == 0:
            return
        if self._sign != 0 and s != self._sign:
            self._pumps += 1
        self._sign = s

    def _streaming_result(self, rec: Recording) -> FitnessResult:
        w = self.weights
        amp = min(math.degrees(self._amp), w.amplitude_cap_deg)
        init = math.degrees(abs(float(rec.theta[0])))
        n = float(self._pumps)
        info = {"theta_max_deg": amp, "theta_init_deg": init, "pumps": n}
        if self.name == "eq70":
            return FitnessResult({"amplitude_per_pump": (amp - init) / n if n > 0 else 0.0}, info)
        if self.name == "eq71":
            gain = amp - init
            f = math.copysign(gain * gain, gain) / math.sqrt(n) if n > 0 else 0.0
            return FitnessResult({"amplitude_sq_per_sqrt_pump": f}, info)
        terms = [w.B * s.value for s in self._qd2] + [w.C * s.value for s in self._acc2]
        res = FitnessResult({"amplitude": w.A * amp * amp, "effort_eq72": -float(sum(terms))}, info)
        if self.name == "eq74":
            res.terms["hand_foot_gap"] = -(w.D * self._gap.value) if rec.hand_gap.size else -0.0
        return res
