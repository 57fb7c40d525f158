"""``swingbullet compare PATH PATH ... --out DIR``: several genomes or runs side by side.

Replays each genome (its own model and evolution episode; --duration and
--theta0 apply to all) and prints one row per genome: fitness, size, amplitude
against the bang-bang rider, pump angle and phase, work and effort. Writes
compare.csv, compare.json, amplitude.png (amplitude against time, overlaid)
and fitness.png (fitness against generation from each run's stats.csv); with
--video FILE a clip of the riders side by side.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from ..errors import UserError
from ..outputs import COMPARE_FILES
from .inspect import add_trust_argument
from .video_args import add_video_arguments, clips_from_args

log = logging.getLogger(__name__)


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("compare", help="compare several evolved genomes or runs (table and overlaid plots)",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("paths", nargs="+", metavar="PATH", help="best.json files or run directories")
    p.add_argument("--duration", type=float, metavar="S", help="episode length for every genome, s "
                                                               "(default: each genome's evolution episode)")
    p.add_argument("--theta0", type=float, metavar="DEG", help="start angle for every genome, deg")
    p.add_argument("--out", required=True, metavar="DIR", help="directory for compare.csv/json and the plots")
    add_video_arguments(p, gif=False, what="the riders side by side (two per row)")
    p.add_argument("--overwrite", action="store_true", help="replace a comparison already in --out")
    add_trust_argument(p)
    p.set_defaults(func=run)




def run(args: argparse.Namespace) -> int:
    from ..outputs import check_results_dir, results_dir
    from ..rundir import write_atomic, write_json_atomic
    from ..inspection.comparison import compare, format_table, plot_comparison, rows_csv
    from ..inspection.source import load_genome

    if args.duration is not None and not args.duration > 0:
        raise UserError(f"--duration must be positive, got {args.duration}")
    out = Path(args.out)
    check_results_dir(out, args.overwrite, COMPARE_FILES)
    clips = clips_from_args(args)
    genomes = [load_genome(p, trust_pickle=args.trust_pickle) for p in args.paths]
    results = compare(genomes, args.duration, args.theta0, clips[0].fps if clips else None)
    rows = [r["row"] for r in results]
    with results_dir(out):
        write_atomic(out / "compare.csv", rows_csv(rows))
        write_json_atomic(out / "compare.json", {"rows": rows,
                                                 "genomes": {r["label"]: r["analysis"] for r in results}})
        plot_comparison(results, out)
    sys.stdout.write(format_table(rows))
    if clips:
        from ..video import render_clip
        clips[0].path.parent.mkdir(parents=True, exist_ok=True)
        render_clip(clips[0].path, [(r["frames"], r["label"]) for r in results], clips[0].fps, clips[0].size)
    log.info("wrote compare.csv, compare.json, amplitude.png, fitness.png to %s", out)
    return 0
