"""``swingbullet evolve``: evolve a swing rider with NEAT or the fixed-structure GA.

With only ``--out DIR`` it runs the default: NEAT on the variable-length
pendulum with the seed's eq. 71 fitness (neat_configs/neat_pendulum.ini).
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from ..errors import UserError
from ..params import parse_override
from ..riders import model_help, rider_names
from ..progress import progress_bar
from ..evolution.fitness import PRESETS
from ..evolution.neat_run import NETWORKS
from ..evolution.run_config import ALGOS, default_config_path, load_run_config
from ..evolution.runner import Callbacks, RunOptions, evolve

log = logging.getLogger(__name__)
DEFAULT_SEED = 1


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("evolve", help="evolve a rider's controller (NEAT or GA)", description=__doc__,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--algo", choices=ALGOS, help="neat (topology + weights) or ga (fixed MLP); default neat, "
                   "or the algorithm of --config")
    p.add_argument("--model", choices=rider_names(), help=model_help("the rider (default pendulum, or the model of --config)"))
    p.add_argument("--config", type=Path, help="INI file (default neat_configs/<algo>_<model>.ini)")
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
    p.add_argument("--seed", type=int, help=f"random seed (default: [NEAT] seed of the config, else {DEFAULT_SEED})")
    p.add_argument("--out", type=Path, required=True, help="run directory (stats.csv, best.json, checkpoints)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its last checkpoint")
    p.set_defaults(func=run)


def _config_seed(rc) -> int | None:
    if rc.neat_text is None:
        return None
    import configparser
    cp = configparser.ConfigParser(interpolation=None)
    cp.read_string(rc.neat_text)
    s = cp["NEAT"].get("seed", "").strip()
    return int(s) if s else None


def run(args: argparse.Namespace) -> int:
    opts = RunOptions(out=args.out, seed=DEFAULT_SEED, workers=args.workers, cluster=args.cluster,
                      resume=args.resume, command=["swingbullet"] + sys.argv[1:])
    rc = None
    if args.resume:
        fixed = [name for name in ("algo", "model", "config", "network", "fitness", "episode", "swing", "seed")
                 if getattr(args, name) is not None] + (["param"] if args.param else [])
        if fixed:
            raise UserError(f"--resume continues the run as it was configured; drop "
                            f"{', '.join('--' + f for f in fixed)} (only --generations, --workers, --cluster apply)")
    else:
        if args.config is not None:
            rc = load_run_config(args.config)
            for name in ("algo", "model"):
                given = getattr(args, name)
                if given is not None and given != getattr(rc, name):
                    raise UserError(f"--{name} {given} does not match {args.config} ({name} = {getattr(rc, name)})")
        else:
            rc = load_run_config(default_config_path(args.algo or "neat", args.model or "pendulum",
                                                     args.network or "feedforward"))
        overrides = dict(rc.param_overrides)
        overrides.update(parse_override(t) for t in args.param)
        if args.swing:
            overrides["swing.kind"] = args.swing
        rc = rc.with_overrides(fitness=args.fitness, episode_s=args.episode, network=args.network,
                               param_overrides=overrides)
        seed = args.seed if args.seed is not None else _config_seed(rc)
        opts.seed = seed if seed is not None else DEFAULT_SEED
    with progress_bar(0, "generations", unit="gen") as gbar, progress_bar(0, "evaluations", unit="ev") as ebar:
        def start(first: int, last: int) -> None:
            gbar.reset(total=last)
            gbar.update(first)

        def gen_start(gen: int, n: int) -> None:
            ebar.reset(total=n)
            ebar.set_description(f"generation {gen}")

        def gen_end(row: dict) -> None:
            gbar.update(1)
            gbar.set_postfix(best=f"{row['best_fitness']:.4g}", mean=f"{row['mean_fitness']:.4g}")

        summary = evolve(rc, opts, Callbacks(start=start, generation_start=gen_start,
                                             evaluation=ebar.update, generation_end=gen_end),
                         generations=args.generations)
    info = summary["best_info"]
    log.info("best fitness %.6g (generation %s): amplitude %.1f deg from %.1f deg, %d pumps; files in %s",
             summary["best_fitness"], summary["best_generation"], info.get("theta_max_deg", float("nan")),
             info.get("theta_init_deg", float("nan")), int(info.get("pumps", 0)), summary["out"])
    return 0
