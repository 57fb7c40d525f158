"""``swingbullet train``'s entry: the run's configuration checked against ``--out``, then the training loop.

:func:`prepare` gives the run's configuration: a new one (refused if ``--out`` holds another run or
another command's results) or, with ``--resume``, the run's own (of which ``--steps`` and ``--workers``
may change). :func:`train` holds the run directory's lock while :class:`.trainer.Trainer` runs
SB3 ``learn`` with swingbullet's callback (``learning.csv``, ``eval.csv``, ``best.zip``,
checkpoints, ``last.zip``, run.json); a new run that fails before it started, or diverges, leaves
nothing behind. ``--workers K``: K environments in K processes, part of the run (:mod:`.environments`).
"""

from __future__ import annotations

import shutil
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any, Callable

from ..errors import UserError
from .config import TrainConfig, check
from .rundir import RUN_FILES, is_rl_run, locked, read_run
from .trainer import Diverged, Trainer


def prepare(cfg: TrainConfig | None, out: Path, resume: bool, steps: int | None = None,
            workers: int | None = None) -> TrainConfig:
    """The run's configuration: a new one checked against ``out``, or the resumed run's own."""
    if resume:
        if not out.is_dir() or not is_rl_run(out):
            read_run(out)  # raises with the reason
        doc = read_run(out)
        saved = TrainConfig.from_dict(doc["config"])
        done = int(doc.get("steps_done") or 0)
        if steps is not None and steps < done:
            raise UserError(f"--steps {steps} is below the {done} steps {out} has already trained: give a total "
                            f"of at least {done}, or start a new run with another --out")
        cfg = replace(saved, steps=steps if steps is not None else saved.steps,
                      workers=workers if workers is not None else saved.workers)
        if cfg.workers != saved.workers:
            raise UserError(f"--workers {cfg.workers}: the run in {out} trains {saved.workers} environments; "
                            f"resume it with --workers {saved.workers}")
        return check(cfg)
    assert cfg is not None
    cfg = check(cfg)
    if out.exists() and any(out.iterdir()):
        from ..outputs import EPISODE_FILES, refuse_foreign
        refuse_foreign(out, EPISODE_FILES + ("sweep.csv", "pareto.csv", "report.md"), "another command's results")
        clash = [f for f in RUN_FILES + ("stats.csv", "best.json") if (out / f).exists()]
        if clash and not is_rl_run(out):
            raise UserError(f"{out} already holds files of another run ({clash[0]}): give another --out")
        if clash:
            raise UserError(f"{out} already holds a run ({clash[0]}): use --resume to continue it, or another --out")
    return cfg


def train(cfg: TrainConfig | None, out: Path, resume: bool = False, steps: int | None = None,
          workers: int | None = None, command: list[str] | None = None,
          progress: Callable[[int], None] | None = None) -> dict[str, Any]:
    """Train (or resume) in ``out``; returns a summary (best and last evaluation)."""
    cfg = prepare(cfg, out, resume, steps, workers)
    created = not out.exists()
    with locked(out):
        try:
            trainer = Trainer(cfg, out, command or ["swingbullet"] + sys.argv[1:], progress)
            return trainer.run(resume)
        except Diverged:
            if not resume:  # a new run that diverged has nothing worth resuming (it would diverge again)
                _remove_unstarted(out, created, RUN_FILES)
            raise
        except BaseException:
            if not resume and not (out / "run.json").exists():  # failed before it started: leave nothing
                _remove_unstarted(out, created)
            raise


def _remove_unstarted(out: Path, created: bool, names: tuple[str, ...] = ("learning.csv", "eval.csv")) -> None:
    """Remove what a new run wrote before it failed (``names``, files or directories), and ``out`` if created."""
    for name in names:
        path = out / name
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path, ignore_errors=True)
        else:
            path.unlink(missing_ok=True)
    if created:
        try:
            out.rmdir()
        except OSError:  # something else is in it: leave it
            pass


__all__ = ["train", "prepare"]
