"""``swingbullet reproduce --out DIR``: regenerate the README's tables and figures, with the README's numbers beside them.

Items: validation (the validation table), energy (the energy table: swing energy, balance and
drift of each held rider), controllers (the built-in controllers' amplitudes), evolution (the
default evolution run), ga_study (the README's reduced run of Table 4's grid from swingbullet sweep: population 20,
5 generations, 2 seeds; the full-size Table 4 is the sweep command under it), speed (the speed
table from tools/bench.py; a source checkout only) and models (every scipy model's figures).
Writes DIR/<item>/ and DIR/report.md. --quick shortens every run to seconds (CI uses it): it
shows that every item is produced, not the README's values.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from ..errors import UserError

log = logging.getLogger(__name__)


def add_parser(sub: argparse._SubParsersAction) -> None:
    from ..reproduce import ITEMS
    p = sub.add_parser("reproduce", help="regenerate the README's tables and figures into DIR/report.md",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--only", metavar="NAME[,NAME]", help=f"only these items: {', '.join(ITEMS)} (default all)")
    p.add_argument("--quick", action="store_true", help="shortened runs (seconds): checks that every item is produced")
    p.add_argument("--out", required=True, metavar="DIR", help="directory for the items and report.md")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..reproduce import ITEMS, reproduce
    only = None
    if args.only is not None:
        only = [s.strip() for s in args.only.split(",") if s.strip()]
        if not only:
            raise UserError(f"--only {args.only!r} names no item: choose from {', '.join(ITEMS)}")
        bad = [s for s in only if s not in ITEMS]
        if bad:
            raise UserError(f"--only {','.join(bad)}: unknown item; choose from {', '.join(ITEMS)}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out} is a file: give a directory")
    if out.is_dir():
        foreign = sorted(p.name for p in out.iterdir() if not p.name.startswith("report.md") and p.name not in ITEMS)
        if foreign:
            raise UserError(f"--out {out} holds files that are not reproduce's ({', '.join(foreign[:3])}"
                            f"{', ...' if len(foreign) > 3 else ''}): give a new directory or an earlier "
                            f"reproduce --out")
    reproduce(out, only, args.quick)
    log.info("wrote %s", out / "report.md")
    return 0
