"""The Python API: functions that return objects, for notebooks and scripts.

>>> import swingbullet as sb
>>> rec = sb.simulate(model="standing", controller="heuristic", duration=20)
>>> rec.summary()["max_amplitude_deg"]
>>> df = rec.to_dataframe()          # pandas, if installed; rec.columns() is a dict of numpy arrays
>>> fig = rec.plot()                 # matplotlib figure: swing angle, posture, energy budget
>>> run = sb.evolve(out="runs/first", generations=5, population=20, workers=1)
>>> run = sb.load_run("runs/first"); ctrl = run.best_controller()
>>> rec = sb.replay(run, duration=30)

Everything here is what the command line uses underneath (episode.run_episode,
evolution.runner.evolve, inspection.source.load_genome); errors are
:class:`swingbullet.errors.UserError` with the same one-line messages.
"""

from __future__ import annotations

import csv
import json
import math
import re
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from .errors import UserError
from .recording import Recording


def _overrides(params: Mapping[str, Any] | None) -> dict[str, str]:
    """{"swing.length": 2.2} -> {"swing.length": "2.2"} (values as the command line would give them)."""
    out = {}
    for k, v in (params or {}).items():
        out[str(k)] = str(v).lower() if isinstance(v, bool) else str(v)
    return out


def simulate(model: str = "pendulum", controller: str = "heuristic", duration: float | None = None,
             params: Mapping[str, Any] | None = None, theta0: float | None = None, config: str | Path | None = None,
             video: str | Path | None = None) -> Recording:
    """Run one model with one built-in controller, headless; returns the :class:`Recording`.

    model: pendulum, standing or seated. controller: none, heuristic or bangbang. duration: s
    (default the model's sim.duration). params: dotted overrides, e.g. {"swing.length": 2.2}.
    theta0: start angle, deg. config: a TOML file of parameters. video: also write FILE.mp4 or
    FILE.gif of the run (see swingbullet.video).
    """
    from .controllers import make_controller
    from .episode import run_episode
    from .params import load_params
    from .world import SwingWorld
    over = _overrides(params)
    if duration is not None:
        over["sim.duration"] = str(duration)
    if theta0 is not None:
        over["sim.theta0_deg"] = str(theta0)
    p = load_params(model, config, over)
    if controller == "keyboard":
        raise UserError("the keyboard controller needs the GUI: use `swingbullet simulate --gui`")
    clip = _check_clip(video)
    with SwingWorld(p) as world:
        ctrl = make_controller(controller, world)
        world.reset(math.radians(p.sim.theta0_deg))
        frames = _frames(world, clip)
        rec = run_episode(world, ctrl, p.sim.duration, progress=frames)
    rec.meta["controller"] = controller
    _write_clip(clip, frames, world, f"{model} / {controller}")
    return rec


def _check_clip(video: str | Path | None) -> tuple[Path, float] | None:
    if video is None:
        return None
    from .video import check_video_path
    return check_video_path(video)


def _frames(world: Any, clip: tuple[Path, float] | None):
    if clip is None:
        return None
    from .render import FrameLog
    return FrameLog(world, clip[1])


def _write_clip(clip, frames, world, title: str) -> None:
    if clip is None:
        return
    from .video import render_clip
    render_clip(clip[0], [(frames, title)], clip[1])


@dataclass
class Run:
    """An evolution run directory (``swingbullet evolve --out DIR``) as objects.

    Attributes: path; run (run.json); best (best.json); stats (stats.csv rows, numbers as floats).
    """
    path: Path
    run: dict[str, Any]
    best: dict[str, Any]
    stats: list[dict[str, Any]] = field(default_factory=list)

    @property
    def model(self) -> str:
        return self.best["model"]

    @property
    def best_fitness(self) -> float:
        return float(self.best["fitness"]["total"])

    def best_controller(self):
        """The best genome as a controller (``act(observation) -> action``) for a world of its model."""
        from .evolution.genome_io import controller_from_best
        return controller_from_best(self.best)

    def stats_dataframe(self):
        """stats.csv as a pandas DataFrame (needs pandas)."""
        return _pandas().DataFrame(self.stats)

    def plot(self):
        """Best, median and percentile bands of fitness per generation (a matplotlib Figure)."""
        from .evolution.reporting import fitness_figure
        return fitness_figure(self.stats, self.path.name, self.best.get("fitness", {}).get("preset"))

    def __repr__(self) -> str:
        return (f"Run({str(self.path)!r}, {self.best.get('algo')} {self.model}, {len(self.stats)} generations, "
                f"best fitness {self.best_fitness:.6g})")


