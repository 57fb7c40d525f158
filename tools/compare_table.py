"""Equal-budget comparison table (README "Reinforcement learning"): evolution and RL runs side by side.

    python tools/compare_table.py RUN [RUN ...] --duration 60 --theta0 0 [--target 30] [--csv FILE]

Replays each run's best rider (``swingbullet.inspection.comparison.compare``: the deterministic
policy of an RL run's best.zip, the best genome of an evolution run) for the same episode and
prints one markdown row per run:

- budget: simulated seconds the run spent learning (evolution: evaluations x episode, from
  stats.csv, whose ``evaluations`` is the running total; RL: environment steps x the decision period, from run.json);
- budget to target: the simulated seconds spent until the run first held a rider reaching the
  target in its own episode (evolution: the generation's best genome, stats.csv
  ``best_theta_max_deg``; RL: the deterministic evaluations of eval.csv); "-" if never;
- final amplitude: the largest turning-point amplitude of the replayed episode, deg;
- s to target: seconds into the replayed episode when a turning point first reaches the target;
- metabolic J per J gained and posture switches per half cycle
  (:func:`swingbullet.pump_metrics.pumping_metrics`: switches per cycle / 2).

``--sample SEED`` replays RL policies sampled instead of deterministic (the policy PPO and SAC
optimise; seeded, so it repeats). ``--actions`` adds a second table: per run and joint, the share of control steps whose world
action (in [-1, 1]: a joint's target across its range) sits in the lowest / highest tenth of the
range, and its mean; a policy collapsed to one side (the seed's DDPG with joint limits on) shows
~1.0 in one column. The target defaults to the rider's ``target_amplitude_deg`` (30 deg seated, 60 deg standing). A path that is not a run is one line on stderr and exit code 2.
"""

from __future__ import annotations

import csv
import json
import math
import sys
from pathlib import Path
from typing import Any

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:  # tools/toolargs.py, also when a test imports this file
    sys.path.insert(0, _HERE)
from toolargs import SECONDS, ToolParser, check_output, number, returns_code, write_output  # noqa: E402

COLUMNS = ("run", "algo", "model", "budget_s", "budget_to_target_s", "amplitude_deg", "t_to_target_s",
           "metabolic_per_J_gained", "switches_per_half_cycle")
HEADER = ("run", "algo", "model", "budget, simulated s", "budget to target, simulated s",
          "amplitude after {d:g} s, deg", "s to target", "metabolic J per J gained", "switches per half cycle")


def _rows(path: Path) -> list[dict[str, str]]:
    if not path.is_file():
        return []
    with open(path) as fh:
        return list(csv.DictReader(fh))


def budgets(run: Path | None, episode_s: float, target: float) -> tuple[float | None, float | None]:
    """(simulated s the run spent learning, simulated s until it first reached ``target`` deg)."""
    if run is None or not (run / "run.json").is_file():
        return None, None
    doc = json.loads((run / "run.json").read_text())
    if doc.get("kind") == "rl":
        dt = float(doc.get("decision_dt_s") or doc["control_dt_s"])
        first = next((float(r["steps"]) * dt for r in _rows(run / "eval.csv")
                      if float(r["amplitude_deg"]) >= target), None)
        return float(doc.get("steps_done") or 0) * dt, first
    used, first = 0.0, None
    for r in _rows(run / "stats.csv"):  # evaluations: the run's total so far, after this generation
        used = int(float(r["evaluations"])) * episode_s
        if first is None and float(r.get("best_theta_max_deg") or 0.0) >= target:
            first = used
    return (used or None), first


def table_row(genome: Any, result: dict[str, Any], target: float) -> dict[str, Any]:
    """One row of the table for a compared genome (see the module docstring)."""
    from swingbullet.inspection.replay import peaks_with_times
    from swingbullet.pump_metrics import pumping_metrics
    rec = result["replay"].rec
    t, a = peaks_with_times(rec)
    m = pumping_metrics(rec)
    spent, first = budgets(genome.run_dir, float(genome.doc["episode_s"]), target)
    per_cycle = m["switches_per_cycle"]
    return {"run": result["label"], "algo": genome.doc["algo"], "model": genome.doc["model"], "budget_s": spent,
            "budget_to_target_s": first, "amplitude_deg": float(a.max()) if a.size else 0.0,
            "t_to_target_s": next((float(ti) for ti, ai in zip(t, a) if ai >= target), None),
            "metabolic_per_J_gained": m["effort_per_joule_gained"],
            "switches_per_half_cycle": per_cycle / 2.0 if per_cycle is not None else None}


