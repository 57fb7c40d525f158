"""``swingbullet validate [--json FILE] [--plots DIR] [--only NAME[,NAME]] [--quick] [--list]``.

Runs PyBullet scenarios against the closed forms and scipy models
(:mod:`swingbullet.validation`) and prints one row per compared number: name,
measured, reference, error, tolerance, pass. Exit code 0 only if every check
passes, 1 if any fails, 2 for bad input (unknown check name). ``--json`` writes
every row (atomically), ``--plots`` a PNG per check that has curves to draw,
overlaying PyBullet and the reference.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from ..errors import UserError
from ..outputs import write_json_atomic
from ..rundir import check_file_writable
from ..progress import progress_bar
from ..validation import CHECKS, Check, CheckResult, Plot, Row, run_checks, select

log = logging.getLogger(__name__)

_HEADER = ("check", "measured", "reference", "error", "tolerance", "unit", "pass")


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser("validate", help="hold the PyBullet world against analytic physics and scipy models",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--only", metavar="NAME[,NAME]", help="run only these checks (comma separated; see --list)")
    p.add_argument("--quick", action="store_true", help="shorter simulated times (as the test suite)")
    p.add_argument("--json", metavar="FILE", help="write every row as JSON (a new file, checked before the checks run)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing --json file")
    p.add_argument("--plots", metavar="DIR", help="write a PNG per check that draws one (PyBullet against its "
                   "reference) into DIR (created); table-only checks such as joint_stops write none")
    p.add_argument("--list", action="store_true", help="list the checks and exit")
    p.set_defaults(func=run)
    return p


def _fmt(x: float | None) -> str:
    if x is None:
        return "-"
    if x != x:  # nan
        return "nan"
    return f"{x:.6g}"


def format_table(rows: list[Row]) -> str:
    """Rows as an aligned text table (one line per row, header first)."""
    cells = [_HEADER] + [(r.name, _fmt(r.measured), _fmt(r.reference), f"{_fmt(r.error)} {r.error_kind}",
                          _fmt(r.tolerance), r.unit, ("PASS" if r.passed else "FAIL") if r.tolerance is not None
                          or not r.passed else "info") for r in rows]
    widths = [max(len(c[i]) for c in cells) for i in range(len(_HEADER))]
    right = {1, 2, 3, 4}
    lines = ["  ".join(c[i].rjust(widths[i]) if i in right else c[i].ljust(widths[i])
                       for i in range(len(_HEADER))).rstrip() for c in cells]
    return "\n".join(lines) + "\n"


def _plot(check: Check, plot: Plot, path: Path) -> None:
    from ..mpl import pyplot
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for c in plot.curves:
        style = dict(lw=1.2)
        if plot.markers:
            style.update(marker="x" if c.reference else "o", ls="--" if c.reference else "-")
        elif c.reference:
            style.update(ls="--", color="k")
        ax.plot(c.x, c.y, label=c.label, **style)
    ax.set_xlabel(plot.xlabel)
    ax.set_ylabel(plot.ylabel)
    ax.set_title(plot.title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def run(args: argparse.Namespace) -> int:
    if args.list:
        sys.stdout.write("".join(f"{c.name:<24} {c.summary}\n" for c in CHECKS.values()))
        return 0
    names = [n.strip() for n in args.only.split(",")] if args.only is not None else None
    if names is not None and (not names or "" in names):
        raise UserError(f"--only {args.only!r} has an empty check name: give names separated by commas, "
                        f"e.g. --only {','.join(list(CHECKS)[:2])} (see --list)")
    checks = select(list(dict.fromkeys(names)) if names is not None else None)  # a name given twice runs once
    plots = Path(args.plots) if args.plots else None
    if plots is not None:
        if plots.exists() and not plots.is_dir():
            raise UserError(f"--plots {plots} exists and is not a directory")
        from ..outputs import RESULT_FILES, RUN_MARKERS, refuse_foreign
        refuse_foreign(plots, RUN_MARKERS + tuple(f for fs in RESULT_FILES.values() for f in fs),
                       "another command's results", "--plots")
        plots.mkdir(parents=True, exist_ok=True)
    if args.json:
        check_file_writable(args.json, "--json", args.overwrite)

    with progress_bar(len(checks), "validate", unit="check") as bar:
        def done(check: Check, result: CheckResult) -> None:
            bar.update(1)
            if plots is not None:
                for k, plot in enumerate(result.plots):
                    suffix = "" if k == 0 else f"_{k}"
                    _plot(check, plot, plots / f"{check.name}{suffix}.png")
        results = run_checks(checks, args.quick, done)
    rows = [r for _, res in results for r in res.rows]
    sys.stdout.write(format_table(rows))
    failed = [r.name for r in rows if not r.passed]
    if args.json:
        write_json_atomic(args.json, {"quick": bool(args.quick), "passed": not failed,
                                      "rows": [r.as_dict() for r in rows]})
    n_info = sum(1 for r in rows if r.tolerance is None and r.passed)  # measured, no tolerance: nothing checked
    info = f"; {n_info} info rows (measured, not checked)" if n_info else ""
    if failed:
        log.error("%d of %d checked rows failed%s: %s", len(failed), len(rows) - n_info, info, ", ".join(failed))
        return 1
    log.info("all %d checked rows passed%s", len(rows) - n_info, info)
    return 0
