"""Run a sweep: every (cell, seed) an ordinary ``swingbullet evolve`` run directory, resumable.

Layout of ``DIR``::

    sweep.json                      what the sweep is (config text, grid, fixed overrides, seeds, generations)
    runs/<cell>/seed-<seed>/        one evolve run directory per cell and seed (inspect / replay / compare it)
    sweep.csv, table.md, sweep.png  the summary (:mod:`.summary`), rewritten after every run

A finished run (its last checkpoint is for generation ``generations``) is
skipped; a run killed part-way resumes from its last checkpoint (the runner's
own resume), so a resumed sweep gives the same files as an uninterrupted one.
"""

from __future__ import annotations

import json
import logging
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from ..errors import UserError
from ..evolution import checkpoint as ckpt
from ..evolution.runner import RunOptions, evolve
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
        if old.get("format") != FORMAT:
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


def finished(run_dir: Path, generations: int) -> bool:
    """True when the run's last checkpoint is for generation ``generations`` (it evaluated all of them)."""
    cps = ckpt.list_checkpoints(run_dir)
    if not cps:
        return False
    return int(cps[-1].stem.split("-")[1]) >= generations


def run_sweep(plan: SweepPlan, workers: int | None, cluster: str | None, resume: bool,
              on_run: Callable[[int, int, str], None] | None = None,
              after_run: Callable[[], None] | None = None) -> dict[str, int]:
    """Run every (cell, seed) not finished yet; returns counts of runs done / skipped."""
    check_out(plan, resume)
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
                                  command=plan.command + [f"# cell {cell.label}, seed {seed}"])
                log.info("sweep run %d/%d: %s, seed %d%s", k, total, cell.label, seed, " (resumed)" if again else "")
                evolve(None if again else rc, opts, generations=plan.generations)
                done += 1
                if after_run:
                    after_run()
    return {"done": done, "skipped": skipped}
