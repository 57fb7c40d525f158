"""Evaluating genomes: serially, on a local process pool, or on a Dask cluster.

A task is ``(key, payload)``: the genome key and what a worker needs to build
its network (GA: the weight vector; NEAT: the genome). The :class:`EvalSpec`
(model, parameters, episode, fitness, network definition) is sent once; each
worker process builds its :class:`~swingbullet.world.SwingWorld` once per spec
and restores a saved state between genomes.

Every evaluator returns ``{key: EvalResult}``. A simulation blow-up, an error
in one genome or a worker process that dies costs only that genome: its
result has ``status`` != "ok" and the runner gives it the generation's worst
fitness. Results do not depend on where or in which order genomes ran, so one
seed gives one run on any evaluator.
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import json
import logging
import math
import multiprocessing
import os
from dataclasses import asdict, dataclass, field
from typing import Any, Callable, Iterable

from ..errors import SimulationBlowup, UserError

log = logging.getLogger(__name__)

Task = tuple[int, Any]
ProgressFn = Callable[[int], None]
_CLUSTER_TIMEOUT_S = 5.0  # s: how long to wait for a Dask scheduler before giving up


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
        from ..world import SwingWorld
        from .fitness import NEEDS_COM, FitnessWeights, get_preset
        from .network import MLPSpec, input_transform
        from .representation import FULL, Representation, io_blocks
        params = load_params(spec.model, overrides=episode_overrides(spec.param_overrides, spec.episode_s,
                                                                     spec.theta0_deg))
        self.spec = spec
        self.world = SwingWorld(params)
        self.world.reset(math.radians(params.sim.theta0_deg))
        self.world.save()
        self.centre, self.scale = input_transform(self.world)
        rep = Representation(**spec.representation) if spec.representation else FULL
        self.inputs, self.outputs = io_blocks(rep, self.world, self.centre, self.scale)
        self.n_actions = len(self.world.action_names)
        from . import shortcut
        self.early_stop = spec.early_stop and shortcut.supported(spec, self.n_actions)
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

    def controller(self, payload: Any, early_stop: bool = False):
        from .network import MLP
        from .representation import controller_from_blocks, encoder_from
        if self.spec.algo == "neat":
            from .neat_run import make_network
            net = make_network(payload, self.neat_config, self.spec.network)
            return controller_from_blocks(net, self.inputs, self.outputs, list_input=True)
        net = MLP(self.mlp, payload)
        ctl = controller_from_blocks(net, self.inputs, self.outputs)
        if early_stop:
            from .shortcut import IdleStop
            ctl = IdleStop(ctl, net, self.outputs["decoding"], self.outputs["postures"]["actions"][0],
                           encoder_from(self.inputs).scale)
        return ctl

    def run(self, payload: Any, early_stop: bool = False):
        """The episode of one genome (a Recording); ``early_stop``: it may end early (.shortcut)."""
        from ..episode import run_episode
        self.world.restore()
        return run_episode(self.world, self.controller(payload, early_stop), self.spec.episode_s,
                           energy=self.needs_com)

    def evaluate(self, payload: Any, full: bool = False) -> EvalResult:
        """The genome's fitness; ``full``: run the whole episode even where a shortcut applies."""
        from .shortcut import stopped_idle
        try:
            rec = self.run(payload, early_stop=self.early_stop and not full)
        except SimulationBlowup as exc:
            return EvalResult(math.nan, status=f"blowup: {exc}")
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
            old.world.close()
        _CONTEXTS.clear()
        ctx = _CONTEXTS[spec.digest] = _Context(spec)
    return ctx


def evaluate_task(spec: EvalSpec, key: int, payload: Any, full: bool = False) -> tuple[int, EvalResult]:
    """Evaluate one genome in this process (the unit of work of every evaluator); ``full``: no shortcut."""
    try:
        return key, _context(spec).evaluate(payload, full)
    except UserError:
        raise
    except Exception as exc:  # one genome's failure must not end the run
        log.warning("genome %s failed: %s", key, exc)
        return key, EvalResult(math.nan, status=f"error: {type(exc).__name__}: {exc}")


def evaluate_chunk(spec: EvalSpec, tasks: list[Task]) -> list[tuple[int, EvalResult]]:
    return [evaluate_task(spec, k, p) for k, p in tasks]


class Evaluator:
    """Base: ``evaluate(tasks, progress) -> {key: EvalResult}``; ``close()``."""
    description = "serial"

    def __init__(self, spec: EvalSpec) -> None:
        self.spec = spec

    def evaluate(self, tasks: list[Task], progress: ProgressFn | None = None) -> dict[int, EvalResult]:
        out = {}
        for key, payload in tasks:
            k, r = evaluate_task(self.spec, key, payload)
            out[k] = r
            if progress:
                progress(1)
        return out

    def close(self) -> None:
        pass

    def __enter__(self) -> "Evaluator":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


SerialEvaluator = Evaluator


def _init_worker(spec: EvalSpec) -> None:
    """Pool initializer: build the world before the first genome arrives."""
    logging.getLogger("swingbullet").setLevel(logging.ERROR)
    _context(spec)


