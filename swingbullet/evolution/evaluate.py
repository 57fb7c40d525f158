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
import logging
import math
import multiprocessing
import os
import re
import signal
from typing import Any, Callable, Iterable

from ..errors import UserError
from ..workers import check_workers, exit_with_parent
from .context import EvalResult, EvalSpec, _context

log = logging.getLogger(__name__)

Task = tuple[int, Any]
ProgressFn = Callable[[int], None]
_CLUSTER_TIMEOUT_S = 5.0  # s: how long to wait for a Dask scheduler before giving up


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
    """Evaluate several genomes in this process: several to one client where the fitness and world allow it
    (.pendulum_batch; GA and NEAT), other GA genomes in lockstep (.batch), the rest one by one.

    The numbers are those of :func:`evaluate_task` for each genome; if the batch fails as a whole,
    its genomes are evaluated one at a time (so one genome's error costs only that genome).
    """
    if len(tasks) > 1:
        try:
            ctx = _context(spec)
            if ctx.batchable or ctx.shares_client:
                return [(k, r) for (k, _), r in zip(tasks, ctx.evaluate_batch([p for _, p in tasks]))]
        except UserError:
            raise
        except Exception as exc:
            log.warning("a batch of %d genomes failed (%s): evaluating them one at a time", len(tasks), exc)
    return [evaluate_task(spec, k, p) for k, p in tasks]


def _one(task: Callable, spec: EvalSpec, key: int, payload: Any) -> list[tuple[int, EvalResult]]:
    return [task(spec, key, payload)]


def batch_size(spec: EvalSpec) -> int:
    """Genomes per job: ``spec.batch`` for the GA (lockstep, .batch), 1 for NEAT (one network at a time)."""
    return max(1, int(spec.batch)) if spec.algo == "ga" else 1


JOBS_PER_WORKER = 2  # jobs per worker and generation when genomes share a client's slots (.pendulum_batch)


def job_size(spec: EvalSpec, n_tasks: int, workers: int) -> int:
    """Genomes per job: :func:`batch_size`, or, where genomes share one client's slots (.pendulum_batch,
    whose slots take the next genome as one ends), a share of the generation: ``JOBS_PER_WORKER`` jobs
    per worker. The numbers do not depend on it."""
    from .pendulum_batch import LEAN_PRESETS
    size = batch_size(spec)
    if spec.fitness not in LEAN_PRESETS or (spec.algo != "ga" and not _context(spec).shares_client):
        return size  # (NEAT: its genomes share a client where the world allows it; asked of this process's world)
    return max(size, math.ceil(n_tasks / (JOBS_PER_WORKER * max(1, workers))))


def chunks(tasks: list[Task], size: int) -> list[list[Task]]:
    """``tasks`` dealt round-robin into ``ceil(n / size)`` jobs of at most ``size`` (job j: tasks j, j + J, ...).

    A GA generation is ordered elites, children, newcomers; random newcomers mostly end early
    (.shortcut), children and elites run their whole episode. Consecutive chunks put all newcomers into
    the last job, so with a few jobs per worker one worker idled while the other ran two slow jobs (the
    GA study's sweep kept 1.64 of 2 cores busy). Dealt round-robin, every job gets the same mix.
    Each genome's result is its own (``tests/test_pendulum_batch.py``), so the split changes no number.
    """
    size = max(1, int(size))
    jobs = -(-len(tasks) // size)
    return [tasks[j::jobs] for j in range(jobs)]


class Evaluator:
    """Base: ``evaluate(tasks, progress) -> {key: EvalResult}``; ``close()``."""
    description = "serial"

    def __init__(self, spec: EvalSpec) -> None:
        self.spec = spec

    def evaluate(self, tasks: list[Task], progress: ProgressFn | None = None) -> dict[int, EvalResult]:
        out = {}
        for chunk in chunks(tasks, job_size(self.spec, len(tasks), 1)):
            for k, r in evaluate_chunk(self.spec, chunk):
                out[k] = r
            if progress:
                progress(len(chunk))
        return out

    def close(self) -> None:
        pass

    def __enter__(self) -> "Evaluator":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


SerialEvaluator = Evaluator


def _init_worker(spec: EvalSpec, parent_pid: int | None = None) -> None:
    """Pool initializer: build the world before the first genome arrives.

    Workers ignore SIGINT: a terminal's Ctrl-C reaches the whole process group, and the
    parent alone turns it into one line and shuts the pool down. A worker exits when
    ``parent_pid`` (the command's process) dies, even by ``kill -9``.
    """
    if parent_pid is not None:
        exit_with_parent(parent_pid)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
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
                                      initializer=_init_worker, initargs=(self.spec, os.getpid()))

    def evaluate(self, tasks: list[Task], progress: ProgressFn | None = None) -> dict[int, EvalResult]:
        out: dict[int, EvalResult] = {}
        if self.task is evaluate_task:  # chunks of genomes in lockstep (.batch)
            futures = {self._pool.submit(evaluate_chunk, self.spec, c): c
                       for c in chunks(tasks, job_size(self.spec, len(tasks), self.workers))}
        else:  # an injected per-genome function: one genome per job
            futures = {self._pool.submit(_one, self.task, self.spec, k, p): [(k, p)] for k, p in tasks}
        suspects: list[Task] = []
        for fut in cf.as_completed(futures):
            try:
                done = fut.result()
            except cf.process.BrokenProcessPool:
                suspects.extend(futures[fut])
                continue
            out.update(done)
            if progress:
                progress(len(done))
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


