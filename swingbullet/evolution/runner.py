"""The generation loop behind ``swingbullet evolve``: evaluate, report, reproduce, checkpoint.

Order of a start: check ``--out`` is writable and holds no other run (or,
resuming, read and validate its ``run.json`` and newest checkpoint); build the
model's world and the algorithm; connect the evaluator (workers, Dask); only
then create the directory, lock it (:class:`~swingbullet.rundir.DirLock`),
remove leftover temporaries and write ``run.json`` / ``config.ini``. A start
that fails leaves ``--out`` as it was (a directory it created is removed).

Every generation the reporters write ``stats.csv``, ``timing.csv``,
``fitness.png`` (``species.png`` for NEAT), ``best.json`` / ``best.pkl`` when
the best improves; then the checkpoint of the *next* generation is written and
its SHA-256 recorded in ``run.json``. A run killed at any moment resumes from
its last recorded checkpoint (or from the start, when none was written) and
produces exactly the rows an uninterrupted run would have.
"""

from __future__ import annotations

import logging
import math
import platform
import shlex
import shutil
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable

from ..errors import UserError
from ..params import episode_overrides, load_params
from ..rundir import DirLock, check_writable, remove_temporaries, write_atomic, write_json_atomic
from . import checkpoint as ckpt
from .algorithms import Algorithm, make_algorithm
from .best_doc import BestDocument
from .documents import Checkpoint, RunDocument, config_hash, read_json_doc
from .evaluate import EvalResult, EvalSpec, evaluate_task, make_evaluator, worst_fitness
from .reporters import BaseReporter, CheckpointReporter, ReporterSet, RunState, default_reporters
from .reporting import generation_row
from .run_config import RunConfig
from .shortcut import needs_full_replay

log = logging.getLogger(__name__)

RUN_FILES = ("run.json", "stats.csv", "best.json", "best.pkl", "checkpoints")


_RESTART_HINT = "start a new run with another --out"


@dataclass
class RunOptions:
    out: Path
    seed: int
    workers: int | None = None  # None: all cores
    cluster: str | None = None  # Dask address or local:K
    resume: bool = False
    command: list[str] = field(default_factory=list)
    overrides: dict[str, Any] = field(default_factory=dict)  # command-line overrides of the config (run.json)
    restart_hint: str = _RESTART_HINT  # the advice when a resumed run's checkpoints are lost


@dataclass
class Callbacks:
    """Progress hooks (the CLI wires bars or log lines to them); all optional."""
    start: Callable[[int, int], None] | None = None  # (first generation, last generation + 1)
    generation_start: Callable[[int, int], None] | None = None  # (generation, evaluations in it)
    evaluation: Callable[[int], None] | None = None  # (evaluations done since the last call)
    generation_end: Callable[[dict[str, Any]], None] | None = None  # (stats row)


def _model_io(rc: RunConfig) -> dict[str, Any]:
    """Observation / action names and the input transform, from a world built once here."""
    from ..episode import check_episode_size
    from ..world import SwingWorld
    from .network import input_transform
    from .representation import io_blocks
    params = load_params(rc.model, overrides=episode_overrides(rc.param_overrides, rc.episode_s, rc.theta0_deg))
    with SwingWorld(params) as world:
        check_episode_size(world, rc.episode_s)
        centre, scale = input_transform(world)
        blocks = io_blocks(rc.representation, world, centre, scale)
        return {"inputs": list(world.observation_names), "outputs": list(world.action_names),
                "blocks": blocks, "params": params.as_dict(),
                "theta0_deg": params.sim.theta0_deg}


def versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version
    out = {"python": platform.python_version()}
    for pkg in ("swingbullet", "pybullet", "neat-python", "numpy", "distributed"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def read_run(out: Path) -> tuple[RunDocument, RunConfig]:
    """The run document of ``out`` and the configuration it describes (validated)."""
    path = Path(out) / "run.json"
    if not path.is_file():
        _refuse_headless(Path(out))
        raise UserError(f"--resume: {out} holds no run to resume (no run.json); drop --resume to start one",
                        api=f"resume=True: {str(out)!r} holds no run to resume (no run.json); drop resume=True to "
                            f"start one")
    from ..rl.rundir import is_rl_run
    if is_rl_run(Path(out)):
        train = f"`swingbullet train --out {shlex.quote(str(out))} --resume`"  # RL has no Python API function
        raise UserError(f"--resume: {out} is a reinforcement-learning run: continue it with {train}",
                        api=f"resume=True: {str(out)!r} is a reinforcement-learning run (sb.evolve continues "
                            f"evolution runs only): continue it with {train}")
    try:
        doc = RunDocument.from_dict(read_json_doc(path, "run document"), str(path))
        return doc, doc.run_config(str(path))
    except UserError as exc:  # truncated, edited, or of another version: say what to do
        api = exc.api if exc.api is not None else exc.cli  # both wordings kept, whichever is reporting now
        raise UserError(f"{exc.cli}: the run cannot be resumed; restore its run.json, or choose a new --out "
                        f"(or remove {out})", api=f"{api}: the run cannot be resumed; restore its run.json, or "
                        f"choose another out= (or remove {out})") from None


def _refuse_headless(out: Path) -> None:
    """UserError if ``out`` holds a run's files but no run.json: neither --resume nor a new run can use it."""
    present = [f for f in RUN_FILES if f != "run.json" and (out / f).exists()]
    if present:
        why = (f"holds {', '.join(present)} but no run.json: the run cannot be resumed and a new run would mix "
               f"with its files; choose")
        raise UserError(f"--out {out} {why} a new --out (or remove {out})",
                        api=f"out={str(out)!r} {why} another out= (or remove {out})")


def _present(out: Path) -> list[str]:
    return [f for f in RUN_FILES if (out / f).exists()]


def _check_new(out: Path) -> None:
    from ..outputs import EPISODE_FILES, refuse_foreign
    refuse_foreign(out, EPISODE_FILES + ("learning.csv", "sweep.csv", "pareto.csv", "report.md"),
                   "another command's results", api="out")
    if not (out / "run.json").exists():
        _refuse_headless(out)
    present = _present(out)
    if present:
        held = f"already holds a run ({', '.join(present)})"
        raise UserError(f"--out {out} {held}: add --resume to continue it, or choose another directory",
                        api=f"out={str(out)!r} {held}: pass resume=True to continue it, or choose another "
                            f"directory")


def spec_for(rc: RunConfig, mlp: dict | None) -> EvalSpec:
    return EvalSpec(algo=rc.algo, model=rc.model, param_overrides=tuple(sorted(rc.param_overrides.items())),
                    episode_s=rc.episode_s, theta0_deg=rc.theta0_deg, fitness=rc.fitness,
                    weights=asdict(rc.weights), network=rc.network, neat_text=rc.neat_text, mlp=mlp,
                    representation=asdict(rc.representation) if rc.ga or rc.neat_representation else None)


class _Start:
    """Everything a run needs, checked before anything is written."""

    def __init__(self, rc: RunConfig | None, opts: RunOptions, generations: int | None) -> None:
        out = Path(opts.out)
        self.run: RunDocument | None = None
        self.cp: Checkpoint | None = None
        if opts.resume:
            self.run, rc = read_run(out)
            rc = rc.with_overrides(generations=generations)
            self.seed = self.run.seed
            self.cp = ckpt.latest_checkpoint(out, self.run)
            if self.cp is None and self.run.checkpoints:
                lost = (f"{out}/run.json records checkpoints ({', '.join(sorted(self.run.checkpoints))}) that are "
                        f"not in checkpoints/: restore them, or")
                raise UserError(f"--resume: {lost} {opts.restart_hint}",
                                api=f"resume=True: {lost} start a new run with another out="
                                if opts.restart_hint == _RESTART_HINT else None)
            if self.cp is not None and rc.generations < self.cp.generation:
                done = (f"{rc.generations} is below the {self.cp.generation} generations {out} has already "
                        f"run: give a total of at least {self.cp.generation}, or start a new run")
                raise UserError(f"--generations {done} with another --out",
                                api=f"generations={done} with another out=")
        else:
            if rc is None:
                raise UserError("no run configuration given")
            _check_new(out)
            rc = rc.with_overrides(generations=generations)
            self.seed = opts.seed
        self.rc = rc
        self.io = _model_io(rc)
        self.algo: Algorithm = make_algorithm(rc, self.io, self.seed, self.cp.algo_state if self.cp else None)


def _run_document(start: _Start, opts: RunOptions, evaluator: str) -> RunDocument:
    rc, io = start.rc, start.io
    now = time.strftime("%Y-%m-%dT%H:%M:%S")
    info = {"versions": versions(), "evaluator": evaluator,
            "fitness": {"preset": rc.fitness, "weights": asdict(rc.weights)}, "episode_s": rc.episode_s,
            "theta0_deg": io["theta0_deg"], "network": rc.network, "param_overrides": rc.param_overrides,
            "params": io["params"], "inputs": io["inputs"], "outputs": io["outputs"]}
    if start.run is not None:  # resuming: keep how it started, add this resume
        doc = start.run
        doc.generations = rc.generations
        doc.resumed = doc.resumed + [{"command": opts.command, "at": now, "from_generation": start.algo.generation}]
        doc.info = {**doc.info, **info}
        return doc
    return RunDocument(seed=start.seed, algo=rc.algo, model=rc.model, generations=rc.generations,
                       config_file=rc.path, config_text=rc.text, overrides=dict(opts.overrides),
                       config_hash=config_hash(rc), command=opts.command, started=now, info=info)


def evolve(rc: RunConfig | None, opts: RunOptions, cb: Callbacks | None = None,
           generations: int | None = None, reporters: list[BaseReporter] | None = None) -> dict[str, Any]:
    """Run (or, with ``opts.resume``, continue) an evolution; returns a summary.

    On resume the run's own config comes from its run.json (``rc`` is ignored)
    and ``generations``, if given, extends the run (a total below the generations done is refused). ``reporters``
    are added after the default ones (stats, plots, best genome).
    """
    cb = cb or Callbacks()
    out = Path(opts.out)
    check_writable(out, api="out")  # api: the keyword of sb.evolve, for the Python API's wording
    lock = DirLock(out, api="out").acquire() if out.is_dir() else None  # an existing directory: lock, then read
    created = False
    try:
        start = _Start(rc, opts, generations)
        rc, algo = start.rc, start.algo
        spec = spec_for(rc, algo.eval_network())
        with make_evaluator(spec, opts.workers, opts.cluster) as evaluator:
            if lock is None:  # a new directory: create and lock it only now that everything is checked
                created = not out.exists()
                out.mkdir(parents=True, exist_ok=True)
                lock = DirLock(out, api="out").acquire()
                if not opts.resume:
                    _check_new(out)  # another process may have started a run here meanwhile
            remove_temporaries(out)
            run_doc = _run_document(start, opts, evaluator.description)
            write_json_atomic(out / "run.json", run_doc.to_dict())
            if start.run is None:
                write_atomic(out / "config.ini", rc.text)
            summary = _loop(start, run_doc, evaluator, out, cb, reporters)
        return summary
    except BaseException:
        if created and lock is not None and not ckpt.list_checkpoints(out):
            # a start that failed leaves nothing behind; one that lost the lock race leaves the winner's run alone
            shutil.rmtree(out, ignore_errors=True)
        elif out.is_dir() and lock is not None:
            remove_temporaries(out)
        raise
    finally:
        if lock is not None:
            lock.release()


def _loop(start: _Start, run_doc: RunDocument, evaluator: Any, out: Path, cb: Callbacks,
          extra: list[BaseReporter] | None) -> dict[str, Any]:
    rc, io, algo, seed, cp = start.rc, start.io, start.algo, start.seed, start.cp
    state = RunState(out=out, title=f"{rc.algo.upper()} {rc.model}, fitness {rc.fitness}, seed {seed}",
                     fitness=rc.fitness,
                     rows=list(cp.rows) if cp else [], timing=list(cp.timing) if cp else [],
                     best=cp.best if cp else None, evaluations=cp.evaluations if cp else 0)
    reporters = ReporterSet(default_reporters() + list(extra or []) + [CheckpointReporter(run_doc, lambda st: Checkpoint(
        generation=algo.generation, algo=rc.algo, seed=seed, config_hash=run_doc.config_hash,
        algo_state=algo.state(), rows=st.rows, timing=st.timing, best=st.best, evaluations=st.evaluations))])
    log.info("evolving %s with %s on %s; writing %s", rc.model, rc.algo, evaluator.description, out)
    if cb.start:
        cb.start(algo.generation, rc.generations)
    reporters.start_run(state, algo.generation, rc.generations)
    while algo.generation < rc.generations:
        gen = algo.generation
        t0 = time.perf_counter()
        tasks = algo.tasks()
        if cb.generation_start:
            cb.generation_start(gen, len(tasks))
        reporters.start_generation(gen, len(tasks))
        results = evaluator.evaluate(tasks, cb.evaluation)
        state.evaluations += len(tasks)
        failed = [k for k, _ in tasks if not results[k].ok]
        if len(failed) == len(tasks):
            said = (f"every genome of generation {gen} failed (the first, genome {failed[0]}: "
                    f"{results[failed[0]].status}): check the model parameters")
            raise UserError(f"{said} and --episode", api=f"{said} (params=) and episode=")
        floor = worst_fitness(results.values())
        fitness = {k: (results[k].fitness if results[k].ok else floor) for k, _ in tasks}
        for k in failed:
            log.warning("generation %d genome %s: %s (fitness set to %g)", gen, k, results[k].status, floor)
        row = generation_row(gen, state.evaluations, fitness, results, algo.species())
        bk = row["best_genome"]
        if needs_full_replay(results[bk]):  # its info covers only the part of its episode that ran
            results[bk] = _full_result(evaluator.spec, bk, dict(tasks), results[bk])
            row = generation_row(gen, state.evaluations, fitness, results, algo.species())
        algo.tell(fitness)
        state.rows.append(row)
        bk = row["best_genome"]
        if results[bk].ok and (state.best is None or fitness[bk] > state.best["fitness"]):
            state.best = _best_record(rc, io, seed, gen, bk, results[bk], dict(tasks)[bk], algo)
            reporters.new_best(state, state.best)
        wall = time.perf_counter() - t0
        state.timing.append({"generation": gen, "wall_s": wall, "evaluations_per_s": len(tasks) / wall})
        reporters.end_generation(state, row)
        if cb.generation_end:
            cb.generation_end(row)
    reporters.end_run(state)
    best = state.best
    return {"out": str(out), "generations": algo.generation, "best_fitness": best["fitness"] if best else math.nan,
            "best_generation": best["generation"] if best else None,
            "best_info": best["doc"]["fitness"]["info"] if best else {},
            "best_replayed_deg": _replayed_amplitude(start, best) if best else math.nan,
            "amplitude_cap_deg": rc.weights.amplitude_cap_deg}


def _full_result(spec: EvalSpec, key: int, payloads: dict[int, Any], short: EvalResult) -> EvalResult:
    """The whole episode of a genome whose episode ended early (in this process): its exact info.

    Its fitness and terms must equal the shortcut's (.shortcut); anything else is a bug, refused.
    """
    _, full = evaluate_task(spec, key, payloads[key], full=True)
    if full.fitness != short.fitness or full.terms != short.terms:
        raise RuntimeError(f"internal error: genome {key}'s early-ended episode scored {short.fitness!r}, "
                           f"its whole episode {full.fitness!r} ({short.shortcut})")
    return full


def _replayed_amplitude(start: _Start, best: dict[str, Any]) -> float:
    """The best genome's uncapped amplitude, deg, from one replay of its episode in this process."""
    from ..recording import summary
    from .evaluate import _context
    from .genome_io import controller_from_best
    ctx = _context(spec_for(start.rc, start.algo.eval_network()))
    ctx.world.restore()
    from ..episode import run_episode
    rec = run_episode(ctx.world, controller_from_best(best["doc"]),
                      start.rc.episode_s, energy=False)
    return float(summary(rec)["max_amplitude_deg"])


def _best_record(rc: RunConfig, io: dict[str, Any], seed: int, gen: int, key: int, res: EvalResult,
                 payload: Any, algo: Algorithm) -> dict[str, Any]:
    network, pickled = algo.describe(key, payload)
    doc = BestDocument(algo=rc.algo, model=rc.model, generation=gen, genome_key=key, seed=seed,
                       fitness={"preset": rc.fitness, "total": res.fitness, "terms": res.terms, "info": res.info,
                                "weights": asdict(rc.weights)},
                       episode_s=rc.episode_s, theta0_deg=io["theta0_deg"], param_overrides=rc.param_overrides,
                       params=io["params"], inputs=io["blocks"][0], outputs=io["blocks"][1], network=network,
                       config={"file": rc.path, "text": rc.text})
    # the checkpoint keeps the best as plain data (its unpickling allow-list has no swingbullet classes)
    return {"fitness": res.fitness, "generation": gen, "key": key, "doc": doc.to_dict(), "pickled": pickled}


__all__ = ["Callbacks", "RunOptions", "evolve", "read_run", "spec_for", "versions"]
