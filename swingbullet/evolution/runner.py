"""The generation loop behind ``swingbullet evolve``: evaluate, report, reproduce, checkpoint.

Every generation writes ``stats.csv``, ``timing.csv``, ``fitness.png`` (and
``species.png`` for NEAT), ``best.json`` / ``best.pkl`` when the best improves,
and a checkpoint of the *next* generation, so a run killed at any moment
resumes (``resume=True``) from the last checkpoint and produces exactly the
rows an uninterrupted run would have.
"""

from __future__ import annotations

import logging
import math
import platform
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable

from ..errors import UserError
from ..params import load_params
from . import checkpoint as ckpt
from .evaluate import EvalResult, EvalSpec, make_evaluator, worst_fitness
from .genome_io import mlp_network_dict, neat_network_dict, write_best
from .reporting import generation_row, plot_fitness, plot_species, write_csv
from .run_config import RunConfig

log = logging.getLogger(__name__)

RUN_FILES = ("run.json", "stats.csv", "best.json", "best.pkl", "checkpoints")


@dataclass
class RunOptions:
    out: Path
    seed: int
    workers: int | None = None  # None: all cores
    cluster: str | None = None  # Dask address or local:K
    resume: bool = False
    command: list[str] = field(default_factory=list)


@dataclass
class Callbacks:
    """Progress hooks (the CLI wires tqdm bars to them); all optional."""
    start: Callable[[int, int], None] | None = None  # (first generation, last generation + 1)
    generation_start: Callable[[int, int], None] | None = None  # (generation, evaluations in it)
    evaluation: Callable[[int], None] | None = None  # (evaluations done since the last call)
    generation_end: Callable[[dict[str, Any]], None] | None = None  # (stats row)


def _model_io(rc: RunConfig) -> dict[str, Any]:
    """Observation / action names and the input transform, from a world built once here."""
    from ..world import SwingWorld
    from .network import input_transform
    overrides: dict[str, Any] = dict(rc.param_overrides)
    overrides["sim.duration"] = rc.episode_s
    params = load_params(rc.model, overrides=overrides)
    with SwingWorld(params) as world:
        centre, scale = input_transform(world)
        return {"inputs": list(world.observation_names), "outputs": list(world.action_names),
                "centre": centre.tolist(), "scale": scale.tolist(), "params": params.as_dict(),
                "theta0_deg": rc.theta0_deg if rc.theta0_deg is not None else params.sim.theta0_deg}


class _GA:
    def __init__(self, rc: RunConfig, n_in: int, n_out: int, seed: int, state: dict | None) -> None:
        from .ga import GeneticAlgorithm
        self.spec = rc.ga.mlp(n_in, n_out)
        self.alg = (GeneticAlgorithm.from_state(rc.ga, self.spec, state["ga"]) if state
                    else GeneticAlgorithm(rc.ga, self.spec, seed))
        self.generation = state["generation"] if state else 0

    def tasks(self) -> list[tuple[int, Any]]:
        return list(self.alg.population.items())

    def tell(self, fitness: dict[int, float]) -> None:
        self._fitness = fitness

    def reproduce(self) -> None:
        self.alg.reproduce(self._fitness)
        self.generation += 1

    def species(self) -> None:
        return None

    def state(self) -> dict[str, Any]:
        return {"generation": self.generation, "ga": self.alg.state()}

    def describe(self, key: int, payload: Any) -> tuple[dict[str, Any], Any]:
        return mlp_network_dict(self.spec, payload), {"weights": payload, "mlp": self.spec.as_dict()}


