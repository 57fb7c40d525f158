"""Evaluate an RL run's policy in its own environment: deterministic (the mode) or sampled.

    python tools/rl_eval.py RUN [--which best|last] [--stochastic] [--seed S] [--episodes N]

``swingbullet train`` and ``replay`` use the deterministic policy (``predict(deterministic=True)``:
the greedy action of DQN, the mode of PPO's categorical / Gaussian policy). ``--stochastic`` samples
actions instead (torch's and numpy's generators seeded with S + episode index before each episode, so
the numbers repeat), which is the policy PPO and SAC actually optimise. Prints one line per episode: return (the
preset's fitness), turning-point amplitude, and the time the swing first reached the rider's target.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:  # tools/toolargs.py, also when a test imports this file
    sys.path.insert(0, _HERE)
from toolargs import ToolParser, returns_code  # noqa: E402


def run_episodes(run: Path, which: str, stochastic: bool, seed: int, episodes: int) -> list[dict[str, float]]:
    import numpy as np
    import torch as th
    from swingbullet.envs import SwingEnv
    from swingbullet.riders import get_rider
    from swingbullet.rl.config import TrainConfig
    from swingbullet.rl.rundir import load_policy
    model, doc = load_policy(run, which)
    cfg = TrainConfig.from_dict(doc["config"])
    env = SwingEnv(model=cfg.model, **cfg.env_kwargs())
    target = get_rider(cfg.model).target_amplitude_deg
    out = []
    for ep in range(episodes):
        th.manual_seed(seed + ep)  # PPO / SAC sample with torch's generator
        np.random.seed(seed + ep)  # DQN's epsilon-greedy draws with numpy's
        obs, _ = env.reset(seed=seed + ep)
        ret, reach, done, info = 0.0, math.nan, False, {}
        while not done:
            action, _ = model.predict(obs, deterministic=not stochastic)
            obs, r, term, trunc, info = env.step(action)
            ret += r
            if math.isnan(reach) and info["amplitude_deg"] >= target:
                reach = info["t"]
            done = term or trunc
        out.append({"return": ret, "amplitude_deg": info["amplitude_deg"], "t_target_s": reach, "target": target})
    env.close()
    return out


@returns_code
def main(argv: list[str] | None = None) -> int:
    ap = ToolParser("rl_eval", __doc__)
    ap.add_argument("run", type=Path, help="a swingbullet train --out directory")
    ap.add_argument("--which", choices=("best", "last"), default="best",
                    help="the policy to evaluate: best.zip (the best evaluation's) or last.zip (training's end); "
                         "default best")
    ap.add_argument("--stochastic", action="store_true", help="sample actions instead of the policy's mode")
    ap.add_argument("--seed", type=int, default=1,
                    help="episode k (0, 1, ...) resets the environment, and with --stochastic seeds torch and "
                         "numpy, with S + k (default 1)")
    ap.add_argument("--episodes", type=int, default=1, help="episodes to run, at least 1 (default 1)")
    args = ap.parse_args(argv)
    from swingbullet.cli import describe_error
    from swingbullet.errors import UserError
    from swingbullet.rl import require
    try:
        if args.episodes < 1:
            raise UserError(f"--episodes must be at least 1, got {args.episodes}")
        require()  # the rl extra (torch, stable-baselines3, gymnasium): one line naming it when missing
        rows = run_episodes(args.run, args.which, args.stochastic, args.seed, args.episodes)
    except (UserError, OSError, ValueError) as exc:
        message, code = describe_error(exc)
        print(f"rl_eval: error: {message}", file=sys.stderr)
        return code
    mode = "stochastic" if args.stochastic else "deterministic"
    for i, r in enumerate(rows):
        reach = "never" if math.isnan(r["t_target_s"]) else f"{r['t_target_s']:.1f} s"
        print(f"{args.run} {args.which} {mode} seed {args.seed + i}: return {r['return']:.6g}, amplitude "
              f"{r['amplitude_deg']:.1f} deg, {r['target']:g} deg reached: {reach}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
