"""GA pendulum episodes several to one PyBullet client: K bodies, one ``stepSimulation``, slots refilled.

The GA study's evaluations (:mod:`.batch` steps K genomes in K clients) spend most of their time in
per-call overhead: per genome and control step four ``stepSimulation`` calls, four joint-state reads
for the work integral, the servo's reference, the recording's rows. Here a worker keeps ``slots``
pendulums in one DIRECT client (:class:`SharedClient`): one ``stepSimulation`` advances them all,
each slot's servo gets its targets as :meth:`SwingWorld.step` would send them
(:meth:`SwingWorld.send_action`), and the joint states are read once per control step
(:meth:`SwingWorld.finish_step`). When a slot's episode ends (its end, an exact early end of
:mod:`.shortcut`, a blow-up), the slot is reset to the start state and takes the next genome.

Bit-identical. Bodies in one client do not touch (the pendulum has no collision shapes), but two
overlapping bodies' broadphase pair merges them into one solver island, whose iterations stop on
their joint residual: measured 1e-5 rad apart after 2 s. The shared client's bodies therefore
have no broadphase pairs (collision filter 0, :class:`~swingbullet.world.SwingWorld`'s ``client``),
and each is its own island, solved as it is alone. ``tests/test_pendulum_batch.py`` checks
fitness, terms and the recorded angles and actions bit for bit against one genome alone, for several
slot counts, genomes that end early, blow-ups and refilled slots.

What it records: time, the observation and the actions (what eq. 70 and eq. 71 read: the angle,
the control step and the length changes). Work and torque are not read (the point of reading the
states once per control step); their columns are NaN, so only presets that need neither
(``LEAN_PRESETS``) use this path, and only for models whose world says ``lockstep_ready``.
"""

from __future__ import annotations

import logging
import math
from typing import Any, Callable, Sequence

import numpy as np

from .._bullet import connect, pb
from ..episode import build_recording, check_episode_size
from ..errors import SimulationBlowup
from ..recording import Recording
from .batch import BatchController

log = logging.getLogger(__name__)

LEAN_PRESETS = ("eq70", "eq71")  # fitness presets that read only the angle, the time step and the actions
SLOTS = 8  # bodies per client: per-body cost is flat up to 8 and grows past 16 (Bullet's per-island search)


class SharedClient:
    """``slots`` worlds of one parameter set in one DIRECT client (each ``SwingWorld(params, client=...)``)."""

    def __init__(self, params: Any, slots: int) -> None:
        from ..world import SwingWorld
        if slots < 1:
            raise ValueError(f"slots must be >= 1, got {slots}")
        self.client = connect()
        try:
            self.worlds = [SwingWorld(params, client=self.client) for _ in range(slots)]
        except Exception:
            self.client.disconnect()
            raise
        self.theta0 = math.radians(params.sim.theta0_deg)

    @property
    def lockstep_ready(self) -> bool:
        return all(w.lockstep_ready for w in self.worlds)

    def close(self) -> None:
        try:
            self.client.disconnect()
        except pb.error:
            pass


def run_slots(shared: SharedClient, controller: BatchController, set_genome: Callable[[int, int], None],
              n_genomes: int, duration: float, watchers: Sequence[Any | None]) -> list[Recording]:
    """The episodes of ``n_genomes`` genomes on ``shared``'s slots, each from the start state.

    ``set_genome(slot, g)`` makes ``controller``'s row ``slot`` genome ``g``'s network;
    ``watchers[g]`` (or None) may end genome g's episode early (:class:`.shortcut.IdleStop`, as in
    :func:`.batch.run_lockstep`). Returns the recordings in genome order.
    """
    worlds = shared.worlds
    c = shared.client._client
    w0 = worlds[0]
    n = check_episode_size(w0, duration)
    nj = len(w0.joint_names)
    nobs = 2 + 2 * nj
    sub, dt = w0.substeps, w0.dt
    step_sim = pb.stepSimulation
    kk = len(worlds)
    ob = np.zeros((kk, n + 1, nobs))  # per slot: its episode's rows so far
    action = np.zeros((kk, n + 1, nj))
    obs = np.zeros((kk, nobs))
    job = [-1] * kk
    step = [0] * kk
    watch: list[Any] = [None] * kk
    out: list[Recording | None] = [None] * n_genomes
    queue = list(range(n_genomes))[::-1]
    controller.reset()

    def finish(i: int, status: str, last: int) -> None:
        out[job[i]] = _recording(w0, n, last, status, ob[i, :last + 1], action[i, :last + 1])
        job[i] = -1

    while True:
        fresh = []
        for i in range(kk):
            if job[i] < 0 and queue:
                g = queue.pop()
                job[i], step[i], watch[i] = g, 0, watchers[g]
                if watch[i] is not None:
                    watch[i].reset()
                worlds[i].reset(shared.theta0)
                set_genome(i, g)
                obs[i] = worlds[i].observation()
                fresh.append(i)
        if fresh:
            controller.reset_rows(fresh)
        live = [i for i in range(kk) if job[i] >= 0]
        if not live:
            break
        ob[live, [step[i] for i in live]] = obs[live]
        stepping = []
        for i in live:
            if step[i] == n:
                finish(i, "ok", n)
            else:
                stepping.append(i)
        if not stepping:
            continue
        acts = np.minimum(np.maximum(controller.act(obs), -1.0), 1.0)
        moved = []
        for i in stepping:
            w = watch[i]
            if w is not None:
                if w.done(obs[i], acts[i]):
                    finish(i, f"stopped: {w.reason} at t = {step[i] * sub * dt:.2f} s", step[i])
                    continue
                if w.exhausted:
                    watch[i] = None
            worlds[i].send_action(acts[i])
            moved.append(i)
        if not moved:
            continue
        action[moved, [step[i] for i in moved]] = acts[moved]
        for _ in range(sub):
            step_sim(physicsClientId=c)
        for i in moved:
            world = worlds[i]
            try:
                world.finish_step()
            except SimulationBlowup as exc:
                log.warning("simulation stopped early: %s", exc)
                finish(i, f"blowup: {exc}", step[i])
                continue
            obs[i] = world.observation()
            step[i] += 1
    return out  # type: ignore[return-value]


def _recording(world: Any, n: int, last: int, status: str, ob: np.ndarray, action: np.ndarray) -> Recording:
    """One genome's Recording as :func:`.batch.run_lockstep` builds it (``ob``, ``action``: its rows
    0..last), with work and torque columns NaN. The row of a step not taken (an early end) has action 0."""
    nj = len(world.joint_names)
    m = last + 1
    t = (np.arange(m) * world.substeps) * world.dt  # SwingWorld.time: step count x physics step
    act = action.copy()
    if status != "ok":
        act[last] = 0.0 if status.startswith("stopped") else act[last]
    nan1, nanj = np.full(m, np.nan), np.full((m, nj), np.nan)
    return build_recording(world, m - 1, last, "ok" if status == "ok" else status, t, ob.copy(), nan1, nan1.copy(),
                           nanj, nanj.copy(), nanj.copy(), nanj.copy(), nan1.copy(), act, np.zeros(0), nanj.copy())