def action_histogram(rec: Any, bins: int = 10) -> dict[str, dict[str, Any]]:
    """Per joint: ``counts`` of the world actions in ``bins`` equal bins of [-1, 1], ``low`` / ``high`` (the
    share in the first / last bin) and ``mean``."""
    import numpy as np
    out = {}
    acts = np.asarray(rec.action, dtype=float)[:-1]  # the last row repeats the one before
    for j, name in enumerate(rec.joint_names):
        counts, _ = np.histogram(np.clip(acts[:, j], -1.0, 1.0), bins=bins, range=(-1.0, 1.0))
        n = max(1, int(counts.sum()))
        out[name] = {"counts": counts.tolist(), "low": counts[0] / n, "high": counts[-1] / n,
                     "mean": float(acts[:, j].mean()) if acts.size else 0.0}
    return out


def actions_markdown(labels: list[str], hists: list[dict[str, dict[str, Any]]]) -> str:
    lines = ["| run | joint | share in lowest tenth | share in highest tenth | mean action |",
             "| --- | --- | --- | --- | --- |"]
    for label, h in zip(labels, hists):
        lines += [f"| {label} | {j} | {v['low']:.2f} | {v['high']:.2f} | {v['mean']:+.2f} |" for j, v in h.items()]
    return "\n".join(lines) + "\n"


def _cell(v: Any, digits: int) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.{digits}f}" if isinstance(v, float) else str(v)


def markdown(rows: list[dict[str, Any]], duration: float) -> str:
    digits = {"budget_s": 0, "budget_to_target_s": 0, "amplitude_deg": 1, "t_to_target_s": 1,
              "metabolic_per_J_gained": 1, "switches_per_half_cycle": 2}
    lines = ["| " + " | ".join(h.format(d=duration) for h in HEADER) + " |", "|" + " --- |" * len(HEADER)]
    lines += ["| " + " | ".join(_cell(r[c], digits.get(c, 0)) for c in COLUMNS) + " |" for r in rows]
    return "\n".join(lines) + "\n"


@returns_code
def main(argv: list[str] | None = None) -> int:
    ap = ToolParser("compare_table", __doc__)
    ap.add_argument("runs", nargs="+", type=Path, help="evolution or RL run directories (or best.json / best.zip)")
    ap.add_argument("--duration", type=SECONDS, default=60.0, help="replayed episode, s, in (0, 600] (default 60)")
    ap.add_argument("--theta0", type=number(-180.0, 180.0, unit="degrees"), default=None,
                    help="start angle of every replay, deg, in [-180, 180] (default: each run's own)")
    ap.add_argument("--target", type=number(0.0, 180.0, low_open=True, unit="degrees"), default=None,
                    help="target amplitude, deg, in (0, 180] (default: 30 seated, 60 standing)")
    ap.add_argument("--csv", type=Path, help="also write the rows as CSV to this file (checked before the replays; "
                    "an existing file is replaced)")
    ap.add_argument("--actions", action="store_true", help="also print each run's action histogram per joint")
    ap.add_argument("--sample", type=int, metavar="SEED", help="replay RL policies sampled (torch and numpy "
                    "seeded with SEED before each run) instead of their deterministic action")
    args = ap.parse_args(argv)
    from swingbullet.cli import describe_error
    from swingbullet.errors import UserError
    from swingbullet.inspection.comparison import compare
    from swingbullet.inspection.source import load_genome
    try:
        check_output(args.csv, "--csv")
        genomes = [load_genome(p) for p in args.runs]
        results = []
        for path, g in zip(args.runs, genomes):
            if args.sample is not None and g.policy is not None:
                import numpy as np
                import torch
                g.doc["deterministic"] = False
                torch.manual_seed(args.sample)
                np.random.seed(args.sample)
            results += compare([g], args.duration, args.theta0)
            if path.is_file():  # a policy or genome file: name it (a run's best.zip and last.zip side by side)
                results[-1]["label"] += f" {path.name}"
            if g.doc.get("deterministic") is False:
                results[-1]["label"] += f", sampled (seed {args.sample})"
    except (UserError, OSError, ValueError) as exc:
        message, code = describe_error(exc)
        print(f"compare_table: error: {message}", file=sys.stderr)
        return code
    from swingbullet.riders import get_rider
    rows = [table_row(g, r, args.target or get_rider(g.doc["model"]).target_amplitude_deg)
            for g, r in zip(genomes, results)]
    sys.stdout.write(markdown(rows, args.duration))
    if args.actions:
        hists = [action_histogram(r["replay"].rec) for r in results]
        sys.stdout.write("\n" + actions_markdown([r["label"] for r in results], hists))
    if args.csv:
        import io
        text = io.StringIO(newline="")
        w = csv.DictWriter(text, fieldnames=list(COLUMNS))
        w.writeheader()
        w.writerows(rows)
        write_output(args.csv, text.getvalue())
    return 0


if __name__ == "__main__":
    sys.exit(main())
