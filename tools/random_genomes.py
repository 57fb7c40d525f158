"""How often does a *random* GA network pump the swing, per representation? (a cheap look at search difficulty)

    python tools/random_genomes.py --genomes 200 --episode 20

For each representation (inputs full | seed radians | seed unit, output
continuous | binary sign | binary argmax) it draws ``--genomes`` random weight
vectors of the GA config's network (initial-population distribution) and runs
one pendulum episode each, printing the share that gained amplitude (> 1 deg),
the share that reached 90 deg, and the share that chattered (> 100 length
changes). Same seed, same table.
"""

from __future__ import annotations

import math
import sys
from dataclasses import replace
from pathlib import Path

from swingbullet.evolution.evaluate import evaluate_task
from swingbullet.evolution.ga import GeneticAlgorithm
from swingbullet.evolution.run_config import default_config_path, load_run_config
from swingbullet.evolution.runner import spec_for

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:  # tools/toolargs.py, also when a test imports this file
    sys.path.insert(0, _HERE)
from toolargs import SECONDS, ToolParser, returns_code, whole  # noqa: E402

VARIANTS = (
    ("full / continuous", dict(inputs="full", output="continuous")),
    ("full / binary sign", dict(inputs="full", output="binary", binary_read="sign")),
    ("seed radians / binary argmax", dict(inputs="seed", seed_scale="radians", output="binary", binary_read="argmax")),
    ("seed radians / binary sign", dict(inputs="seed", seed_scale="radians", output="binary", binary_read="sign")),
    ("seed unit / binary sign", dict(inputs="seed", seed_scale="unit", output="binary", binary_read="sign")),
    ("seed unit / continuous", dict(inputs="seed", seed_scale="unit", output="continuous")),
    ("rising / binary sign", dict(inputs="rising", output="binary", binary_read="sign")),
)


@returns_code
def main(argv: list[str] | None = None) -> int:
    from swingbullet.cli import report_error
    from swingbullet.errors import UserError
    ap = ToolParser("random_genomes", __doc__)
    ap.add_argument("--genomes", type=whole(2, 100000), default=200,
                    help="random genomes drawn per representation (one GA initial population), 2 to 100000 "
                         "(default 200)")
    ap.add_argument("--episode", type=SECONDS, default=20.0,
                    help="pendulum episode of each genome, s, in (0, 600] (default 20)")
    ap.add_argument("--seed", type=whole(0), default=1,
                    help="the GA's seed that draws the genomes; same seed, same table (default 1)")
    args = ap.parse_args(argv)
    try:
        from swingbullet.params import load_params
        try:
            load_params("pendulum", overrides={"sim.duration": args.episode})  # e.g. shorter than a control step
        except UserError as exc:
            raise UserError(f"--episode: {exc}") from None
        return _table(args)
    except UserError as exc:
        return report_error("random_genomes", exc)


def _table(args) -> int:
    """Print the table of the module docstring; UserError on a setting the GA or the world refuses."""
    base = load_run_config(default_config_path("ga", "pendulum")).with_overrides(episode_s=args.episode)
    print(f"{'representation':32s} {'gained':>8s} {'90 deg':>8s} {'chatter':>8s}  (of {args.genomes} random genomes)")
    for label, kw in VARIANTS:
        ga_cfg = replace(base.ga, population_size=args.genomes, **kw)
        rc = replace(base, ga=ga_cfg)
        spec_mlp = ga_cfg.mlp(4, 1)
        spec = replace(spec_for(rc, spec_mlp.as_dict()), early_stop=False)  # info of whole episodes
        pop = GeneticAlgorithm(ga_cfg, spec_mlp, args.seed).population
        gained = top = chatter = 0
        for k, w in pop.items():
            _, r = evaluate_task(spec, k, w)
            amp, pumps = r.info.get("theta_max_deg", math.nan), r.info.get("pumps", 0)
            gained += amp > r.info.get("theta_init_deg", 10.0) + 1.0
            top += amp >= 90.0
            chatter += pumps > 100
        n = len(pop)
        print(f"{label:32s} {gained / n:8.1%} {top / n:8.1%} {chatter / n:8.1%}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
