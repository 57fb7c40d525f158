"""Pendulum episodes (GA and NEAT genomes) several to one PyBullet client: K bodies, one ``stepSimulation``,
slots refilled.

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

NEAT genomes take the slots too (:class:`RowControllers`): their networks are evaluated one by one, as
alone, and only the stepping and the reads are shared; ``tests/test_neat_slots.py`` checks them as
``tests/test_pendulum_batch.py`` checks the GA's.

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


class RowControllers:
    """One controller per slot (a NEAT network with its input and output blocks), for :func:`run_slots` in
    place of a :class:`~.batch.BatchController`: row ``i``'s actions are what
    :func:`swingbullet.episode.run_episode` takes from ``rows[i]`` (its ``act`` on the observation, clipped
    to [-1, 1] as plain floats), so a genome's episode is the one it has alone."""

    def __init__(self, k: int) -> None:
        self.rows: list[Any] = [None] * k  # set by run_slots' set_genome before the row's episode starts

    def reset(self) -> None:
        """Nothing to do: each row is reset as its genome starts (:meth:`reset_rows`)."""

    def reset_rows(self, rows: Sequence[int]) -> None:
        """Rows ``rows`` start a new episode (each a freshly built controller: its ``reset``, as run_episode's)."""
        for i in rows:
            self.rows[i].reset()

    def act_rows(self, obs: Sequence[Sequence[float]], rows: Sequence[int]) -> list[list[float] | None]:
        """The actions of the slots ``rows`` (None for the others, whose controllers are not called)."""
        out: list[list[float] | None] = [None] * len(self.rows)
        for i in rows:
            a = np.asarray(self.rows[i].act(obs[i]), dtype=float)
            out[i] = [-1.0 if x < -1.0 else (1.0 if x > 1.0 else x) for x in a.tolist()]  # run_episode's clip
        return out


def run_slots(shared: SharedClient, controller: "BatchController | RowControllers",
              set_genome: Callable[[int, int], None],
              n_genomes: int, duration: float, watchers: Sequence[Any | None]) -> list[Recording]:
    """The episodes of ``n_genomes`` genomes on ``shared``'s slots, each from the start state.

    ``set_genome(slot, g)`` makes ``controller``'s row ``slot`` genome ``g``'s network;
    ``watchers[g]`` (or None) may end genome g's episode early (:class:`.shortcut.IdleStop`, as in
    :func:`.batch.run_lockstep`). Returns the recordings in genome order.

    Per control step the actions are one array operation for all slots (``controller.act_rows``; NEAT: one
    network per stepping slot, :class:`RowControllers`); per slot
    only the servo command (:meth:`SwingWorld.send_action`), the states read with the observation
    (:meth:`SwingWorld.finish_step`) and the watcher remain, on Python floats (the recorded rows are
    lists until the episode ends).
    """
    worlds = shared.worlds
    c = shared.client._client
    w0 = worlds[0]
    n = check_episode_size(w0, duration)
    sub, dt = w0.substeps, w0.dt
    step_sim = pb.stepSimulation
    kk = len(worlds)
    send = [w.send_action for w in worlds]
    finish_step = [w.finish_step for w in worlds]
    obs = [[0.0] * (2 + 2 * len(w0.joint_names)) for _ in range(kk)]  # each slot's latest observation
    ob: list[list[list[float]]] = [[] for _ in range(kk)]  # per slot: its episode's observations so far
    action: list[list[list[float]]] = [[] for _ in range(kk)]  # and its actions
    job = [-1] * kk
    watch: list[Any] = [None] * kk
    out: list[Recording | None] = [None] * n_genomes
    queue = list(range(n_genomes))[::-1]
    controller.reset()

    def finish(i: int, status: str) -> None:
        out[job[i]] = _recording(w0, n, status, ob[i], action[i])
        job[i] = -1

    while True:
        fresh = []
        for i in range(kk):
            if job[i] < 0 and queue:
                g = queue.pop()
                job[i], watch[i] = g, watchers[g]
                if watch[i] is not None:
                    watch[i].reset()
                worlds[i].reset(shared.theta0)
                set_genome(i, g)
                obs[i] = worlds[i].observation().tolist()
                ob[i], action[i] = [obs[i]], []
                fresh.append(i)
        if fresh:
            controller.reset_rows(fresh)
        stepping, live = [], False
        for i in range(kk):
            if job[i] >= 0:
                live = True
                if len(ob[i]) > n:  # its n control steps done
                    finish(i, "ok")
                else:
                    stepping.append(i)
        if not live:
            break
        if not stepping:
            continue
        acts = controller.act_rows(obs, stepping)  # in [-1, 1] (BatchController.act, RowControllers)
        moved = []
        for i in stepping:
            a, w = acts[i], watch[i]
            if w is not None:
                if w.done(obs[i], a):
                    finish(i, f"stopped: {w.reason} at t = {(len(ob[i]) - 1) * sub * dt:.2f} s")
                    continue
                if w.exhausted:
                    watch[i] = None
            send[i](a)
            action[i].append(a)
            moved.append(i)
        if not moved:
            continue
        for _ in range(sub):
            step_sim(physicsClientId=c)
        for i in moved:
            try:
                obs[i] = o = finish_step[i]()
            except SimulationBlowup as exc:
                log.warning("simulation stopped early: %s", exc)
                finish(i, f"blowup: {exc}")
                continue
            ob[i].append(o)
    return out  # type: ignore[return-value]


def _recording(world: Any, n: int, status: str, ob: list[list[float]], action: list[list[float]]) -> Recording:
    """One genome's Recording as :func:`.batch.run_lockstep` builds it from its rows (observations 0..last,
    actions 0..last - 1, and on a blow-up the one of step last), with work and torque columns NaN. The
    row of a step not taken (the end, an early end) has action 0."""
    nj = len(world.joint_names)
    m = len(ob)
    last = m - 1
    t = (np.arange(m) * world.substeps) * world.dt  # SwingWorld.time: step count x physics step
    act = np.zeros((m, nj))
    if action:
        act[:len(action)] = action
    nan1, nanj = np.full(m, np.nan), np.full((m, nj), np.nan)
    return build_recording(world, m - 1, last, "ok" if status == "ok" else status, t, np.array(ob), nan1, nan1.copy(),
                           nanj, nanj.copy(), nanj.copy(), nanj.copy(), nan1.copy(), act, np.zeros(0), nanj.copy())
