#!/usr/bin/env python3
"""Ablation of the standing pump's gain against the rigid-rider closed form (validate's standing_rigid).

Runs the standing_rigid scenario (rod, near-massless rope and seat, fast stiff leg muscles,
bang-bang from 10 deg) with one change at a time and prints, per case, the measured (1 - cos)
ratio per half cycle, the rigid-rider formula with that case's own measured COM radii and radii
of gyration, and the share of the formula's gain (ratio - 1) that the simulation reaches:

    python tools/standing_gain_ablation.py [--quick] [--only TEXT ...]

Cases: the physics rate (the explicit PD muscles, kp 20000 N m/rad, are integrated with the
physics step), a stand timed to straddle the bottom instead of starting there, faster muscles,
default muscles, a smaller squat (less segment rotation), a chain instead of the rod.
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path

from swingbullet.validation.humanoid_checks import ABLATION_CASES, rigid_gain

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:  # tools/toolargs.py, also when a test imports this file
    sys.path.insert(0, _HERE)
from toolargs import ToolParser, returns_code  # noqa: E402


@returns_code
def main(argv: list[str] | None = None) -> int:
    from swingbullet.cli import report_error
    from swingbullet.errors import UserError
    ap = ToolParser("standing_gain_ablation", __doc__)
    ap.add_argument("--quick", action="store_true", help="10 s episodes instead of 20 s")
    ap.add_argument("--only", nargs="*", default=[], metavar="TEXT",
                    help=f"run only the cases whose name contains one of these (cases: {'; '.join(ABLATION_CASES)})")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    cases = {n: c for n, c in ABLATION_CASES.items() if not args.only or any(o in n for o in args.only)}
    unmatched = [o for o in args.only if not any(o in n for n in ABLATION_CASES)]
    if not cases or unmatched:
        return report_error("standing_gain_ablation", UserError(
            f"--only: no case matches {', '.join(map(repr, unmatched or args.only))} (cases: "
            f"{'; '.join(ABLATION_CASES)})"))
    print(f"{'case':46s} {'measured':>9s} {'formula':>9s} {'gain share':>10s} {'cycles':>6s}")
    for name, (over, lead_s) in cases.items():
        r = rigid_gain(over, lead_s=lead_s, duration=10.0 if args.quick else 20.0)
        print(f"{name:46s} {r['measured']:9.4f} {r['reference']:9.4f} {r['gain_share']:10.3f} {r['cycles']:6d}",
              flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
