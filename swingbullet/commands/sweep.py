"""``swingbullet sweep``: a grid of config overrides x seeds, each an ordinary evolve run; the report's Table 4.

Example (the report's Table 3 permutations, section 3.7.1)::

    swingbullet sweep --algo ga --model pendulum --grid GA.random_enabled=true,false \\
        --grid GA.elitist_enabled=true,false --grid GA.crossover_method=uniform,average \\
        --seeds 9 --generations 30 --out runs/table4

Every cell-seed pair is a run directory DIR/runs/<cell>/seed-<n> that inspect,
replay and compare read. DIR/sweep.csv has the best genome of every generation
of every run, DIR/table.md the final generation as the report's Table 4 (mean +-
sd/sqrt(n)), DIR/sweep.png the report's Figure 40. --resume skips finished runs
and resumes a killed one from its checkpoint. Keys are SECTION.key of the
config file (GA.crossover_method, NEAT.pop_size, swingbullet.episode, ...),
checked, with every cell's config, before anything runs.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
from pathlib import Path

from ..errors import UserError
from . import int_at_least
from ..evolution.run_config import ALGOS, default_config_path
from ..riders import model_help, rider_names
from ..workers import check_workers

log = logging.getLogger(__name__)

MAX_RUNS = 10_000  # run directories in one sweep (cells x seeds)


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("sweep", help="grid of GA / NEAT settings x seeds: Table 4 and Figure 40",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--algo", choices=ALGOS, help="ga or neat (default: the algorithm of --config, else ga)")
    p.add_argument("--model", choices=rider_names(), help=model_help("the rider (default pendulum, or the model of --config)"))
    p.add_argument("--config", type=Path, help="base INI file (default neat_configs/<algo>_<model>.ini; a shipped "
                   "config's name, e.g. ga_pendulum.ini, works from any directory)")
    p.add_argument("--grid", action="append", default=[], metavar="SECTION.key=V1,V2",
                   help="values to cross (repeatable): every combination is a cell")
    p.add_argument("--set", action="append", default=[], metavar="SECTION.key=VALUE",
                   help="override for every cell (repeatable), e.g. GA.population_size=100")
    p.add_argument("--seeds", type=int, default=9, help="seeds per cell (default 9, as the report)")
    p.add_argument("--seed-start", type=int_at_least(0), default=1, help="first seed (default 1): seeds start..start+N-1")
    p.add_argument("--generations", type=int, help="generations per run (default: the config's)")
    par = p.add_mutually_exclusive_group()
    par.add_argument("--workers", type=int, help="local worker processes per run (default: all cores; 1 = serial)")
    par.add_argument("--cluster", metavar="ADDRESS", help="Dask scheduler tcp://host:8786, or local:K")
    p.add_argument("--out", type=Path, required=True, help="sweep directory (sweep.json, runs/, table.md)")
    p.add_argument("--resume", action="store_true", help="finish the sweep in --out (finished runs are skipped)")
    p.set_defaults(func=run)


def _plan(args: argparse.Namespace):
    from ..evolution.run_config import load_run_config, resolve_config_path
    from ..sweep.grid import build
    from ..sweep.run import SweepPlan
    if args.seeds < 1:
        raise UserError(f"--seeds must be at least 1, got {args.seeds}")
    if args.seeds > MAX_RUNS:
        raise UserError(f"--seeds {args.seeds} is more than a sweep's {MAX_RUNS} runs: give fewer seeds")
    check_workers(args.workers)
    base = resolve_config_path(args.config) if args.config else default_config_path(args.algo or "ga",
                                                                                     args.model or "pendulum")
    rc0 = load_run_config(base)
    for name in ("algo", "model"):
        given = getattr(args, name)
        if given is not None and given != getattr(rc0, name):
            raise UserError(f"--{name} {given} does not match {base} ({name} = {getattr(rc0, name)})")
    grid, fixed, cells = build(Path(base), args.grid, args.set)
    if len(cells) * args.seeds > MAX_RUNS:
        raise UserError(f"sweep: {len(cells)} cells x {args.seeds} seeds is {len(cells) * args.seeds} runs, more than "
                        f"{MAX_RUNS}: give fewer seeds or grid values")
    set_gens = next((v for k, v in fixed if k == "swingbullet.generations"), None)
    if set_gens is not None and args.generations is not None and args.generations != cells[0][2].generations:
        raise UserError(f"sweep: --set swingbullet.generations={set_gens} and --generations {args.generations} "
                        f"disagree: give the budget once (--generations N)")
    gens = args.generations if args.generations is not None else cells[0][2].generations
    if gens < 1:
        raise UserError(f"--generations must be at least 1, got {gens}")
    cells = [(c, t, rc.with_overrides(generations=gens)) for c, t, rc in cells]
    return SweepPlan(out=args.out, algo=rc0.algo, model=rc0.model, config_file=str(base),
                     config_text=Path(base).read_text(), grid=grid, fixed=fixed,
                     seeds=list(range(args.seed_start, args.seed_start + args.seeds)), generations=gens,
                     cells=cells, command=["swingbullet"] + sys.argv[1:])


class _Cluster:
    """``--cluster``: checked before anything runs; ``local:K`` starts one local cluster for the whole sweep."""

    def __init__(self, address: str | None) -> None:
        self.address = address
        self._cluster = None
        if not address:
            return
        from ..evolution.evaluate import check_cluster_address, require_dask, start_local_cluster
        check_cluster_address(address)  # `bogus` is not an address, Dask or not
        require_dask()
        self._cluster = start_local_cluster(address)
        if self._cluster is not None:
            self.address = self._cluster.scheduler_address
        from distributed import Client
        try:
            Client(self.address, timeout=5.0).close()
        except (OSError, TimeoutError) as exc:
            self.close()
            raise UserError(f"cannot reach the Dask scheduler at {address} ({exc}): start it with "
                            f"`dask scheduler` or use --cluster local:K") from None

    def close(self) -> None:
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None


def _runs(n: int) -> str:
    return f"{n} run" + ("" if n == 1 else "s")


def run(args: argparse.Namespace) -> int:
    from ..sweep.run import check_out, run_sweep
    from ..sweep.summary import write_summary
    plan = _plan(args)
    check_out(plan, args.resume)
    cluster = _Cluster(args.cluster)
    preset = plan.cells[0][2].fitness
    reach: dict = {}  # finished runs' length changes to 90 deg, each replayed once
    try:
        counts = run_sweep(plan, args.workers, cluster.address, args.resume,
                           after_run=lambda: write_summary(plan, preset, reach), progress=True)
    finally:
        cluster.close()
    summary = write_summary(plan, preset, reach)
    log.info("sweep: %s run, %d already finished; %s", _runs(counts["done"]), counts["skipped"],
             f"table {plan.out / 'table.md'}")
    from ..sweep.run import cost_summary
    cost = cost_summary(plan.out / "cost.csv")
    if cost["runs"]:
        cores = os.cpu_count() or 1
        share = (f" ({cost['cpu_s'] / cores:.0f} CPU s per core of this machine's {cores})"
                 if (args.workers or cores) > 1 and cores > 1 else "")
        log.info("cost.csv: %s (or resumed parts) took %.0f CPU s%s and %.0f s of wall time",
                 _runs(cost["runs"]), cost["cpu_s"], share, cost["wall_s"])
    sys.stdout.write(summary["table"])
    return 0