class PoolEvaluator(Evaluator):
    """``--workers K``: a local process pool (spawn start method: no PyBullet state is inherited).

    If a worker dies, the genomes still running are evaluated again one at a
    time on a fresh pool; a genome that kills its worker alone gets
    status "worker died".
    """

    def __init__(self, spec: EvalSpec, workers: int, task: Callable = evaluate_task) -> None:
        super().__init__(spec)
        self.task = task  # the per-genome function (module level, picklable); tests inject faults here
        self.workers = workers
        self.description = f"{workers} local processes"
        self._pool = self._new_pool(workers)

    def _new_pool(self, n: int) -> cf.ProcessPoolExecutor:
        return cf.ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"),
                                      initializer=_init_worker, initargs=(self.spec,))

    def evaluate(self, tasks: list[Task], progress: ProgressFn | None = None) -> dict[int, EvalResult]:
        out: dict[int, EvalResult] = {}
        futures = {self._pool.submit(self.task, self.spec, k, p): (k, p) for k, p in tasks}
        suspects: list[Task] = []
        for fut in cf.as_completed(futures):
            try:
                k, r = fut.result()
            except cf.process.BrokenProcessPool:
                suspects.append(futures[fut])
                continue
            out[k] = r
            if progress:
                progress(1)
        if suspects:
            log.warning("a worker process died; re-running %d genomes one at a time", len(suspects))
            self._pool.shutdown(wait=False, cancel_futures=True)
            for k, p in sorted(suspects, key=lambda t: t[0]):
                out[k] = self._isolated(k, p)
                if progress:
                    progress(1)
            self._pool = self._new_pool(self.workers)
        return out

    def _isolated(self, key: int, payload: Any) -> EvalResult:
        pool = self._new_pool(1)
        try:
            return pool.submit(self.task, self.spec, key, payload).result()[1]
        except cf.process.BrokenProcessPool:
            log.warning("genome %s kills its worker process: no fitness", key)
            return EvalResult(math.nan, status="worker died")
        finally:
            pool.shutdown(wait=False, cancel_futures=True)

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


def require_dask() -> None:
    """Refuse ``--cluster`` in one line when Dask is not installed (it is the ``[dask]`` extra)."""
    import importlib.util
    if importlib.util.find_spec("distributed") is None:
        raise UserError("--cluster needs Dask, which is not installed: pip install 'swingbullet[dask]' "
                        "(or pip install distributed)")


def start_local_cluster(address: str):
    """For ``--cluster local:K``, a local Dask cluster of K single-threaded worker processes; else None."""
    if not address.startswith("local:"):
        return None
    require_dask()
    from distributed import LocalCluster
    try:
        n = int(address.split(":", 1)[1])
        if n < 1:
            raise ValueError
    except ValueError:
        raise UserError(f"--cluster {address!r}: local:K needs a positive number of workers K") from None
    return LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                        silence_logs=logging.ERROR)


class DaskEvaluator(Evaluator):
    """``--cluster tcp://host:port`` (a running scheduler) or ``--cluster local:K`` (a local cluster).

    Each genome is one task; Dask retries tasks whose worker dies, and a genome
    that keeps killing workers gets status "worker died". For SLURM and other
    batch systems start the cluster with dask-jobqueue
    (``SLURMCluster(...).scale(jobs=N)``) and pass its ``scheduler_address``.
    """

    def __init__(self, spec: EvalSpec, address: str) -> None:
        super().__init__(spec)
        require_dask()
        from distributed import Client
        self._cluster = start_local_cluster(address)
        if self._cluster is not None:
            address = self._cluster.scheduler_address
            self.description = f"local Dask cluster, {len(self._cluster.workers)} workers"
        else:
            self.description = f"Dask cluster {address}"
        try:
            self._client = Client(address, timeout=_CLUSTER_TIMEOUT_S)
        except (OSError, TimeoutError, ValueError) as exc:  # ValueError: an unknown address scheme
            if self._cluster is not None:
                self._cluster.close()
            raise UserError(f"cannot reach the Dask scheduler at {address} ({exc}): start it with "
                            f"`dask scheduler` or use --cluster local:K") from None

    def evaluate(self, tasks: list[Task], progress: ProgressFn | None = None) -> dict[int, EvalResult]:
        from distributed import as_completed
        from distributed.scheduler import KilledWorker
        # the spec is small: sent with each task (scattering it once per call confuses Dask's key reuse)
        futs = {self._client.submit(evaluate_task, self.spec, k, p, pure=False): k for k, p in tasks}
        out: dict[int, EvalResult] = {}
        for fut in as_completed(list(futs)):
            k = futs[fut]
            try:
                _, r = fut.result()
            except KilledWorker:
                log.warning("genome %s keeps killing Dask workers: no fitness", k)
                r = EvalResult(math.nan, status="worker died")
            out[k] = r
            if progress:
                progress(1)
        return out

    def close(self) -> None:
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def make_evaluator(spec: EvalSpec, workers: int | None, cluster: str | None) -> Evaluator:
    """Serial for ``workers == 1``, a process pool for K > 1, Dask for a cluster address."""
    if cluster:
        return DaskEvaluator(spec, cluster)
    n = workers if workers is not None else (os.cpu_count() or 1)
    if n < 1:
        raise UserError(f"--workers must be at least 1, got {n}")
    return Evaluator(spec) if n == 1 else PoolEvaluator(spec, n)


def worst_fitness(results: Iterable[EvalResult]) -> float:
    """The fitness a failed genome gets: the generation's worst successful fitness (0 if none)."""
    ok = [r.fitness for r in results if r.ok]
    return float(min(ok)) if ok else 0.0


__all__ = ["EvalSpec", "EvalResult", "Evaluator", "SerialEvaluator", "PoolEvaluator", "DaskEvaluator",
           "make_evaluator", "evaluate_task", "worst_fitness"]
