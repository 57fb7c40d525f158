"""The Python API: functions that return objects, for notebooks and scripts.

>>> import swingbullet as sb
>>> rec = sb.simulate(model="standing", controller="heuristic", duration=20)
>>> rec.summary()["max_amplitude_deg"]
>>> df = rec.to_dataframe()          # pandas, if installed; rec.columns() is a dict of numpy arrays
>>> fig = rec.plot()                 # matplotlib figure: swing angle, posture, energy budget
>>> run = sb.evolve(out="runs/first", generations=5, population=20, workers=1)
>>> run = sb.load_run("runs/first"); ctrl = run.best_controller()
>>> rec = sb.replay(run, duration=30)

The command line is a thin layer over these: ``swingbullet simulate`` calls :func:`simulate`,
``replay`` :func:`replay` (with ``analyse=True``), ``evolve`` :func:`evolve`, and then writes the
files; so a notebook gets the numbers the files hold. Errors are
:class:`swingbullet.errors.UserError` with the same one-line messages, in the API's words where the
command line's name an option (``resume=True``, not ``--resume``).
"""

from __future__ import annotations

import logging
import math
from contextlib import nullcontext
from pathlib import Path
from typing import Any, Mapping, Sequence

from .errors import UserError
from .recording import Recording
from .runs import Run, evolve, load_run  # noqa: F401  (the API's evolution half)

log = logging.getLogger(__name__)


def _overrides(params: Mapping[str, Any] | None) -> dict[str, str]:
    """{"swing.length": 2.2} -> {"swing.length": "2.2"} (values as the command line would give them)."""
    if params is not None and not isinstance(params, Mapping):
        raise UserError(f"params must be a mapping of dotted names to values (e.g. {{'swing.length': 2.2}}) "
                        f"or a swingbullet.params.Params, not {type(params).__name__}")
    from .params import override_text
    return {str(k): override_text(v) for k, v in (params or {}).items()}


def _world_params(model: str, config, params, duration: float | None, theta0: float | None,
                  base: Mapping[str, str] | None = None):
    """A Params given as is, or the model's parameters from ``config``, ``base`` then ``params`` overrides."""
    from .params import Params, load_params
    if isinstance(params, Params):
        if duration is not None or theta0 is not None or config is not None:
            raise UserError("give duration, theta0 and config as parameters of the Params object, not beside it")
        return params
    over = dict(base or {})
    over.update(_overrides(params))
    if duration is not None:
        over["sim.duration"] = str(duration)
    if theta0 is not None:
        over["sim.theta0_deg"] = str(theta0)
    return load_params(model, config, over)


def _clips(video: str | Path | None, clips: Sequence[Any] | None) -> list:
    """The clips to write: ``clips`` (swingbullet.video.Clip, checked by the caller) or one from ``video``."""
    from .video import Clip, check_video_path
    from .rundir import check_file_writable
    out = list(clips or [])
    if video is not None:
        path, fps = check_video_path(video)
        # as the command line's --video, up front, in the API's words (video='DIR/x.gif'), except that a
        # plain file already there is replaced (as with --overwrite); a link or another command's file is not
        check_file_writable(path, "--video", overwrite=True, api="video")
        out.append(Clip(path, fps))
    return out


def _episode(world, controller, duration: float, title: str, clips: Sequence[Any], progress: bool,
             gui: bool, keyboard: bool = False, desc: str = "simulate") -> tuple[Recording, dict]:
    """The one way simulate and replay (API and command line) run an episode in an open world, from its
    current state: the window set up (``gui``), frames kept for ``clips``, a progress bar (``progress``), a
    GUI run paced to real time. Returns the Recording and the frame logs (to draw after the world closes)."""
    from .episode import check_episode_size, run_episode
    from .gui import real_time_pacer, setup_window, window_close_is_an_error
    from .progress import progress_bar
    from .video import frame_logs, hook_all
    if gui:
        setup_window(world, title, keyboard)
    logs = frame_logs(world, clips)
    frames = hook_all(logs)
    pace = real_time_pacer(world) if gui else None
    steps = check_episode_size(world, duration)
    bar_cm = progress_bar(steps, desc, unit="step") if progress else nullcontext(None)
    with bar_cm as bar, window_close_is_an_error(world, gui):
        hooks = [h for h in (bar.update if bar is not None else None, frames,
                             (lambda n: pace()) if pace is not None else None) if h is not None]

        def hook(n: int) -> None:
            for h in hooks:
                h(n)
        rec = run_episode(world, controller, duration, progress=hook if hooks else None)
    _say_step(rec)
    return rec, logs


def _say_step(rec: Recording) -> None:
    """Log one warning line when the run's physics step looks too coarse for its motion (swingbullet.step_checks:
    the rate below the rider's default, or the energy residual large): no silent drift, API or command line."""
    from .energy_budget import energy_budget
    from .step_checks import step_warning
    said = step_warning(rec.meta, energy_budget(rec).as_dict())
    if said:
        log.warning("%s", said)