def _number(v: str) -> Any:
    try:
        return int(v)
    except ValueError:
        try:
            return float(v)
        except ValueError:
            return v


def load_run(path: str | Path) -> Run:
    """The run in directory ``path`` (best.json, run.json, stats.csv); UserError if it is not one."""
    from .inspection.source import load_genome
    path = Path(path)
    genome = load_genome(path)
    if genome.run_dir is None or not (path / "run.json").is_file():
        raise UserError(f"{path} is not a run directory of `swingbullet evolve` (no run.json / stats.csv)")
    run = json.loads((path / "run.json").read_text())
    with open(path / "stats.csv", newline="") as fh:
        stats = [{k: _number(v) for k, v in row.items()} for row in csv.DictReader(fh)]
    return Run(path, run, genome.doc, stats)


def evolve(out: str | Path, model: str = "pendulum", algo: str = "neat", config: str | Path | None = None,
           generations: int | None = None, population: int | None = None, episode: float | None = None,
           fitness: str | None = None, seed: int = 1, workers: int | None = 1,
           params: Mapping[str, Any] | None = None, network: str | None = None, resume: bool = False) -> Run:
    """Evolve a controller into the new directory ``out`` (as ``swingbullet evolve``); returns its :class:`Run`.

    config: an INI file (default neat_configs/<algo>_<model>.ini). population: genomes per
    generation (replaces the config's pop_size / population_size). episode: s per genome.
    fitness: a preset (eq70, eq71, eq73, eq74, effort). workers: processes (1 = serial, None = all cores).
    """
    from .evolution.run_config import default_config_path, load_run_config
    from .evolution.runner import Callbacks, RunOptions, evolve as run_evolution
    path = Path(config) if config is not None else default_config_path(algo, model, network or "feedforward")
    rc = None
    if not resume:
        if population is not None:
            if population < 2:
                raise UserError(f"population must be at least 2, got {population}")
            text = Path(path).read_text() if Path(path).is_file() else None
            if text is None:
                raise UserError(f"config {path} not found")
            text = re.sub(r"(?m)^(pop_size|population_size)\s*=.*$", rf"\1 = {population}", text)
            with tempfile.TemporaryDirectory() as tmp:
                tmp_cfg = Path(tmp) / Path(path).name
                tmp_cfg.write_text(text)
                rc = load_run_config(tmp_cfg)
        else:
            rc = load_run_config(path)
        over = dict(rc.param_overrides)
        over.update(_overrides(params))
        rc = rc.with_overrides(fitness=fitness, episode_s=episode, network=network, param_overrides=over)
    opts = RunOptions(out=Path(out), seed=seed, workers=workers, resume=resume,
                      command=["swingbullet.evolve", f"out={out}", f"model={model}", f"algo={algo}"])
    run_evolution(rc, opts, Callbacks(), generations=generations)
    return load_run(out)


def replay(run: Run | str | Path, duration: float | None = None, theta0: float | None = None,
           params: Mapping[str, Any] | None = None, video: str | Path | None = None) -> Recording:
    """Run an evolved genome (a :class:`Run`, a run directory or a best.json) in its world.

    Defaults are the genome's evolution episode (duration, start angle, parameters); the
    arguments override them. Returns the :class:`Recording` (controller "genome").
    """
    from .episode import run_episode
    from .evolution.genome_io import controller_from_best
    from .inspection.replay import check_fits, genome_overrides
    from .inspection.source import load_genome
    from .params import load_params
    from .world import SwingWorld
    genome = load_genome(run.path if isinstance(run, Run) else run)
    over = genome_overrides(genome)
    over.update(_overrides(params))
    if duration is not None:
        over["sim.duration"] = str(duration)
    if theta0 is not None:
        over["sim.theta0_deg"] = str(theta0)
    p = load_params(genome.doc["model"], overrides=over)
    clip = _check_clip(video)
    with SwingWorld(p) as world:
        check_fits(genome, world)
        ctrl = controller_from_best(genome.doc)
        world.reset(math.radians(p.sim.theta0_deg))
        frames = _frames(world, clip)
        rec = run_episode(world, ctrl, p.sim.duration, progress=frames)
    rec.meta["controller"] = "genome"
    _write_clip(clip, frames, world, genome.label)
    return rec


def _pandas():
    try:
        import pandas
    except ImportError:
        raise ImportError("to_dataframe() needs pandas: pip install pandas (or use .columns(), a dict of numpy "
                          "arrays)") from None
    return pandas
