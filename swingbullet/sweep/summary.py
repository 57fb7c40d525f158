"""A sweep's summary: ``sweep.csv``, ``table.md`` (the report's Table 4) and ``sweep.png`` (its Figure 40).

- ``sweep.csv``: one row per cell, seed and generation: the generation's best
  fitness and its terms, amplitude (deg) and pumps (length changes over the
  episode) of that genome, the best so far, and for eq. 70 / 71 the same
  genome's fitness on the report's angle scale (below).
- ``table.md``: mean +- sd/sqrt(n) over seeds of the best fitness so far at the
  final generation, per cell; when the grid crosses ``GA.elitist_enabled`` and
  ``GA.random_enabled`` it is laid out as the report's Table 4 (rows Base /
  Elitist Selection / Random Individuals / Both, one column per value of the
  other keys). A second table gives, per cell, the seeds that reached 90 deg,
  the median number of length changes until the best genome first reached
  90 deg (its episode replayed; the move from the start posture counted, as the
  exact half-cycle map's 10 from 10 deg counts: :mod:`swingbullet.inspection.reach`),
  each seed's count, and the fitness on the report's angle scale (``seed_scale_fitness``).
- ``sweep.png``: mean best fitness so far per generation with sd/sqrt(n) error
  bars, one line per cell.

The report measured the swing angle as arctan(2x/y) (x, y the bob's offsets from
the pivot), which reads a true angle theta as arctan(2 tan theta): 9.46 deg
reads 18.43 deg, 90 deg reads 90 deg. Its eq. 71 ceiling was therefore
(90 - 18.43)^2 / sqrt(n) = 5122 / sqrt(n) against ours (90 - 10)^2 / sqrt(n) =
6400 / sqrt(n). ``seed_scale_fitness`` re-scores a genome's amplitude, start
angle and pumps that way.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any

import numpy as np

from ..inspection.reach import TARGET_DEG  # deg: the amplitude the report's runs aimed at (pi/2)
from ..rundir import write_atomic
from .run import SweepPlan, check_run_length


def seed_angle_deg(theta_deg: float) -> float:
    """A true swing angle as the report's arctan(2x/y) read it, deg (90 stays 90)."""
    t = math.radians(min(abs(theta_deg), 90.0))
    return 90.0 if t >= math.pi / 2 else math.degrees(math.atan(2.0 * math.tan(t)))


def seed_scale_fitness(preset: str, theta_max_deg: float, theta_init_deg: float, pumps: float) -> float:
    """eq. 70 / 71 on the report's angle scale (NaN for other presets)."""
    if preset not in ("eq70", "eq71"):
        return math.nan
    if pumps <= 0:
        return 0.0
    gain = min(seed_angle_deg(theta_max_deg), 90.0) - seed_angle_deg(theta_init_deg)
    return gain / pumps if preset == "eq70" else math.copysign(gain * gain, gain) / math.sqrt(pumps)


