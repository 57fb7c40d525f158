"""Score one run's best rider under another run's fitness: is it the preset or the search that limits a run?

Replays run A's best genome in its own evaluation episode (its model, parameters, start angle and episode
length from A's best.json) and scores the recording with run B's preset and weights (B's best.json), next
to B's own best under them. Used by the README's effort-against-amplitude comparisons: if the
amplitude-only rider scores above the effort run's best under the effort preset, the effort run's search
missed a rider its fitness prefers.

    python tools/cross_score.py DIR/runs/effort_scale=0 DIR/runs/effort_scale=1
"""

from __future__ import annotations

import argparse
import logging
import math
import sys
from pathlib import Path

log = logging.getLogger("cross_score")


def check_comparable(da, db, run_a: str | Path, run_b: str | Path) -> list[str]:
    """Refuse (UserError) two runs of different models; the other differences of their evaluation episodes
    (episode length, start angle, world parameters) as lines to warn with (A is scored in its own episode)."""
    from swingbullet.errors import UserError
    if da.model != db.model:
        raise UserError(f"{run_a} is a {da.model} run and {run_b} a {db.model} run: a fitness scores riders of "
                        f"its own model; give two runs of the same model")
    def differs(a: float | None, b: float | None) -> bool:
        return a != b if a is None or b is None else not math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9)
    diffs = []
    if differs(da.episode_s, db.episode_s):
        diffs.append(f"episode length {da.episode_s} s against {db.episode_s} s")
    if differs(da.theta0_deg, db.theta0_deg):
        diffs.append(f"start angle {da.theta0_deg} deg against {db.theta0_deg} deg")
    pa, pb = dict(da.param_overrides), dict(db.param_overrides)
    for key in sorted(set(pa) | set(pb)):
        if str(pa.get(key)) != str(pb.get(key)):
            diffs.append(f"{key} = {pa.get(key, 'default')} against {pb.get(key, 'default')}")
    return diffs


def cross_score(run_a: str | Path, run_b: str | Path) -> tuple[float, float, float]:
    """(A's best under B's fitness, its effort E in J (0 if the preset has none), B's best fitness)."""
    from swingbullet.episode import run_episode
    from swingbullet.evolution.fitness import FitnessWeights, evaluate
    from swingbullet.evolution.genome_io import controller_from_best, read_best
    from swingbullet.params import load_params
    from swingbullet.world import SwingWorld
    da, db = read_best(Path(run_a) / "best.json"), read_best(Path(run_b) / "best.json")
    for diff in check_comparable(da, db, run_a, run_b):
        log.warning("%s and %s differ: %s (A is replayed in its own episode, so the two scores are not like "
                    "with like)", run_a, run_b, diff)
    weights = FitnessWeights.from_mapping(db.fitness["weights"])
    overrides = dict(da.param_overrides, **{"sim.duration": da.episode_s})
    with SwingWorld(load_params(da.model, overrides=overrides)) as world:
        world.reset(math.radians(da.theta0_deg))
        rec = run_episode(world, controller_from_best(da), da.episode_s)
    res = evaluate(db.fitness["preset"], rec, weights)
    return res.total, float(res.info.get("effort_J", 0.0)), float(db.fitness["total"])


def main(argv: list[str] | None = None) -> int:
    from swingbullet.cli import report_error
    from swingbullet.errors import UserError
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_a", help="run directory whose best rider is replayed")
    ap.add_argument("run_b", help="run directory whose fitness preset and weights score it")
    args = ap.parse_args(argv)
    logging.basicConfig(format="cross_score: warning: %(message)s", level=logging.WARNING)
    try:
        for run in (args.run_a, args.run_b):
            if not (Path(run) / "best.json").is_file():
                raise UserError(f"{run} has no best.json: give two evolve run directories")
        total, effort_j, own = cross_score(args.run_a, args.run_b)
    except UserError as exc:
        return report_error("cross_score", exc)
    print(f"{args.run_a} under {args.run_b}'s fitness: {total:.2f} (E = {effort_j:.0f} J); "
          f"{args.run_b}'s own best: {own:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
