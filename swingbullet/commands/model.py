"""``swingbullet model NAME --out DIR [--param KEY=VALUE ...]``: run one scipy model.

Writes ``trajectory.csv`` (units in the header), ``summary.json`` (parameters,
event times, peak amplitude, energy) and the report's plots as PNGs into DIR.
``swingbullet model --list`` lists the models with their parameters and units.
Every input is checked before anything is written.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

import numpy as np

from ..errors import UserError
from ..theory import MODELS, build_params, describe_params
from ..outputs import MODEL_FILES, check_results_dir, results_dir
from ..params import parse_overrides
from ..rundir import write_json_atomic, write_with

log = logging.getLogger(__name__)


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser("model", help="run one scipy model of the report's modelling section and plot it",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("name", nargs="?", help="model name (see --list)")
    p.add_argument("--list", action="store_true", help="list the models and their parameters")
    p.add_argument("--out", metavar="DIR", help="output directory (created)")
    p.add_argument("--overwrite", action="store_true", help="replace the results already in --out")
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                   help="override a model parameter (repeatable), e.g. --param delta=0.01")
    p.set_defaults(func=run)
    return p


def list_models() -> str:
    """The text of ``--list``: every model, then one line per parameter with default and unit."""
    lines = []
    for spec in MODELS.values():
        lines.append(f"{spec.name}: {spec.summary}")
        for name, default, unit, doc in describe_params(spec.params):
            lines.append(f"    {name}={default!r:<10} [{unit}] {doc}")
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    if args.list:
        sys.stdout.write(list_models())
        return 0
    if not args.name:
        raise UserError("give a model NAME or --list (e.g. swingbullet model pendulum_square --out runs/sq)")
    spec = MODELS.get(args.name)
    if spec is None:
        raise UserError(f"unknown model {args.name!r}: choose one of {', '.join(MODELS)}")
    if not args.out:
        raise UserError("--out DIR is required: the directory for trajectory.csv and the plots")
    out = Path(args.out)
    check_results_dir(out, args.overwrite, MODEL_FILES)
    overrides = parse_overrides(args.param)
    params = build_params(spec.params, overrides)
    log.debug("running %s", spec.name)
    try:
        traj = spec.run(params)
    except (ValueError, RuntimeError) as exc:
        raise UserError(f"model {spec.name} failed: {exc}") from None
    with results_dir(out):
        write_with(out / "trajectory.csv", traj.write_csv)
        write_json_atomic(out / "summary.json", _summary(traj))
        pngs = spec.plot(traj, out)
    log.info("wrote %s, summary.json and %s", out / "trajectory.csv", ", ".join(p.name for p in pngs))
    return 0


def _summary(traj) -> dict:
    return {
        "model": traj.model,
        "parameters": traj.params,
        "duration_s": float(traj.t[-1]),
        "max_amplitude_deg": float(np.degrees(np.max(np.abs(traj.theta)))),
        "initial_energy_J": float(traj.energy[0]),
        "final_energy_J": float(traj.energy[-1]),
        "max_energy_J": float(np.max(traj.energy)),
        "events_s": {k: [round(float(x), 6) for x in v] for k, v in traj.events.items()},
    }