def _read_stats(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _num(row: dict[str, str], key: str) -> float:
    try:
        return float(row.get(key, "nan") or "nan")
    except ValueError:
        return math.nan


def collect(plan: SweepPlan, preset: str) -> list[dict[str, Any]]:
    """sweep.csv rows of every run that has a stats.csv (finished or not)."""
    rows: list[dict[str, Any]] = []
    for cell, _, _ in plan.cells:
        for seed in plan.seeds:
            stats = plan.run_dir(cell, seed) / "stats.csv"
            if not stats.is_file():
                continue
            best_so_far, best_ss = -math.inf, math.nan
            table = _read_stats(stats)
            check_run_length(stats.parent, [r.get("generation") for r in table], plan.generations)
            for r in table:
                f = _num(r, "best_fitness")
                ss = seed_scale_fitness(preset, _num(r, "best_theta_max_deg"), _num(r, "best_theta_init_deg"),
                                        _num(r, "best_pumps"))
                if f > best_so_far:
                    best_so_far, best_ss = f, ss
                row: dict[str, Any] = {"cell": cell.name, **{k.split(".", 1)[1]: v for k, v in cell.overrides},
                                       "seed": seed, "generation": int(r["generation"]), "best_fitness": f,
                                       "best_so_far": best_so_far}
                for k, v in r.items():
                    if k.startswith("best_") and k not in ("best_fitness", "best_genome"):
                        row[k] = _num(r, k)
                row["seed_scale_fitness"] = ss
                row["seed_scale_best_so_far"] = best_ss
                rows.append(row)
    return rows


def pumps_to_target(run_dir: Path, target_deg: float = TARGET_DEG) -> float:
    """Length changes until the run's best genome first reaches ``target_deg`` (its episode replayed),
    the move from the start posture counted (:mod:`swingbullet.inspection.reach`); NaN if never."""
    from ..inspection.reach import run_length_changes
    got = run_length_changes(run_dir, target_deg)
    return math.nan if got is None else got.to_target


def _final(rows: list[dict[str, Any]], generations: int) -> dict[tuple[str, int], dict[str, Any]]:
    last: dict[tuple[str, int], dict[str, Any]] = {}
    for r in rows:
        if r["generation"] == generations - 1:
            last[(r["cell"], r["seed"])] = r
    return last


def _mean_se(x: list[float]) -> str:
    a = np.asarray([v for v in x if math.isfinite(v)], dtype=float)
    if a.size == 0:
        return "-"
    se = a.std(ddof=1) / math.sqrt(a.size) if a.size > 1 else math.nan
    return f"{a.mean():.1f} ± {se:.1f}" if math.isfinite(se) else f"{a.mean():.1f}"


_METHOD = {("false", "false"): "Base", ("true", "false"): "Elitist Selection",
           ("false", "true"): "Random Individuals", ("true", "true"): "Both"}


def _unfinished(plan: SweepPlan, last: dict[tuple[str, int], dict[str, Any]]) -> str:
    """The header's note while runs are missing: n of each row counts only the finished seeds."""
    n, total = len(last), len(plan.cells) * len(plan.seeds)
    return "" if n >= total else (f"; only {n} of the {total} runs finished so far: each row's n counts its "
                                  f"finished seeds")


def table_md(plan: SweepPlan, rows: list[dict[str, Any]], reach: dict[tuple[str, int], float]) -> str:
    last = _final(rows, plan.generations)
    per_cell = {c.name: [last[(c.name, s)]["best_so_far"] for s in plan.seeds if (c.name, s) in last]
                for c, _, _ in plan.cells}
    out = [f"Best fitness so far at generation {plan.generations - 1} (the last; generations counted from 0, the "
           f"random start, as stats.csv counts them), mean ± sd/sqrt(n) over seeds "
           f"{plan.seeds[0]}..{plan.seeds[-1]} ({plan.algo.upper()}, {plan.model}){_unfinished(plan, last)}.", ""]
    keys = [k for k, _ in plan.grid]
    ek, rk = "GA.elitist_enabled", "GA.random_enabled"
    if ek in keys and rk in keys:
        others = [k for k in keys if k not in (ek, rk)]
        cols = sorted({tuple(dict(c.overrides)[k] for k in others) for c, _, _ in plan.cells},
                      key=lambda t: [plan.grid[keys.index(k)][1].index(v) for k, v in zip(others, t)])
        head = [", ".join(f"{k.split('.', 1)[1]}={v}" for k, v in zip(others, col)) or "final fitness"
                for col in cols]
        out += ["| method | " + " | ".join(head) + " |", "| --- |" + " --- |" * len(cols)]
        for (e, r), label in _METHOD.items():
            cells = []
            for col in cols:
                want = {ek: e, rk: r, **dict(zip(others, col))}
                match = [c.name for c, _, _ in plan.cells if all(dict(c.overrides).get(k) == v
                                                                 for k, v in want.items())]
                cells.append(_mean_se(per_cell[match[0]]) + f" (n={len(per_cell[match[0]])})" if match else "-")
            out.append(f"| {label} | " + " | ".join(cells) + " |")
        out.append("")
    out += ["| cell | n | best so far | same genome, report's scale | reached 90 deg | "
            "median length changes to 90 deg | per seed |",
            "| --- | --- | --- | --- | --- | --- | --- |"]
    for c, _, _ in plan.cells:
        seeds = [s for s in plan.seeds if (c.name, s) in last]
        ss = [last[(c.name, s)]["seed_scale_best_so_far"] for s in seeds]
        hits = [reach.get((c.name, s), math.nan) for s in seeds]
        hit = [h for h in hits if math.isfinite(h)]
        med = f"{float(np.median(hit)):g}" if hit else "-"
        each = ", ".join(f"{s}: {h:g}" if math.isfinite(h) else f"{s}: -" for s, h in zip(seeds, hits))
        out.append(f"| {c.label} | {len(seeds)} | {_mean_se(per_cell[c.name])} | {_mean_se(ss)} | "
                   f"{len(hit)} of {len(seeds)} | {med} | {each} |")
    out += ["", "Length changes count every move of the length, the first one from the start posture "
                "(standing) included, as the exact half-cycle map counts them (from 10 deg at rest with "
                "2.5 / 3.5 m: 10 to 90 deg); \"-\": the best genome never reached 90 deg."]
    return "\n".join(out) + "\n"


def plot(plan: SweepPlan, rows: list[dict[str, Any]], path: Path) -> None:
    from ..mpl import pyplot
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(10.5, 5))
    n_cells = len(plan.cells)
    last = _final(rows, plan.generations)
    shown: list[float] = []  # every plotted mean and error bar
    for i, (c, _, _) in enumerate(plan.cells):
        done = {s for (name, s) in last if name == c.name}  # finished runs only, once there are any
        by_gen: dict[int, list[float]] = {}
        for r in rows:
            if r["cell"] == c.name and (not done or r["seed"] in done):
                by_gen.setdefault(r["generation"], []).append(r["best_so_far"])
        if not by_gen:
            continue
        n_seeds = len(done) if done else len({r["seed"] for r in rows if r["cell"] == c.name})
        g = sorted(by_gen)
        m = np.array([np.mean(by_gen[k]) for k in g])
        se = np.array([np.std(by_gen[k], ddof=1) / math.sqrt(len(by_gen[k])) if len(by_gen[k]) > 1 else 0.0
                       for k in g])
        dodge = 0.25 * (i - (n_cells - 1) / 2) / max(n_cells, 1)  # generations apart, so equal cells stay visible
        ax.errorbar(np.array(g) + dodge, m, yerr=se, capsize=2, marker="o", ms=3,
                    label=f"{c.label} (n={n_seeds}{'' if done else ', unfinished'})")
        shown += [float(v) for v in np.abs(m) + se]
    if shown and max(shown) == 0.0:  # matplotlib would span -0.04..0.04 around the zeros
        ax.set_ylim(-0.05, 1.0)
        ax.text(0.5, 0.5, "every run's best fitness so far is 0", transform=ax.transAxes, ha="center",
                va="center", fontsize=9, color="#555555")
    from matplotlib.ticker import MaxNLocator
    gens = max(plan.generations, 1)
    ax.set_xlim(-0.5, gens - 0.5)  # the budget's generations 0..G-1 (one generation: not -0.04..0.04)
    if gens <= 12:
        ax.set_xticks(range(gens))  # MaxNLocator(integer=True) gives fractions on so short an axis
    else:
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("generation (0 = the random start, as stats.csv counts)")
    preset = plan.cells[0][2].fitness if plan.cells else ""
    # two lines: in one, the label was taller than the axes and ran into the title
    ax.set_ylabel(f"best fitness so far, {preset}\n(mean over seeds, error bars sd/sqrt(n))")
    ax.set_title(f"sweep: {plan.algo.upper()} {plan.model}, seeds {plan.seeds[0]}-{plan.seeds[-1]}: each cell's "
                 f"finished runs (n in the legend)", loc="left")  # centred, it began left of the axes
    # beside the axes, so the cells' lines (which converge toward the same ceiling) are never covered
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, title="cell")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    write_atomic(path, buf.getvalue())


def write_summary(plan: SweepPlan, preset: str, reach: dict[tuple[str, int], float] | None = None) -> dict[str, Any]:
    """Write sweep.csv, table.md and sweep.png from the run directories as they are now.

    Every finished run's best genome is replayed once for its length changes to 90 deg; ``reach``
    (cell name, seed) -> that number, kept between calls, saves replaying a run twice.
    """
    from ..evolution.reporting import write_csv
    rows = collect(plan, preset)
    write_csv(plan.out / "sweep.csv", rows)
    last = _final(rows, plan.generations)
    reach = {} if reach is None else reach
    for key in last:
        if key not in reach:
            reach[key] = pumps_to_target(plan.run_dir(next(c for c, _, _ in plan.cells if c.name == key[0]), key[1]))
    table = table_md(plan, rows, reach)
    write_atomic(plan.out / "table.md", table)
    plot(plan, rows, plan.out / "sweep.png")
    return {"rows": len(rows), "finished_runs": len(last), "table": table}
