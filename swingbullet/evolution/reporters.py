"""Reporters of the generation loop, in the style of neat-python's ``BaseReporter``.

A reporter is an object with no-op hooks; :class:`ReporterSet` calls every
reporter's hook in order. stats.csv / timing.csv, the plots, the best genome
and the checkpoint are reporters; a user adds one with ``evolve(...,
reporters=[MyReporter()])`` (they run after the default file reporters and
before the checkpoint). Hooks receive a :class:`RunState`, the loop's
view of the run (directory, rows, best so far, ...), and must not draw random
numbers (a run must not depend on which reporters are attached).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from .best_doc import BestDocument
from .genome_io import write_best
from .reporting import plot_fitness, plot_species, write_csv


@dataclass
class RunState:
    """What reporters see of a run."""
    out: Path
    title: str
    fitness: str = ""  # fitness preset name (the plots explain it)
    rows: list[dict[str, Any]] = field(default_factory=list)
    timing: list[dict[str, Any]] = field(default_factory=list)
    best: dict[str, Any] | None = None
    evaluations: int = 0


class BaseReporter:
    """No-op hooks; override the ones you need."""

    def start_run(self, state: RunState, first: int, last: int) -> None:
        """Before the first generation of this process (``first``..``last - 1`` will run)."""

    def start_generation(self, generation: int, n_tasks: int) -> None:
        """Before a generation's evaluations."""

    def new_best(self, state: RunState, best: dict[str, Any]) -> None:
        """The best genome so far improved (``best``: fitness, generation, key, doc, pickled)."""

    def end_generation(self, state: RunState, row: dict[str, Any]) -> None:
        """After a generation's row was added to ``state.rows`` (and timing to ``state.timing``)."""

    def end_run(self, state: RunState) -> None:
        """After the last generation."""


class ReporterSet:
    """Calls each reporter's hook in turn."""

    def __init__(self, reporters: list[BaseReporter] | None = None) -> None:
        self.reporters: list[BaseReporter] = list(reporters or [])

    def add(self, reporter: BaseReporter) -> None:
        self.reporters.append(reporter)

    def start_run(self, state: RunState, first: int, last: int) -> None:
        for r in self.reporters:
            r.start_run(state, first, last)

    def start_generation(self, generation: int, n_tasks: int) -> None:
        for r in self.reporters:
            r.start_generation(generation, n_tasks)

    def new_best(self, state: RunState, best: dict[str, Any]) -> None:
        for r in self.reporters:
            r.new_best(state, best)

    def end_generation(self, state: RunState, row: dict[str, Any]) -> None:
        for r in self.reporters:
            r.end_generation(state, row)

    def end_run(self, state: RunState) -> None:
        for r in self.reporters:
            r.end_run(state)


class StatsReporter(BaseReporter):
    """stats.csv (what the seed decides) and timing.csv (wall clock)."""

    def end_generation(self, state: RunState, row: dict[str, Any]) -> None:
        write_csv(state.out / "stats.csv", state.rows)
        write_csv(state.out / "timing.csv", state.timing)


class PlotReporter(BaseReporter):
    """fitness.png, and species.png when the rows carry species sizes (NEAT)."""

    def end_generation(self, state: RunState, row: dict[str, Any]) -> None:
        plot_fitness(state.out / "fitness.png", state.rows, state.title, state.fitness)
        if "species_sizes" in row:
            plot_species(state.out / "species.png", state.rows)


class BestGenomeReporter(BaseReporter):
    """best.json and best.pkl, whenever the best improves."""

    def new_best(self, state: RunState, best: dict[str, Any]) -> None:
        write_best(state.out, BestDocument.from_checkpoint(best["doc"], "the run's best genome"), best["pickled"])


class CheckpointReporter(BaseReporter):
    """The checkpoint of the next generation, its SHA-256 recorded in run.json, old ones pruned.

    Runs after every other reporter, so a checkpoint never describes files
    that were not written yet. ``make`` builds the :class:`.documents.Checkpoint`
    from the run state; ``run_doc`` is the run's :class:`.documents.RunDocument`.
    """

    def __init__(self, run_doc: Any, make: Callable[[RunState], Any]) -> None:
        self.run_doc = run_doc
        self.make = make

    def end_generation(self, state: RunState, row: dict[str, Any]) -> None:
        from ..rundir import write_json_atomic
        from . import checkpoint as ckpt
        name, digest = ckpt.save_checkpoint(state.out, self.make(state))
        self.run_doc.checkpoints[name] = digest
        write_json_atomic(state.out / "run.json", self.run_doc.to_dict())
        before = dict(self.run_doc.checkpoints)
        ckpt.prune(state.out, self.run_doc)
        if self.run_doc.checkpoints != before:
            write_json_atomic(state.out / "run.json", self.run_doc.to_dict())


def default_reporters() -> list[BaseReporter]:
    """The files every run writes before its checkpoint: best genome, stats, plots."""
    return [BestGenomeReporter(), StatsReporter(), PlotReporter()]


__all__ = ["BaseReporter", "BestGenomeReporter", "CheckpointReporter", "PlotReporter", "ReporterSet", "RunState", "StatsReporter",
           "default_reporters"]