class _Neat:
    def __init__(self, rc: RunConfig, n_in: int, n_out: int, seed: int, state: dict | None,
                 io: dict[str, Any]) -> None:
        from .neat_run import NeatAlgorithm, check_io, load_neat_config
        self.rc = rc
        self.config = load_neat_config(rc.neat_text or "", where=rc.path)
        check_io(self.config, n_in, n_out, rc.model, rc.path, tuple(io["inputs"]), tuple(io["outputs"]))
        self.alg = NeatAlgorithm.from_state(self.config, state["neat"]) if state else NeatAlgorithm(self.config, seed)

    @property
    def generation(self) -> int:
        return self.alg.generation

    def tasks(self) -> list[tuple[int, Any]]:
        return list(self.alg.population.items())

    def tell(self, fitness: dict[int, float]) -> None:
        self.alg.tell(fitness)

    def reproduce(self) -> None:
        self.alg.reproduce()

    def species(self) -> dict[int, int]:
        return self.alg.species_sizes()

    def state(self) -> dict[str, Any]:
        return {"generation": self.alg.generation, "neat": self.alg.state()}

    def describe(self, key: int, payload: Any) -> tuple[dict[str, Any], Any]:
        return neat_network_dict(payload, self.config, self.rc.network), payload


def versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version
    out = {"python": platform.python_version()}
    for pkg in ("swingbullet", "pybullet", "neat-python", "numpy", "distributed"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def _check_out_dir(opts: RunOptions) -> dict[str, Any] | None:
    """Refuse to overwrite another run; on resume return the latest checkpoint."""
    out = Path(opts.out)
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out} is a file, not a directory")
    present = [f for f in RUN_FILES if (out / f).exists()]
    if opts.resume:
        if not present:
            raise UserError(f"--resume: {out} holds no run to resume (no checkpoints); drop --resume to start one")
        data = ckpt.latest_checkpoint(out)
        if data is None:
            raise UserError(f"--resume: {out} has no checkpoint to resume from")
        return data
    if present:
        raise UserError(f"--out {out} already holds a run ({', '.join(present)}): add --resume to continue it, "
                        f"or choose another directory")
    return None


def spec_for(rc: RunConfig, mlp: dict | None) -> EvalSpec:
    return EvalSpec(algo=rc.algo, model=rc.model, param_overrides=tuple(sorted(rc.param_overrides.items())),
                    episode_s=rc.episode_s, theta0_deg=rc.theta0_deg, fitness=rc.fitness,
                    weights=asdict(rc.weights), network=rc.network, neat_text=rc.neat_text, mlp=mlp)


