"""``swingbullet train``: train a rider with reinforcement learning (Stable-Baselines3).

Algorithms (presets in swingbullet.rl.algos): dqn (the report's DQN, section 4.4,
discrete actions: table 8 for the seated rider, stand / squat otherwise), ddpg
(the report's, section 4.5), ppo and sac (SB3 defaults), the last three on the
world's continuous actions. --phase-obs adds the swing's phase to the
observation (what a policy that pumps by phase needs at every amplitude). The
reward is the fitness preset split over the steps, so an episode's return is the
preset's fitness of the episode.

Writes learning.csv (every training episode: steps, return and its terms,
amplitude, wall time), eval.csv (deterministic evaluations), learning.png,
best.zip and last.zip (SB3 models), run.json and checkpoints/ (--resume).
Needs the rl extra: pip install -e '.[rl]'.
"""

from __future__ import annotations

import argparse
import logging
import math
import sys
from dataclasses import replace
from pathlib import Path

from ..errors import UserError
from ..params import parse_override
from ..riders import rider_names
from ..progress import progress_bar
from ..workers import check_workers
from . import int_at_least

log = logging.getLogger(__name__)
ALGOS = ("dqn", "ddpg", "ppo", "sac")


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("train", help="train a rider with reinforcement learning (dqn, ddpg, ppo, sac)",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--algo", help=f"algorithm: {', '.join(ALGOS)} (default ppo, or the config's)")
    p.add_argument("--model", help=f"the rider: {', '.join(rider_names())} (default seated, or the config's)")
    p.add_argument("--config", type=Path, help="TOML file: [train], [algo], [params], [fitness] tables "
                   "(see swingbullet.rl.config)")
    p.add_argument("--fitness", help="fitness preset used as reward (default: evolution's for the model)")
    p.add_argument("--actions", choices=("discrete", "continuous"), help="action space (default: dqn discrete, "
                   "the others continuous)")
    p.add_argument("--action-repeat", type=int_at_least(1), metavar="K",
                   help="frame skip: hold each action for K control steps (default 1)")
    p.add_argument("--phase-obs", action="store_true", default=None,
                   help="append the swing's phase (phase_cos, phase_sin: amplitude-free) to the observation")
    p.add_argument("--episode", type=float, help="episode length, s")
    p.add_argument("--theta0", type=float, help="start angle, deg")
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                   help="world parameter override (repeatable), e.g. sim.limits=false")
    p.add_argument("--steps", type=int_at_least(1), help="environment steps in total (on --resume: the new total)")
    p.add_argument("--seed", type=int_at_least(0), help="random seed (default 1)")
    p.add_argument("--workers", type=int_at_least(1), help="environments in as many processes (default 1)")
    p.add_argument("--out", type=Path, required=True, help="run directory")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its last checkpoint")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..rl import require
    require()
    from ..rl.config import load_config
    from ..rl.training import train
    check_workers(args.workers)
    cfg = None
    if args.resume:
        fixed = [n for n in ("algo", "model", "config", "fitness", "actions", "action_repeat", "phase_obs",
                             "episode", "theta0", "seed")
                 if getattr(args, n) is not None] + (["param"] if args.param else [])
        if fixed:
            flags = ", ".join("--" + f.replace("_", "-") for f in fixed)
            raise UserError(f"--resume continues the run as it was configured; drop {flags} (only --steps and "
                            f"--workers apply)")
    else:
        cfg = load_config(args.config)
        over = {k: v for k, v in (("algo", args.algo), ("model", args.model), ("fitness", args.fitness),
                                  ("action_type", args.actions), ("action_repeat", args.action_repeat),
                                  ("phase_obs", args.phase_obs),
                                  ("episode_s", args.episode),
                                  ("theta0_deg", args.theta0), ("steps", args.steps), ("seed", args.seed),
                                  ("workers", args.workers)) if v is not None}
        params = dict(cfg.params)
        params.update(parse_override(t) for t in args.param)
        cfg = replace(cfg, **over, params=params)
    total = cfg.steps if cfg is not None else None
    with progress_bar(total or 0, f"train {cfg.algo if cfg else ''}".strip(), unit="step") as bar:
        if total is None:
            from ..rl.rundir import read_run
            doc = read_run(args.out)
            bar.reset(total=args.steps or doc["config"]["steps"])
            bar.update(doc.get("steps_done", 0))
        summary = train(cfg, args.out, resume=args.resume, steps=args.steps if args.resume else None,
                        workers=args.workers if args.resume else None,
                        command=["swingbullet"] + sys.argv[1:], progress=bar.update)
    last, best = summary["last"], summary["best"]
    reach = [v for k, v in last.items() if k.startswith("t_")]
    log.info("last policy: return %.6g, amplitude %.1f deg%s; best (step %s): return %.6g, amplitude %.1f deg; "
             "%d episodes; files in %s", last["return"], last["amplitude_deg"],
             "" if not reach or math.isnan(reach[0]) else f", target reached at {reach[0]:.1f} s",
             best.get("steps"), best["return"], best["amplitude_deg"], summary["episodes"], summary["out"])
    return 0
