"""``swingbullet evolve``: evolve a swing rider with NEAT or the fixed-structure GA.

With only ``--out DIR`` it runs the default: NEAT on the variable-length
pendulum with the report's eq. 71 fitness (neat_configs/neat_pendulum.ini).
"""

from __future__ import annotations

import argparse
import logging
import shlex
import sys
from pathlib import Path

from ..errors import UserError
from . import int_at_least
from ..workers import check_workers
from ..params import parse_overrides
from ..riders import model_help, rider_names
from ..evolution.fitness import PRESETS
from ..evolution.neat_run import NETWORKS
from ..evolution.run_config import ALGOS
from ..runs import DEFAULT_SEED

log = logging.getLogger(__name__)


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("evolve", help="evolve a rider's controller (NEAT or GA)", description=__doc__,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--algo", choices=ALGOS, help="neat (topology + weights) or ga (fixed MLP); default neat, "
                   "or the algorithm of --config")
    p.add_argument("--model", choices=rider_names(), help=model_help("the rider (default pendulum, or the model of --config)"))
    p.add_argument("--config", type=Path, help="INI file (default neat_configs/<algo>_<model>.ini; a shipped "
                   "config's name, e.g. ga_pendulum.ini, works from any directory)")
    p.add_argument("--network", choices=NETWORKS, help="NEAT network kind (picks the _recurrent config)")
    p.add_argument("--fitness", help=f"fitness preset: {', '.join(PRESETS)}")
    p.add_argument("--generations", type=int, help="number of generations (on --resume: the new total)")
    p.add_argument("--episode", type=float, help="episode length per genome, s")
    p.add_argument("--swing", choices=("rod", "chain"), help="swing kind (humanoid models)")
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                   help="world parameter override (repeatable), e.g. swing.length=2.2")
    par = p.add_mutually_exclusive_group()
    par.add_argument("--workers", type=int, help="local worker processes (default: all cores; 1 = serial)")
    par.add_argument("--cluster", metavar="ADDRESS",
                     help="Dask scheduler tcp://host:8786, or local:K for a local K-worker Dask cluster")
    p.add_argument("--seed", type=int_at_least(0), help=f"random seed (default: [NEAT] seed of the config, else {DEFAULT_SEED})")
    p.add_argument("--out", type=Path, required=True, help="run directory (stats.csv, best.json, checkpoints)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its last checkpoint")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from .. import api
    check_workers(args.workers)
    if args.generations is not None and args.generations < 1:
        raise UserError(f"--generations must be at least 1, got {args.generations}")
    # --resume: sb.evolve refuses a flag that differs from the run's (evolution/resume_check.py), in the command
    # line's words; params is a dict even when empty, so that it reads the run first (before --out's checks)
    params = parse_overrides(args.param)
    run = api.evolve(args.out, model=args.model, algo=args.algo, config=args.config, generations=args.generations,
                     episode=args.episode, fitness=args.fitness, seed=args.seed, workers=args.workers,
                     params=params, network=args.network, resume=args.resume, swing=args.swing,
                     cluster=args.cluster, progress=True, command=["swingbullet"] + sys.argv[1:])
    summary = run.summary
    info = summary["best_info"]
    out = summary["out"]
    log.info("best fitness %.6g (generation %s, counting from 0 as stats.csv does): replayed, it swings to %.1f deg from %.1f deg (fitness counts up "
             "to %.0f deg) with %d pumps. Next: swingbullet inspect %s; swingbullet replay %s --out %s",
             summary["best_fitness"], summary["best_generation"], summary["best_replayed_deg"],
             info.get("theta_init_deg", float("nan")), summary["amplitude_cap_deg"], int(info.get("pumps", 0)),
             shlex.quote(str(out)), shlex.quote(str(out)), shlex.quote(str(Path(out) / "replay")))
    return 0
