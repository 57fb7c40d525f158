"""Equal-budget comparison table (README "Reinforcement learning"): evolution and RL runs side by side.

    python tools/compare_table.py RUN [RUN ...] --duration 60 --theta0 0 --target 30 [--budget-s]

Replays each run's best rider (``swingbullet.inspection.comparison.compare``) for the same
episode and prints one markdown row per run: simulated seconds the run used (evolution:
evaluations x episode; RL: environment steps x control period), final amplitude, simulated
seconds to reach ``--target`` deg, metabolic energy per joule of swing energy gained, and
posture switches (pump events) per half cycle.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

import numpy as np


def budget_s(genome) -> float | None:
    run = genome.run_dir
    if run is None:
        return None
    doc = json.loads((run / "run.json").read_text())
    if doc.get("kind") == "rl":
        return float(doc.get("steps_done") or 0) * float(doc["control_dt_s"])
    stats = run / "stats.csv"
    if not stats.is_file():
        return None
    with open(stats) as fh:
        rows = list(csv.DictReader(fh))
    n = sum(int(float(r.get("evaluations", r.get("population", 0)) or 0)) for r in rows)
    return n * float(genome.doc["episode_s"]) if n else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--theta0", type=float, default=0.0)
    ap.add_argument("--target", type=float, default=30.0, help="deg")
    args = ap.parse_args()
    from swingbullet.inspection.comparison import compare
    from swingbullet.inspection.replay import peaks_with_times
    from swingbullet.inspection.source import load_genome
    genomes = [load_genome(p) for p in args.runs]
    results = compare(genomes, args.duration, args.theta0)
    print(f"| run | algo | budget, simulated s | amplitude after {args.duration:g} s, deg | "
          f"s to {args.target:g} deg | metabolic J per J gained | switches per half cycle |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for g, r in zip(genomes, results):
        rec = r["replay"].rec
        t, a = peaks_with_times(rec)
        reach = next((float(ti) for ti, ai in zip(t, a) if ai >= args.target), math.nan)
        gained = float(rec.energy[-1] - rec.energy[0])
        meta = r["analysis"]["effort"]["metabolic_total_J"]
        halves = max(1, len(a))
        events = len(r["replay"].events)
        b = budget_s(g)
        print(f"| {r['label']} | {g.doc['algo']} | {b:.0f} | {float(np.max(a)) if a.size else 0:.1f} | "
              f"{'-' if math.isnan(reach) else f'{reach:.1f}'} | "
              f"{meta / gained if gained > 0 else float('nan'):.2f} | {events / halves:.2f} |"
              if b is not None else f"| {r['label']} | {g.doc['algo']} | - | ... |")


if __name__ == "__main__":
    main()
