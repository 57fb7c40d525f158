"""Several GA genomes evaluated in lockstep in one worker: one PyBullet client each, one matrix product.

A batch of K genomes runs K independent worlds (each its own DIRECT client, as one genome alone
would: several bodies in one client change each other's results by ~1e-6 rad, README "Speed") and
steps them together, one control step at a time. The K fixed-structure MLPs are evaluated as one
stacked matrix product per layer (``(K, 1, n_in) @ (K, n_in, n_out)``), the input encodings and
output decodings as array operations over the batch. Every number is the one a genome alone gets
(:func:`swingbullet.episode.run_episode` with its :class:`~.representation.RepresentedController`):
each row of a stacked product is computed as that genome's own vector-matrix product, and the
rest is element-wise; ``tests/test_batch.py`` checks whole recordings bit for bit for several
batch sizes. What the batch saves is Python's per-call overhead of the network and the loop; the
physics calls stay one per genome.

Episodes that end early (:mod:`.shortcut`, a blow-up) leave the batch; the others go on.
"""

from __future__ import annotations

import logging
from typing import Any, Sequence

import numpy as np

from ..episode import build_recording, check_episode_size
from ..errors import SimulationBlowup
from ..recording import Recording
from .network import ACTIVATIONS, MLPSpec
from .representation import RisingFeatures, SeedFeatures

log = logging.getLogger(__name__)


class BatchNetworks:
    """K fixed-structure MLPs of one :class:`MLPSpec` as stacked weights; ``forward(x)`` for x (K, n_in)."""

    def __init__(self, spec: MLPSpec, weights: Sequence[np.ndarray]) -> None:
        w = np.array([np.asarray(v, dtype=float) for v in weights])  # (K, n_weights)
        if w.ndim != 2 or w.shape[1] != spec.n_weights:
            raise ValueError(f"expected K x {spec.n_weights} weights, got {w.shape}")
        self.layers: list[tuple[np.ndarray, np.ndarray]] = []
        k = 0
        for a, b in zip(spec.sizes[:-1], spec.sizes[1:]):
            self.layers.append((np.ascontiguousarray(w[:, k:k + a * b].reshape(-1, a, b)),
                                np.ascontiguousarray(w[:, k + a * b:k + a * b + b])))
            k += a * b + b
        self._hidden = ACTIVATIONS[spec.hidden_activation]
        self._out = ACTIVATIONS[spec.output_activation]

    def set_row(self, i: int, weights: np.ndarray) -> None:
        """Row ``i`` becomes the network of ``weights`` (a slot refilled with the next genome)."""
        w = np.asarray(weights, dtype=float)
        k = 0
        for wm, bv in self.layers:
            a, b = wm.shape[1], wm.shape[2]
            wm[i] = w[k:k + a * b].reshape(a, b)
            bv[i] = w[k + a * b:k + a * b + b]
            k += a * b + b

    def forward(self, x: np.ndarray) -> np.ndarray:
        """(K, n_out) outputs; row i is exactly ``MLP(spec, weights[i]).activate(x[i])``."""
        h = x
        last = len(self.layers) - 1
        for i, (w, b) in enumerate(self.layers):
            h = (h[:, None, :] @ w)[:, 0, :] + b
            h = self._out(h) if i == last else self._hidden(h)
        return h


class BatchController:
    """The K genomes' controllers (``inputs`` / ``outputs`` blocks of best.json) as array operations."""

    def __init__(self, nets: BatchNetworks, inputs: dict, outputs: dict, k: int) -> None:
        self._nets = nets
        self._k = k
        self._encoding = inputs.get("encoding", "full")
        self._seed = self._encoding == "seed"
        if self._seed:
            self._scale = SeedFeatures(inputs.get("seed_scale", "unit"), float(inputs["control_dt"])).scale
        elif self._encoding == "rising":
            self._scale = RisingFeatures().scale
        else:
            self._centre = np.asarray(inputs["centre"], dtype=float)
            self._scale = np.asarray(inputs["scale"], dtype=float)
        self._n = len(outputs["names"])
        self._decoding = outputs.get("decoding", "continuous")
        if self._decoding != "continuous":
            # the postures clipped to the action range once, so every action :meth:`act` returns is in [-1, 1]
            high, low = (np.minimum(np.maximum(np.asarray(p, dtype=float), -1.0), 1.0)
                         for p in outputs["postures"]["actions"])
            self._high, self._low = high, low
        self.reset()

    def reset(self) -> None:
        self._prev = np.zeros(self._k)
        self._first = np.ones(self._k, dtype=bool)  # rows whose next step is their episode's first
        self._max = np.zeros(self._k)
        self._buf = np.zeros((self._k, 4))  # the seed / rising inputs before scaling, filled in place each step

    def reset_rows(self, rows: Sequence[int]) -> None:
        """Rows ``rows`` start a new episode at their next :meth:`act` (a genome alone's ``reset``)."""
        self._first[list(rows)] = True
        self._max[list(rows)] = 0.0

    def _features(self, obs: np.ndarray) -> np.ndarray:
        if self._encoding == "rising":  # RisingFeatures: +-1 by theta * theta_dot > 0, |theta|, |theta_dot|, max
            theta, rate = obs[:, 0], obs[:, 1]
            f = self._buf
            f[:, 0] = np.where(theta * rate > 0.0, 1.0, -1.0)
            np.abs(theta, out=f[:, 1])
            np.abs(rate, out=f[:, 2])
            np.maximum(self._max, f[:, 1], out=self._max)
            f[:, 3] = self._max
            return f * self._scale
        if not self._seed:
            return (obs - self._centre) * self._scale
        theta = obs[:, 0]
        prev = np.where(self._first, theta, self._prev)  # the first step's previous angle is its own
        self._first[:] = False
        f = self._buf
        np.abs(theta, out=f[:, 0])
        np.subtract(theta, prev, out=f[:, 1])
        np.abs(f[:, 1], out=f[:, 1])
        np.abs(prev, out=f[:, 2])
        np.maximum(self._max, f[:, 0], out=self._max)
        f[:, 3] = self._max
        self._prev = theta.copy()
        return f * self._scale

    def act(self, obs: np.ndarray) -> np.ndarray:
        """(K, n_actions) actions in [-1, 1] for the observations ``obs`` (K, n_obs); NaN outputs count as 0."""
        y = self._nets.forward(self._features(obs))
        if self._decoding == "binary_sign":  # (NaN > 0 is False, as 0 > 0)
            return np.where((y[:, 0] > 0.0)[:, None], self._high, self._low)
        y = np.where(np.isnan(y), 0.0, y)
        if self._decoding == "binary_argmax":
            return np.where((y[:, 0] >= y[:, 1])[:, None], self._high, self._low)
        return np.minimum(np.maximum(y[:, :self._n], -1.0), 1.0)

    def act_rows(self, obs: Sequence[Sequence[float]], rows: Sequence[int]) -> list[list[float]]:
        """:meth:`act` for a shared client's slots (:func:`.pendulum_batch.run_slots`): every row's actions as
        lists (one product for all K rows; ``rows``, the slots stepping, need no selection here)."""
        return self.act(np.array(obs)).tolist()


