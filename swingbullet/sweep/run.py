"""Run a sweep: every (cell, seed) an ordinary ``swingbullet evolve`` run directory, resumable.

Layout of ``DIR``::

    sweep.json                      what the sweep is (config text, grid, fixed overrides, seeds, generations)
    runs/<cell>/seed-<seed>/        one evolve run directory per cell and seed (inspect / replay / compare it)
    sweep.csv, table.md, sweep.png  the summary (:mod:`.summary`), rewritten after every run
    cost.csv                        what each run cost: wall and CPU seconds (:func:`run_cost`), one row per run
                                    (or resumed part of one) this machine ran

A finished run (its last checkpoint is for generation ``generations``) is
skipped; a run killed part-way resumes from its last checkpoint (the runner's
own resume), so a resumed sweep gives the same files as an uninterrupted one.
"""

from __future__ import annotations

import json
import logging
import os
import resource
import time
from contextlib import nullcontext
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from ..errors import UserError
from ..evolution import checkpoint as ckpt
from ..evolution.runner import Callbacks, RunOptions, evolve
from ..progress import Progress
from ..rundir import DirLock, check_writable, write_json_atomic
from .grid import Cell

log = logging.getLogger(__name__)

FORMAT = "swingbullet-sweep-1"
_SPEC_KEYS = ("algo", "model", "config_text", "grid", "set", "seeds", "generations")


@dataclass
class SweepPlan:
    """Everything a sweep runs, checked before anything is written."""
    out: Path
    algo: str
    model: str
    config_file: str
    config_text: str
    grid: list[tuple[str, list[str]]]
    fixed: list[tuple[str, str]]
    seeds: list[int]
    generations: int
    cells: list[tuple[Cell, str, Any]]  # (cell, config text, RunConfig)
    command: list[str] = field(default_factory=list)

    def document(self) -> dict[str, Any]:
        return {"format": FORMAT, "algo": self.algo, "model": self.model, "config_file": self.config_file,
                "config_text": self.config_text, "grid": [[k, list(v)] for k, v in self.grid],
                "set": [[k, v] for k, v in self.fixed], "seeds": list(self.seeds), "generations": self.generations,
                "cells": [{"name": c.name, "overrides": dict(c.overrides)} for c, _, _ in self.cells],
                "command": self.command, "started": time.strftime("%Y-%m-%dT%H:%M:%S")}

    def run_dir(self, cell: Cell, seed: int) -> Path:
        return self.out / "runs" / cell.name / f"seed-{seed}"


def check_out(plan: SweepPlan, resume: bool) -> None:
    """Refuse a directory that holds another sweep or anything else; on resume the sweep must be the same."""
    out = plan.out
    check_writable(out)
    doc_path = out / "sweep.json"
    if doc_path.is_file():
        DirLock(out, "--out").acquire().release()  # a sweep running there now: say so before any other advice
        try:
            old = json.loads(doc_path.read_text())
        except (OSError, ValueError) as exc:
            raise UserError(f"--out {out}: sweep.json is unreadable ({exc}); choose another directory") from None
        if not isinstance(old, dict) or old.get("format") != FORMAT:
            raise UserError(f"--out {out} holds a sweep.json that is not a swingbullet sweep; choose another directory")
        new = plan.document()
        differ = [k for k in _SPEC_KEYS if json.dumps(old.get(k)) != json.dumps(new[k])]
        if differ:
            raise UserError(f"--out {out} holds another sweep (its {', '.join(differ)} differ): choose another "
                            f"directory, or repeat that sweep's own command with --resume")
        if not resume:
            raise UserError(f"--out {out} already holds this sweep: add --resume to finish it")
        return
    if resume:
        raise UserError(f"--resume: {out} holds no sweep (no sweep.json); drop --resume to start one")
    if out.exists() and any(out.iterdir()):
        what = "a run" if (out / "run.json").exists() else "other files"
        raise UserError(f"--out {out} is not empty (it holds {what}): a sweep needs a new or empty directory")


def check_run_length(run_dir: Path, generation_cells: list, generations: int) -> None:
    """Refuse (UserError) a run of the sweep with more generations than the sweep's (extended by
    ``evolve --resume --generations``; ``generation_cells``: its stats.csv generation column, counted from 0):
    its rows would mix runs of different lengths."""
    gens = []
    for g in generation_cells:
        try:
            gens.append(int(g))
        except (TypeError, ValueError):
            continue
    if gens and max(gens) + 1 > generations:
        raise UserError(f"sweep: the run {run_dir} has {max(gens) + 1} generations, the sweep {generations}: it "
                        f"was extended on its own (evolve --resume --generations); move it out of the sweep's runs/ "
                        f"or start a new sweep with --generations {max(gens) + 1}")


