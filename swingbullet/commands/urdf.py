"""``swingbullet urdf``: write the URDF of a model for the given parameters."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..params import load_params, parse_overrides
from ..riders import get_rider, model_help, rider_names
from ..rundir import check_file_writable, write_atomic


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("urdf", help="write a rider's URDF file (open it in any URDF viewer)",
                       description="Write the URDF that `simulate` would load for these parameters. "
                                   "The files in urdf/ are these with default parameters.")
    p.add_argument("--model", choices=rider_names(), required=True, help=model_help())
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--config", metavar="FILE.toml")
    p.add_argument("--out", required=True, metavar="FILE.urdf")
    p.add_argument("--overwrite", action="store_true", help="replace --out if it exists")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    overrides = parse_overrides(args.param)
    out = Path(args.out)
    check_file_writable(out, "--out", args.overwrite)
    geometry = get_rider(args.model).build(load_params(args.model, args.config, overrides))
    created = [p for p in reversed(out.parents) if not p.exists()]
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        write_atomic(out, geometry.urdf)
    except BaseException:
        for d in reversed(created):
            d.rmdir()
        raise
    return 0