def run_lockstep(worlds: Sequence[Any], controller: BatchController, duration: float,
                 watchers: Sequence[Any | None]) -> list[Recording]:
    """One episode per world (each from its current state), stepped together; as run_episode(energy=False).

    ``watchers[i]`` (or None): an object whose ``done(obs, action)`` ends world i's episode early
    (:class:`.shortcut.IdleStop`), recorded as ``run_episode`` records an EpisodeStopped; once its
    ``exhausted`` is True (``done`` can no longer return True) it is no longer called.
    """
    watchers = list(watchers)
    kk = len(worlds)
    w0 = worlds[0]
    n = check_episode_size(w0, duration)
    nj = len(w0.joint_names)
    nobs = 2 + 2 * nj
    t = np.zeros((kk, n + 1))
    ob = np.zeros((kk, n + 1, nobs))
    grip = w0.geometry.grip is not None
    gap = np.zeros((kk, n + 1)) if grip else np.zeros((kk, 0))
    target = np.full((kk, n + 1, nj), np.nan)
    tau, work, tau_sq = (np.zeros((kk, n + 1, nj)) for _ in range(3))
    fwork = np.zeros((kk, n + 1))
    dwork, action = np.zeros((kk, n + 1, nj)), np.zeros((kk, n + 1, nj))
    damping = w0.params.sim.muscles == "python"
    controller.reset()
    obs = np.array([w.observation() for w in worlds], dtype=float)
    status = ["ok"] * kk
    last = [n] * kk
    t0 = [w.time for w in worlds]
    active = list(range(kk))
    for k in range(n + 1):
        for i in active:
            t[i, k] = worlds[i].time - t0[i]
            ob[i, k] = obs[i]
            if grip:
                gap[i, k] = worlds[i].hand_gap()
        if k == n:
            break
        acts = np.minimum(np.maximum(controller.act(obs), -1.0), 1.0)
        still = []
        for i in active:
            a = acts[i]
            watcher = watchers[i]
            if watcher is not None:
                if watcher.done(obs[i], a):
                    status[i] = f"stopped: {watcher.reason} at t = {t[i, k]:.2f} s"
                    last[i] = k
                    continue
                if watcher.exhausted:  # it can no longer end the episode: stop paying for it
                    watchers[i] = None
            action[i, k] = a
            world = worlds[i]
            try:
                tau[i, k + 1], work[i, k + 1], tau_sq[i, k + 1], fwork[i, k + 1] = world.step(a)
            except SimulationBlowup as exc:
                status[i] = f"blowup: {exc}"
                log.warning("simulation stopped early: %s", exc)
                last[i] = k
                continue
            if damping:
                dwork[i, k + 1] = world.last_damping_work
            target[i, k + 1] = world.target
            obs[i] = world.observation()
            still.append(i)
        active = still
    return [_recording(worlds[i], n, last[i], status[i], t[i], ob[i], gap[i], target[i], tau[i], work[i],
                       tau_sq[i], fwork[i], action[i], dwork[i]) for i in range(kk)]


def _recording(world: Any, n: int, last: int, status: str, t, ob, gap, target, tau, work, tau_sq, fwork, action,
               dwork) -> Recording:
    """One genome's Recording, cut and filled exactly as run_episode does (copies of its batch rows;
    energy and COM radius are not recorded here)."""
    return build_recording(world, n, last, status, t.copy(), ob, np.full(n + 1, np.nan), np.full(n + 1, np.nan),
                           target.copy(), tau.copy(), work.copy(), tau_sq.copy(), fwork.copy(), action.copy(),
                           gap.copy() if gap.size else np.zeros(0), dwork.copy())
