"""``swingbullet export PATH --format json``: a portable network file for code outside swingbullet.

The layout is neat-python's ``export_network_json`` (format_version 1.0); the
metadata's ``swingbullet`` block gives the input names, centre and scale and
the output names, so the network can drive a swing outside this project.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path

from ..errors import UserError
from .inspect import add_trust_argument

log = logging.getLogger(__name__)


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export", help="write an evolved network as a portable JSON file",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("path", metavar="PATH", help="best.json, a run directory, or (with --trust-pickle) a checkpoint")
    p.add_argument("--format", default="json", help="output format: json (neat-python's export layout)")
    p.add_argument("--out", metavar="FILE", help="file to write (default: print to stdout)")
    p.add_argument("--overwrite", action="store_true", help="replace --out if it exists")
    add_trust_argument(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..rundir import write_atomic
    from ..inspection.export import export_network
    from ..inspection.source import load_genome

    if args.out is not None:
        from ..rundir import check_file_writable
        check_file_writable(args.out, "--out", args.overwrite)
    from ..inspection.export import rl_refusal
    from ..inspection.source import rl_run_head
    head = rl_run_head(Path(args.path))
    if head is not None:  # refused before the rl extra is asked for: export never reads a policy
        raise UserError(rl_refusal(args.path, head.get("algo")))
    genome = load_genome(args.path, trust_pickle=args.trust_pickle)
    data = export_network(genome, args.format)
    text = json.dumps(data, indent=2, allow_nan=False) + "\n"  # strict JSON (best.json was validated finite)
    if args.out is None:
        sys.stdout.write(text)
        return 0
    out = Path(args.out)
    if out.is_dir():
        raise UserError(f"--out {out} is a directory: give a file name, e.g. {out / 'network.json'}")
    if not out.parent.is_dir():
        raise UserError(f"--out {out}: directory {out.parent} does not exist")
    write_atomic(out, text)
    log.info("wrote %s (%d nodes, %d connections)", out, len(data["nodes"]), len(data["connections"]))
    return 0