def check_run_lengths(plan: "SweepPlan") -> None:
    """:func:`check_run_length` for every run of ``plan`` that has a stats.csv."""
    import csv
    for cell, _, _ in plan.cells:
        for seed in plan.seeds:
            stats = plan.run_dir(cell, seed) / "stats.csv"
            if stats.is_file():
                with open(stats, newline="") as fh:
                    check_run_length(stats.parent, [r.get("generation") for r in csv.DictReader(fh)],
                                     plan.generations)


def finished(run_dir: Path, generations: int) -> bool:
    """True when the run's last checkpoint is for generation ``generations`` (it evaluated all of them)."""
    cps = ckpt.list_checkpoints(run_dir)
    if not cps:
        return False
    return int(cps[-1].stem.split("-")[1]) >= generations


def run_sweep(plan: SweepPlan, workers: int | None, cluster: str | None, resume: bool,
              on_run: Callable[[int, int, str], None] | None = None,
              after_run: Callable[[], None] | None = None, progress: bool = False) -> dict[str, int]:
    """Run every (cell, seed) not finished yet; returns counts of runs done / skipped. ``progress``: each run's
    generation and evaluation bars on a terminal, else a log line per generation (as ``evolve`` shows them)."""
    check_out(plan, resume)
    check_run_lengths(plan)  # before any run: a run extended on its own is named, not mixed in
    plan.out.mkdir(parents=True, exist_ok=True)
    done = skipped = 0
    with DirLock(plan.out, "--out"):
        if not (plan.out / "sweep.json").is_file():
            write_json_atomic(plan.out / "sweep.json", plan.document())
        total = len(plan.cells) * len(plan.seeds)
        k = 0
        for cell, _text, rc in plan.cells:
            for seed in plan.seeds:
                k += 1
                rd = plan.run_dir(cell, seed)
                if finished(rd, plan.generations):
                    skipped += 1
                    continue
                if on_run:
                    on_run(k, total, f"{cell.label}, seed {seed}")
                rd.parent.mkdir(parents=True, exist_ok=True)
                again = (rd / "run.json").is_file()
                opts = RunOptions(out=rd, seed=seed, workers=workers, cluster=cluster, resume=again,
                                  command=plan.command + [f"# cell {cell.label}, seed {seed}"],
                                  restart_hint=f"delete {rd} and repeat the sweep with --resume to rerun that seed")
                log.info("sweep run %d/%d: %s, seed %d%s", k, total, cell.label, seed, " (resumed)" if again else "")
                before = run_cost()
                with Progress() if progress else nullcontext() as bars:
                    evolve(None if again else rc, opts, cb=bars.callbacks(Callbacks) if bars else None,
                           generations=plan.generations)
                _log_cost(plan.out / "cost.csv", cell.name, seed, again, before, run_cost(), cluster is not None)
                done += 1
                if after_run:
                    after_run()
    return {"done": done, "skipped": skipped}


COST_COLUMNS = ("cell", "seed", "resumed", "wall_s", "cpu_s", "cpu_s_main", "where")


def run_cost() -> tuple[float, float, float]:
    """(wall s, CPU s of this process and its reaped children, CPU s of this process alone) so far.

    A run's process-pool workers are reaped when its evaluator closes at the run's end, so the difference
    across one run is its whole CPU time, workers included (``--workers K``). Dask workers are other
    processes: on a cluster only this process's share is counted (``where`` says so).
    """
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    mine = own.ru_utime + own.ru_stime
    return time.monotonic(), mine + kids.ru_utime + kids.ru_stime, mine


def _log_cost(path: Path, cell: str, seed: int, resumed: bool, before: tuple[float, float, float],
              after: tuple[float, float, float], cluster: bool) -> None:
    """Append one run's row to cost.csv (appended with a flush, not rewritten: it is a log, not a result)."""
    new = not path.is_file()
    row = [cell, str(seed), "yes" if resumed else "no", f"{after[0] - before[0]:.1f}", f"{after[1] - before[1]:.1f}",
           f"{after[2] - before[2]:.1f}", "cluster (this process only)" if cluster else "local"]
    with open(path, "a") as fh:
        if new:
            fh.write(",".join(COST_COLUMNS) + "\n")
        fh.write(",".join(row) + "\n")
        fh.flush()
        os.fsync(fh.fileno())


def cost_summary(path: Path) -> dict[str, float]:
    """Totals of cost.csv: runs (rows), wall_s, cpu_s (empty totals if there is none yet)."""
    import csv
    if not path.is_file():
        return {"runs": 0, "wall_s": 0.0, "cpu_s": 0.0}
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    return {"runs": len(rows), "wall_s": sum(float(r["wall_s"]) for r in rows),
            "cpu_s": sum(float(r["cpu_s"]) for r in rows)}