def simulate(model: str = "pendulum", controller: str = "heuristic", duration: float | None = None,
             params: Mapping[str, Any] | Any = None, theta0: float | None = None, config: str | Path | None = None,
             video: str | Path | None = None, *, gui: bool = False, urdf: str | Path | None = None,
             progress: bool = False, clips: Sequence[Any] | None = None) -> Recording:
    """Run one model with one built-in controller; returns the :class:`Recording` (what ``swingbullet simulate`` runs).

    model: pendulum, standing or seated. controller: none, heuristic, bangbang (keyboard: with gui).
    duration: s (default the model's sim.duration). params: dotted overrides, e.g. {"swing.length": 2.2},
    or a ready swingbullet.params.Params. theta0: start angle, deg. config: a TOML file of parameters.
    video: also write FILE.mp4 or FILE.gif of the run (see swingbullet.video; a plain file there is replaced,
    a symbolic link or another command's result file refused). gui: run in PyBullet's
    window (needs a display). urdf: a URDF to load instead of the one built from the parameters.
    progress: a progress bar on stderr. clips: swingbullet.video.Clip list (the command line's).
    """
    from .api_inputs import check_arguments
    from .controllers import make_controller
    from .world import SwingWorld
    from .urdf_check import check_urdf
    check_arguments(model=model, controller=controller, duration=duration, theta0=theta0, config=config,
                    video=video, gui=gui, urdf=urdf, progress=progress)
    p = _world_params(model, config, params, duration, theta0)
    check_urdf(urdf, p)
    if controller == "keyboard" and not gui:
        raise UserError("the keyboard controller needs the GUI window: add --gui",
                        api="the keyboard controller needs the GUI window: pass gui=True")
    todo = _clips(video, clips)
    if gui:
        from ._display import API_NO_DISPLAY_FIX, check_display
        check_display(api_what="gui=True", api_fix=API_NO_DISPLAY_FIX)
    title = f"{p.model} / {controller}"
    with SwingWorld(p, gui=gui, urdf_path=urdf) as world:
        ctrl = make_controller(controller, world, gui=gui)
        world.reset(math.radians(p.sim.theta0_deg))
        rec, logs = _episode(world, ctrl, p.sim.duration, title, todo, progress, gui,
                             keyboard=controller == "keyboard", desc=f"simulate {p.model}")
    rec.meta["controller"] = controller
    _write_clips(todo, logs, title)
    return rec


def _write_clips(clips, logs, title: str) -> None:
    if clips:
        from .video import write_clips
        write_clips(clips, logs, title)


def replay(run: Run | str | Path | Any, duration: float | None = None, theta0: float | None = None,
           params: Mapping[str, Any] | Any = None, video: str | Path | None = None, *, gui: bool = False,
           urdf: str | Path | None = None, progress: bool = False, clips: Sequence[Any] | None = None,
           analyse: bool = False):
    """Run an evolved genome (a :class:`Run`, a run directory, a best.json or a loaded Genome) in its world.

    Defaults are the genome's evolution episode (duration, start angle, parameters); the
    arguments override them (params: dotted overrides, or a ready Params). Returns the
    :class:`Recording` (controller "genome"); with ``analyse`` the
    swingbullet.inspection.replay.Replay that ``swingbullet replay`` writes (the genome's episode, the
    reference rider's from the same start in the same world, pump events and the action map).
    gui, urdf, progress, clips: as for :func:`simulate`.
    """
    from .api_inputs import check_arguments
    from .inspection import replay as rp
    from .inspection.source import Genome, load_genome
    from .world import SwingWorld
    check_arguments(run=None if isinstance(run, (Run, Genome)) else run, duration=duration, theta0=theta0,
                    video=video, gui=gui, urdf=urdf, progress=progress, analyse=analyse)
    genome = run if isinstance(run, Genome) else load_genome(run.path if isinstance(run, Run) else run)
    p = _world_params(genome.doc["model"], None, params, duration, theta0, base=rp.genome_overrides(genome))
    from .urdf_check import check_urdf
    check_urdf(urdf, p)
    todo = _clips(video, clips)
    if gui:
        from ._display import API_NO_DISPLAY_FIX, check_display
        check_display(api_what="gui=True", api_fix=API_NO_DISPLAY_FIX)
    with SwingWorld(p, gui=gui, urdf_path=urdf) as world:
        rp.check_fits(genome, world)
        ctrl = rp.controller_for(genome, world)
        world.reset(math.radians(p.sim.theta0_deg))
        rec, logs = _episode(world, ctrl, p.sim.duration, genome.label, todo, progress, gui,
                             desc=f"replay {genome.label}")
        rec.meta["controller"] = "genome"
        result = rp.complete(genome, world, p, rec, ctrl) if analyse else rec
    _write_clips(todo, logs, genome.label)
    return result


def _pandas():
    try:
        import pandas
    except ImportError:
        raise ImportError("to_dataframe() needs pandas: pip install pandas (or use .columns(), a dict of numpy "
                          "arrays)") from None
    return pandas
