"""A worker process's evaluation context: the spec every genome shares, its world(s) and fitness.

:class:`EvalSpec` is what every worker needs apart from the genome; :func:`_context` builds, once per
process and spec, the :class:`_Context` holding the world(s) (one per genome of a lockstep batch,
:mod:`.batch`), the network builder, the input / output blocks and the fitness preset. An
:class:`EvalResult` is one genome's score.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass, field
from typing import Any

from ..errors import SimulationBlowup


@dataclass(frozen=True)
class EvalSpec:
    """What every worker needs, apart from the genome (picklable, small)."""
    algo: str  # "ga" | "neat"
    model: str
    param_overrides: tuple[tuple[str, str], ...]
    episode_s: float  # s
    theta0_deg: float | None  # deg; None = the model's sim.theta0_deg
    fitness: str
    weights: dict[str, float]
    network: str = "feedforward"  # NEAT: feedforward | recurrent
    neat_text: str | None = None  # NEAT: INI text of the neat sections
    mlp: dict | None = None  # GA: MLPSpec.as_dict()
    representation: dict | None = None  # GA: Representation fields (None: full inputs, continuous outputs)
    early_stop: bool = True  # end an episode as soon as its fitness is certain (.shortcut; exact)
    batch: int = 8  # GA genomes one worker steps in lockstep (.batch; the numbers do not depend on it)

    @property
    def digest(self) -> str:
        return hashlib.sha1(json.dumps(asdict(self), sort_keys=True, default=str).encode()).hexdigest()


@dataclass
class EvalResult:
    fitness: float
    terms: dict[str, float] = field(default_factory=dict)
    info: dict[str, float] = field(default_factory=dict)
    status: str = "ok"
    shortcut: str = ""  # why the episode ended early (.shortcut); then only fitness and terms are exact


    @property
    def ok(self) -> bool:
        return self.status == "ok"


class _Context:
    """A worker's world, network builder and fitness function for one spec."""

    def __init__(self, spec: EvalSpec) -> None:
        from ..params import episode_overrides, load_params
        from ..riders import get_rider
        from .fitness import NEEDS_COM, FitnessWeights, get_preset
        from .network import MLPSpec, input_transform
        from .representation import FULL, Representation, io_blocks
        params = load_params(spec.model, overrides=episode_overrides(spec.param_overrides, spec.episode_s,
                                                                     spec.theta0_deg))
        self.spec = spec
        self.params = params
        self.world = self._new_world()
        self._worlds = [self.world]
        self._shared = None  # .pendulum_batch.SharedClient, built on first use
        self.centre, self.scale = input_transform(self.world)
        rep = Representation(**spec.representation) if spec.representation else FULL
        self.inputs, self.outputs = io_blocks(rep, self.world, self.centre, self.scale)
        self.n_actions = len(self.world.action_names)
        from . import shortcut
        fr = self.world.rider.friction(params)  # friction shrinks the orbit: the shortcut's bounds need energy kept
        conservative = fr.pivot_viscous == 0 and fr.pivot_coulomb == 0 and fr.joint == 0
        self.early_stop = spec.early_stop and conservative and shortcut.supported(spec, self.n_actions)
        self.preset = get_preset(spec.fitness)
        self.needs_com = spec.fitness in NEEDS_COM and get_rider(spec.model).effort_needs_com
        self.weights = FitnessWeights(**spec.weights)
        self.neat_config = None
        self.mlp = None
        if spec.algo == "neat":
            from .neat_run import load_neat_config
            self.neat_config = load_neat_config(spec.neat_text or "")
        else:
            m = spec.mlp or {}
            self.mlp = MLPSpec(tuple(m["sizes"]), m["hidden_activation"], m["output_activation"])

    def _new_world(self):
        from ..world import SwingWorld
        world = SwingWorld(self.params)
        world.reset(math.radians(self.params.sim.theta0_deg))
        world.save()
        return world

    def close(self) -> None:
        for w in self._worlds:
            w.close()
        if self._shared is not None:
            self._shared.close()

    @property
    def batchable(self) -> bool:
        """GA genomes without energy read-outs can be stepped in lockstep (.batch; full, seed and rising inputs; the
        phase inputs are evaluated one genome at a time)."""
        return self.spec.algo == "ga" and not self.needs_com and self.inputs.get("encoding", "full") != "phase"

    def _watcher(self, net: Any, inner: Any = None):
        from .representation import encoder_from
        from .shortcut import IdleStop
        return IdleStop(inner, net, self.outputs["decoding"], self.outputs["postures"]["actions"][0],
                        encoder_from(self.inputs).scale, self.inputs["encoding"])

    def controller(self, payload: Any, early_stop: bool = False):
        from .network import MLP
        from .representation import controller_from_blocks
        if self.spec.algo == "neat":
            from .neat_run import make_network
            net = make_network(payload, self.neat_config, self.spec.network)
            return controller_from_blocks(net, self.inputs, self.outputs, list_input=True)
        net = MLP(self.mlp, payload)
        ctl = controller_from_blocks(net, self.inputs, self.outputs)
        return self._watcher(net, ctl) if early_stop else ctl

    def run(self, payload: Any, early_stop: bool = False):
        """The episode of one genome (a Recording); ``early_stop``: it may end early (.shortcut)."""
        from ..episode import run_episode
        self.world.restore()
        return run_episode(self.world, self.controller(payload, early_stop), self.spec.episode_s,
                           energy=False, com=self.needs_com)  # the effort presets read the COM, not the energy

    def evaluate(self, payload: Any, full: bool = False) -> EvalResult:
        """The genome's fitness; ``full``: run the whole episode even where a shortcut applies."""
        try:
            rec = self.run(payload, early_stop=self.early_stop and not full)
        except SimulationBlowup as exc:
            return EvalResult(math.nan, status=f"blowup: {exc}")
        return self.score(rec)

    def run_batch(self, payloads: list[Any], early_stop: bool = False) -> list[Any]:
        """The episodes (Recordings) of several GA genomes stepped in lockstep (.batch), one world each;
        ``early_stop``: idle ones may end early (.shortcut)."""
        from .batch import BatchController, BatchNetworks, run_lockstep
        from .network import MLP
        while len(self._worlds) < len(payloads):
            self._worlds.append(self._new_world())
        worlds = self._worlds[:len(payloads)]
        for w in worlds:
            w.restore()
        ctl = BatchController(BatchNetworks(self.mlp, payloads), self.inputs, self.outputs, len(payloads))
        watchers = [self._watcher(MLP(self.mlp, p)) if early_stop else None for p in payloads]
        for w in watchers:
            if w is not None:
                w.reset()
        return run_lockstep(worlds, ctl, self.spec.episode_s, watchers)

    @property
    def shares_client(self) -> bool:
        """GA genomes (batchable) and NEAT genomes scored by a preset that reads only angles and actions, on
        a world whose muscles can be stepped from outside: several to one client (.pendulum_batch)."""
        from .pendulum_batch import LEAN_PRESETS
        return ((self.batchable or self.spec.algo == "neat") and self.spec.fitness in LEAN_PRESETS
                and self.world.lockstep_ready)

    def run_shared(self, payloads: list[Any], early_stop: bool = False) -> list[Any]:
        """The episodes (Recordings without work and torque) of several GA or NEAT genomes on one client's
        slots (.pendulum_batch); ``early_stop``: idle GA ones may end early (.shortcut)."""
        from .batch import BatchController, BatchNetworks
        from .network import MLP
        from .pendulum_batch import RowControllers, SharedClient, run_slots
        slots = max(1, min(int(self.spec.batch), len(payloads)))
        if self._shared is None or len(self._shared.worlds) != slots:
            if self._shared is not None:
                self._shared.close()
            self._shared = SharedClient(self.params, slots)
        if self.spec.algo == "neat":  # the networks one by one, the stepping shared; no early ends for NEAT
            rows = RowControllers(slots)

            def set_genome(i: int, g: int) -> None:
                rows.rows[i] = self.controller(payloads[g])
            return run_slots(self._shared, rows, set_genome, len(payloads), self.spec.episode_s,
                             [None] * len(payloads))
        nets = BatchNetworks(self.mlp, [payloads[0]] * slots)
        ctl = BatchController(nets, self.inputs, self.outputs, slots)
        watchers = [self._watcher(MLP(self.mlp, p)) if early_stop else None for p in payloads]
        return run_slots(self._shared, ctl, lambda i, g: nets.set_row(i, payloads[g]), len(payloads),
                         self.spec.episode_s, watchers)

    def evaluate_batch(self, payloads: list[Any]) -> list[EvalResult]:
        """The fitness of several genomes: several to one client where that applies (.pendulum_batch; GA and
        NEAT), else GA genomes stepped in lockstep one world each (.batch)."""
        if self.shares_client:
            recs = self.run_shared(payloads, early_stop=self.early_stop)
        else:  # one world per genome: at most spec.batch of them at a time
            b = max(1, int(self.spec.batch))
            recs = [r for i in range(0, len(payloads), b) for r in self.run_batch(payloads[i:i + b], self.early_stop)]
        return [self.score(rec) for rec in recs]

    def score(self, rec: Any) -> EvalResult:
        """The fitness of a recorded episode (one that ended early by .shortcut: exact fitness and terms)."""
        from .shortcut import stopped_idle
        shortcut = ""
        if stopped_idle(rec.status):
            shortcut = rec.status
        elif not rec.ok:
            return EvalResult(math.nan, status=rec.status)
        res = self.preset(rec, self.weights)
        total = res.total
        if not math.isfinite(total):
            return EvalResult(math.nan, res.terms, res.info, status="error: non-finite fitness")
        return EvalResult(total, res.terms, res.info, shortcut=shortcut)


_CONTEXTS: dict[str, _Context] = {}  # per worker process: spec digest -> context


def _context(spec: EvalSpec) -> _Context:
    ctx = _CONTEXTS.get(spec.digest)
    if ctx is None:
        for old in _CONTEXTS.values():
            old.close()
        _CONTEXTS.clear()
        ctx = _CONTEXTS[spec.digest] = _Context(spec)
    return ctx
