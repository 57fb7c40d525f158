"""A tour of swingbullet's Python API, as a notebook would use it (runs in about a minute).

    python examples/api_tour.py --out /tmp/tour

Simulates the standing rider, evolves a tiny NEAT population for the pendulum, loads the run,
replays its best genome and writes the figures to --out.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import swingbullet as sb
from swingbullet.errors import UserError


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, required=True, help="directory for the run and the figures")
    out = ap.parse_args().out
    try:
        if (out / "run").exists():  # before a minute of work: evolve() would refuse it at the end
            raise UserError(f"{out / 'run'} already exists (an earlier tour?): remove it or give another --out")
        tour(out)
    except UserError as exc:  # bad input: one line, exit code 2 (as the command line does)
        print(f"api_tour: error: {exc}", file=sys.stderr)
        return 2
    return 0


def tour(out: Path) -> None:
    """The tour itself: every step of the docstring, files into ``out``."""
    out.mkdir(parents=True, exist_ok=True)

    # 1. one episode with a built-in controller: a Recording (arrays in SI units)
    rec = sb.simulate(model="standing", controller="heuristic", duration=8.0, params={"swing.length": 2.2})
    print(rec)
    print("max amplitude", round(rec.summary()["max_amplitude_deg"], 2), "deg;",
          "columns:", ", ".join(list(rec.columns())[:6]), "...")
    rec.plot().savefig(out / "standing.png", dpi=80)

    # 2. a (tiny) evolution: a Run, then the same Run loaded back from its directory
    run = sb.evolve(out=out / "run", model="pendulum", generations=2, population=30, episode=4.0, workers=1)
    run = sb.load_run(out / "run")
    print(run)
    run.plot().savefig(out / "fitness.png", dpi=80)

    # 3. the best genome as a controller, and replayed in its world for longer than it was evolved
    controller = run.best_controller()
    print("best controller's action at theta = 0.1 rad, at rest:", controller.act([0.1, 0.0, 0.0, 0.0]))
    replayed = sb.replay(run, duration=8.0)
    print(replayed)
    replayed.plot().savefig(out / "replay.png", dpi=80)


if __name__ == "__main__":
    sys.exit(main())
