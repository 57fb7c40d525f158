"""``swingbullet simulate``: run one model with one controller, headless, and write its results."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path
from typing import Any

from ..controllers import NAMES as CONTROLLERS
from .._display import check_display
from ..errors import UserError
from ..outputs import check_results_dir, log_budget, results_dir, write_episode
from ..params import load_params, parse_override
from ..riders import RIDERS, get_rider, model_help, rider_names
from ..urdf_check import check_urdf
from .video_args import add_video_arguments, clips_from_args

log = logging.getLogger(__name__)


def _model_default(key: str) -> str:
    """The default of a dotted parameter across the models that have it, for --help ("30", or per model)."""
    vals = {}
    for m in rider_names():
        try:
            vals[m] = load_params(m).flat()[key]
        except (KeyError, AttributeError, UserError):
            continue
    if len(set(map(str, vals.values()))) == 1:
        return str(next(iter(vals.values())))
    return ", ".join(f"{v} {m}" for m, v in vals.items())


def add_world_arguments(p: argparse.ArgumentParser, model_required: bool = True, from_genome: bool = False) -> None:
    """Arguments shared by every command that builds a world (simulate, replay).

    ``from_genome``: the world's parameters default to a genome's evolution episode (replay), and
    --help says so instead of the model defaults.
    """
    def default(key: str, genome_text: str) -> str:
        return genome_text if from_genome else f"default {_model_default(key)}"
    p.add_argument("--model", choices=rider_names(), required=model_required,
                   help=model_help() + ("; default: the genome's rider" if from_genome else ""))
    p.add_argument("--swing", choices=("rod", "chain"), help="one rigid rod or a chain of rigid links "
                   f"({default('swing.kind', 'default: as evolved')}; standing/seated only)")
    p.add_argument("--links", type=int, metavar="N",
                   help=f"number of chain links ({default('swing.links', 'default: as evolved')})")
    p.add_argument("--duration", type=float, metavar="S",
                   help="simulated seconds (" + default("sim.duration", "default: the genome's evolution episode") + ")")
    p.add_argument("--theta0", type=float, metavar="DEG", help="initial swing angle in degrees "
                   f"({default('sim.theta0_deg', 'default: the start angle the genome was evolved from')})")
    p.add_argument("--config", metavar="FILE.toml", help="TOML file of parameters, one table per section")
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                   help="override a parameter by dotted name, e.g. swing.length=2.2 (repeatable; "
                        "`swingbullet params --model M` lists them)")
    p.add_argument("--urdf", metavar="FILE", help="load this URDF instead of the one built from the "
                   "parameters (it must have the model's link and joint names)")
    p.add_argument("--out", required=True, metavar="DIR", help="directory for the results")
    p.add_argument("--overwrite", action="store_true", help="replace the results already in --out")
    p.add_argument("--gui", action="store_true", help="open the PyBullet window instead of running headless (needs "
                   "a display; paced to real time; Escape closes it and ends the run without results)")


def params_from_args(args: argparse.Namespace, model: str | None = None, base: dict[str, Any] | None = None):
    """Parameters from --config, ``base`` overrides (replay: the genome's episode), then the shorthand
    flags and --param overrides (validated)."""
    model = model or args.model
    overrides: dict[str, Any] = dict(base or {})
    if args.swing is not None or args.links is not None:
        if "swing" not in get_rider(model).sections:
            on_swing = [n for n, r in RIDERS.items() if "swing" in r.sections]
            raise UserError(f"--swing and --links apply to the riders on a swing ({', '.join(on_swing)}); the "
                            f"{model} model has no swing.* parameters")
        if args.links is not None and args.swing == "rod":
            raise UserError(f"--links {args.links} needs a chain: drop --swing rod or use --swing chain")
        if args.swing is not None:
            overrides["swing.kind"] = args.swing
        if args.links is not None:  # links imply a chain (the standing rider's default swing is a rod)
            overrides["swing.kind"] = "chain"
            overrides["swing.links"] = str(args.links)
    if args.duration is not None:
        overrides["sim.duration"] = str(args.duration)
    if args.theta0 is not None:
        overrides["sim.theta0_deg"] = str(args.theta0)
    for text in args.param:
        key, value = parse_override(text)
        overrides[key] = value
    return load_params(model, args.config, overrides)


def stopped_by_user(rec, out: Path) -> bool:
    """Log and say so when the user stopped the run (q in the GUI): the results are kept, marked incomplete."""
    if not rec.status.startswith("stopped"):
        return False
    log.info("%s: the results up to then are in %s, marked incomplete", rec.status, out)
    return True


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("simulate", help="run a rider with a controller and write trajectory, summary, plots",
                       description="Run one swing model with one controller in PyBullet (headless DIRECT "
                                   "mode unless --gui) and write trajectory.csv, summary.json, angle.png, "
                                   "energy.png to DIR, and with --video a video of the run (MP4 or GIF).")
    add_world_arguments(p)
    add_video_arguments(p)
    p.add_argument("--controller", choices=CONTROLLERS, default="heuristic",
                   help="none: hold the start posture; heuristic: the report's makeDecision (standing) or "
                        "lean-and-kick (seated); bangbang: stand while rising, squat while falling; "
                        "keyboard: arrow keys, q stops and saves (needs --gui). Default: heuristic")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from .. import api
    from ..inspection.phase import pump_events
    from ..pump_metrics import channels_from_meta

    params = params_from_args(args)
    check_urdf(args.urdf, params)
    out = Path(args.out)
    check_results_dir(out, args.overwrite, command="simulate")
    if args.gui:
        check_display()
    clips = clips_from_args(args, out)
    with results_dir(out, lock=True):  # one process at a time writes into out ("in use" for a second)
        check_results_dir(out, args.overwrite, command="simulate")  # again, under the lock: a run that ended meanwhile keeps its files
        rec = api.simulate(params.model, args.controller, params=params, gui=args.gui, urdf=args.urdf,
                           progress=True, clips=clips)
        summ = write_episode(rec, out, {"controller": args.controller}, pump_events(rec, channels_from_meta(rec.meta)))
    log.info("%s / %s: max amplitude %.2f deg over %.1f s, %d half cycles, energy %.1f -> %.1f J",
             params.model, args.controller, summ["max_amplitude_deg"], summ["duration_s"],
             len(summ["peaks_deg"]), summ["initial_energy_J"], summ["final_energy_J"])
    log_budget(summ)
    if stopped_by_user(rec, out):
        return 0
    if not rec.ok:
        log.error("simulation stopped early (%s); results up to then are in %s, marked incomplete",
                  rec.status, out)
        return 1
    return 0