def require_dask(address: str | None = None) -> None:
    """Refuse ``--cluster`` in one line when Dask is not installed (it is the ``[dask]`` extra).

    ``address``: the cluster asked for, to name in the Python API's wording (``cluster='local:2'``); None:
    the command line's words only."""
    import importlib.util
    if importlib.util.find_spec("distributed") is None:
        said = " needs Dask, which is not installed: pip install 'swingbullet[dask]' (or pip install distributed)"
        raise UserError(f"--cluster{said}", api=None if address is None else f"cluster={address!r}{said}")


_SCHEMES = ("tcp", "tls", "inproc", "ucx", "ws", "wss")  # Dask's address schemes (distributed.comm)
_HOST_PORT = re.compile(r"(\[[0-9A-Fa-f:.]+\]|[^\s:/\[\]]+):\d{1,5}")  # host:port, [ipv6]:port


def check_cluster_address(address: str) -> int | None:
    """Refuse, before Dask is looked for, a ``--cluster`` that is neither ``local:K`` nor a scheduler address
    (``tcp://host:port``, another Dask scheme, or ``host:port``); returns K of ``local:K``, else None."""
    def refuse(what: str) -> UserError:
        return UserError(f"--cluster {address!r}{what}", api=f"cluster={address!r}{what}")
    if address.startswith("local:"):
        try:
            n = int(address.split(":", 1)[1])
            if n < 1:
                raise ValueError
        except ValueError:
            raise refuse(": local:K needs a positive number of workers K") from None
        return check_workers(n, "--cluster local:K with K =", api=f"cluster={address!r}: K = ")
    example = "e.g. tcp://127.0.0.1:8786, as `dask scheduler` prints it"
    scheme, sep, rest = address.partition("://")
    if sep:
        if scheme.lower() not in _SCHEMES:
            raise refuse(f" is not a Dask scheduler address: its address scheme {scheme!r} is not one of "
                         f"{', '.join(_SCHEMES)} ({example}), or give local:K")
        if rest.strip() and not any(c.isspace() for c in rest):
            return None
    elif _HOST_PORT.fullmatch(address):
        return None
    raise refuse(f" is not a Dask scheduler address: give tcp://HOST:PORT ({example}) or local:K for K local "
                 f"workers")


def start_local_cluster(address: str):
    """For ``--cluster local:K``, a local Dask cluster of K single-threaded worker processes; else None."""
    n = check_cluster_address(address)
    if n is None:
        return None
    require_dask(address)
    from distributed import LocalCluster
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
        check_cluster_address(address)
        require_dask(address)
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
            said = f"cannot reach the Dask scheduler at {address} ({exc}): start it with `dask scheduler` or use"
            raise UserError(f"{said} --cluster local:K", api=f"{said} cluster='local:K'") from None

    def evaluate(self, tasks: list[Task], progress: ProgressFn | None = None) -> dict[int, EvalResult]:
        from distributed import as_completed
        from distributed.scheduler import KilledWorker
        # the spec is small: sent with each task (scattering it once per call confuses Dask's key reuse)
        workers = max(1, len(self._client.scheduler_info().get("workers", {})))
        futs = {self._client.submit(evaluate_chunk, self.spec, c, pure=False): c
                for c in chunks(tasks, job_size(self.spec, len(tasks), workers))}
        out: dict[int, EvalResult] = {}
        for fut in as_completed(list(futs)):
            chunk = futs[fut]
            try:
                out.update(fut.result())
            except KilledWorker:  # one at a time, so only the genome that kills its worker loses its fitness
                for k, p in chunk:
                    out[k] = self._alone(k, p)
            if progress:
                progress(len(chunk))
        return out

    def _alone(self, key: int, payload: Any) -> EvalResult:
        from distributed.scheduler import KilledWorker
        try:
            return self._client.submit(evaluate_task, self.spec, key, payload, pure=False).result()[1]
        except KilledWorker:
            log.warning("genome %s keeps killing Dask workers: no fitness", key)
            return EvalResult(math.nan, status="worker died")

    def close(self) -> None:
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def make_evaluator(spec: EvalSpec, workers: int | None, cluster: str | None) -> Evaluator:
    """Serial for ``workers == 1``, a process pool for K > 1, Dask for a cluster address."""
    if cluster:
        return DaskEvaluator(spec, cluster)
    n = check_workers(workers, api="workers=") if workers is not None else (os.cpu_count() or 1)
    return Evaluator(spec) if n == 1 else PoolEvaluator(spec, n)


def worst_fitness(results: Iterable[EvalResult]) -> float:
    """The fitness a failed genome gets: the generation's worst successful fitness (0 if none)."""
    ok = [r.fitness for r in results if r.ok]
    return float(min(ok)) if ok else 0.0


__all__ = ["EvalSpec", "EvalResult", "Evaluator", "SerialEvaluator", "PoolEvaluator", "DaskEvaluator",
           "make_evaluator", "evaluate_task", "worst_fitness"]