def evolve(rc: RunConfig | None, opts: RunOptions, cb: Callbacks | None = None,
           generations: int | None = None) -> dict[str, Any]:
    """Run (or, with ``opts.resume``, continue) an evolution; returns a summary.

    On resume the run's own config comes from its checkpoint (``rc`` is
    ignored) and ``generations``, if given, extends or shortens the run.
    """
    cb = cb or Callbacks()
    out = Path(opts.out)
    resumed = _check_out_dir(opts)
    if resumed is not None:
        rc = resumed["run_config"].with_overrides(generations=generations)
        seed = resumed["seed"]
    else:
        if rc is None:
            raise UserError("no run configuration given")
        rc = rc.with_overrides(generations=generations)
        seed = opts.seed
    io = _model_io(rc)
    n_in, n_out = len(io["inputs"]), len(io["outputs"])
    state = resumed["algo_state"] if resumed else None
    algo = _GA(rc, n_in, n_out, seed, state) if rc.algo == "ga" else _Neat(rc, n_in, n_out, seed, state, io)
    out.mkdir(parents=True, exist_ok=True)
    rows: list[dict[str, Any]] = list(resumed["rows"]) if resumed else []
    timing: list[dict[str, Any]] = list(resumed["timing"]) if resumed else []
    best: dict[str, Any] | None = resumed["best"] if resumed else None
    evaluations = resumed["evaluations"] if resumed else 0
    run_doc = {
        "command": opts.command, "seed": seed, "versions": versions(), "algo": rc.algo, "model": rc.model,
        "fitness": {"preset": rc.fitness, "weights": asdict(rc.weights)}, "episode_s": rc.episode_s,
        "theta0_deg": io["theta0_deg"], "generations": rc.generations, "network": rc.network,
        "config_file": rc.path, "param_overrides": rc.param_overrides, "params": io["params"],
        "inputs": io["inputs"], "outputs": io["outputs"],
        "started": time.strftime("%Y-%m-%dT%H:%M:%S"),
    }
    if resumed is not None:
        old = _read_json(out / "run.json")
        run_doc["started"] = old.get("started", run_doc["started"])
        run_doc["command"] = old.get("command", opts.command)
        run_doc["resumed"] = old.get("resumed", []) + [{"command": opts.command,
                                                        "at": time.strftime("%Y-%m-%dT%H:%M:%S"),
                                                        "from_generation": algo.generation}]
    ckpt.write_json_atomic(out / "run.json", run_doc)
    if resumed is None:
        ckpt.write_atomic(out / "config.ini", rc.text)
    spec = spec_for(rc, algo.spec.as_dict() if rc.algo == "ga" else None)
    title = f"{rc.algo.upper()} {rc.model}, fitness {rc.fitness}, seed {seed}"
    with make_evaluator(spec, opts.workers, opts.cluster) as evaluator:
        run_doc["evaluator"] = evaluator.description
        ckpt.write_json_atomic(out / "run.json", run_doc)
        log.info("evolving %s with %s on %s; writing %s", rc.model, rc.algo, evaluator.description, out)
        if cb.start:
            cb.start(algo.generation, rc.generations)
        while algo.generation < rc.generations:
            gen = algo.generation
            t0 = time.perf_counter()
            tasks = algo.tasks()
            if cb.generation_start:
                cb.generation_start(gen, len(tasks))
            results = evaluator.evaluate(tasks, cb.evaluation)
            evaluations += len(tasks)
            floor = worst_fitness(results.values())
            fitness = {k: (results[k].fitness if results[k].ok else floor) for k, _ in tasks}
            for k, r in results.items():
                if not r.ok:
                    log.warning("generation %d genome %s: %s (fitness set to %g)", gen, k, r.status, floor)
            algo.tell(fitness)
            row = generation_row(gen, evaluations, fitness, results, algo.species())
            rows.append(row)
            bk = row["best_genome"]
            if results[bk].ok and (best is None or fitness[bk] > best["fitness"]):
                payload = dict(tasks)[bk]
                best = _best_record(rc, io, seed, gen, bk, results[bk], payload, algo)
                write_best(out, best["doc"], best["pickled"])
            write_csv(out / "stats.csv", rows)
            plot_fitness(out / "fitness.png", rows, title, rc.fitness)
            if rc.algo == "neat":
                plot_species(out / "species.png", rows)
            algo.reproduce()
            wall = time.perf_counter() - t0
            timing.append({"generation": gen, "wall_s": wall, "evaluations_per_s": len(tasks) / wall})
            write_csv(out / "timing.csv", timing)
            ckpt.save_checkpoint(out, algo.generation, {
                "run_config": rc, "seed": seed, "algo_state": algo.state(), "rows": rows, "timing": timing,
                "best": best, "evaluations": evaluations})
            if cb.generation_end:
                cb.generation_end(row)
    return {"out": str(out), "generations": algo.generation, "best_fitness": best["fitness"] if best else math.nan,
            "best_generation": best["generation"] if best else None,
            "best_info": best["doc"]["fitness"]["info"] if best else {}}


def _best_record(rc: RunConfig, io: dict[str, Any], seed: int, gen: int, key: int, res: EvalResult,
                 payload: Any, algo: Any) -> dict[str, Any]:
    network, pickled = algo.describe(key, payload)
    doc = {"algo": rc.algo, "model": rc.model, "generation": gen, "genome_key": key, "seed": seed,
           "fitness": {"preset": rc.fitness, "total": res.fitness, "terms": res.terms, "info": res.info,
                       "weights": asdict(rc.weights)},
           "episode_s": rc.episode_s, "theta0_deg": io["theta0_deg"], "param_overrides": rc.param_overrides,
           "params": io["params"],
           "inputs": {"names": io["inputs"], "centre": io["centre"], "scale": io["scale"]},
           "outputs": {"names": io["outputs"]},
           "network": network, "config": {"file": rc.path, "text": rc.text}}
    return {"fitness": res.fitness, "generation": gen, "key": key, "doc": doc, "pickled": pickled}


def _read_json(path: Path) -> dict[str, Any]:
    import json
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


__all__ = ["RunOptions", "Callbacks", "evolve", "versions", "sys"]
