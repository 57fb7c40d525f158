"""``swingbullet params``: list a rider's parameters with units and defaults."""

from __future__ import annotations

import argparse
import sys

from ..params import describe
from ..riders import model_help, rider_names


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("params", help="list a rider's parameters (dotted names, defaults, units)",
                       description="List every parameter of a model: its dotted name (for --param and "
                                   "TOML files), default, unit and meaning.")
    p.add_argument("--model", choices=rider_names(), required=True, help=model_help())
    p.add_argument("--toml", action="store_true", help="print the defaults as a TOML config file")
    p.set_defaults(func=run)


def _toml_value(v: object) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    return repr(v)


def run(args: argparse.Namespace) -> int:
    rows = describe(args.model)
    if args.toml:
        section = None
        for name, default, unit, doc in rows:
            s, key = name.split(".", 1)
            if s != section:
                sys.stdout.write(("\n" if section else "") + f"[{s}]\n")
                section = s
            sys.stdout.write(f"{key} = {_toml_value(default)}  # {unit}: {doc}\n")
        return 0
    width = max(len(r[0]) for r in rows)
    sys.stdout.write(f"{'parameter':<{width}}  {'default':>10}  {'unit':<10}  description\n")
    for name, default, unit, doc in rows:
        sys.stdout.write(f"{name:<{width}}  {str(default):>10}  {unit:<10}  {doc}\n")
    return 0
