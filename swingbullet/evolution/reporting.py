"""Per-generation statistics (``stats.csv``, ``timing.csv``) and plots (``fitness.png``, ``species.png``).

``stats.csv`` holds only what the seed decides, so one seed gives a
bit-identical file on any evaluator and after a resume; wall-clock numbers go
to ``timing.csv`` beside it.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any

import numpy as np

from ..rundir import write_atomic
from .evaluate import EvalResult

TIMING_COLUMNS = ("generation", "wall_s", "evaluations_per_s")
PERCENTILES = (("min", 0), ("p10", 10), ("p25", 25), ("median", 50), ("p75", 75), ("p90", 90))  # stats.csv

# What each fitness preset is, for the plot's label (evolution.fitness has the definitions).
PRESET_TEXT = {
    "eq70": "eq. 70: (theta_max - theta_0) / n, deg per length change",
    "eq71": "eq. 71: (theta_max - theta_0)^2 / sqrt(n), deg^2 (theta_max capped at 90 deg, n = length changes)",
    "eq73": "eq. 73: A theta_max^2 - per-step effort of eq. 72",
    "eq74": "eq. 74: eq. 73 - hand-foot gap penalty",
    "effort": "effort: A theta_max^2 - model effort - metabolic energy",
}


def generation_row(generation: int, evaluations: int, fitness: dict[int, float],
                   results: dict[int, EvalResult], species: dict[int, int] | None) -> dict[str, Any]:
    """One stats.csv row: best / mean / stdev fitness, best and mean of each term, failures, species."""
    keys = list(fitness)
    f = np.array([fitness[k] for k in keys], dtype=float)
    best = keys[int(np.argmax(f))]
    row: dict[str, Any] = {"generation": generation, "evaluations": evaluations,
                           "best_fitness": float(f.max()), "mean_fitness": float(f.mean()),
                           "stdev_fitness": float(f.std()), "best_genome": best,
                           **{f"{name}_fitness": float(np.percentile(f, q)) for name, q in PERCENTILES},
                           "failures": sum(1 for r in results.values() if not r.ok)}
    ok = [results[k] for k in keys if results[k].ok]  # population order: sums independent of completion order
    br = results[best]
    names = list(br.terms) if br.ok else (list(ok[0].terms) if ok else [])
    for name in names:
        row[f"best_{name}"] = br.terms.get(name, math.nan)
        row[f"mean_{name}"] = float(np.mean([r.terms[name] for r in ok])) if ok else math.nan
    info = list(br.info) if br.ok else (list(ok[0].info) if ok else [])
    for name in info:
        row[f"best_{name}"] = br.info.get(name, math.nan)
    if species is not None:
        row["species"] = len(species)
        row["species_sizes"] = " ".join(f"{sid}:{n}" for sid, n in species.items())
    return row


def _fmt(v: Any) -> str:
    return repr(v) if isinstance(v, float) else str(v)


def write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    """Write rows (columns: the union, in order of first appearance) atomically; floats exact (repr)."""
    cols: list[str] = []
    for r in rows:
        cols += [c for c in r if c not in cols]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for r in rows:
        w.writerow([_fmt(r.get(c, "")) for c in cols])
    write_atomic(path, buf.getvalue())


def plot_fitness(path: Path, rows: list[dict[str, Any]], title: str, preset: str | None = None) -> None:
    """fitness.png: best, median and percentile bands (10-90, 25-75) of fitness per generation.

    Percentiles stay inside the population's range, so a band never crosses a bound the fitness
    cannot (eq. 71 is >= 0). Rows from before the percentile columns existed get the mean only.
    """
    fig = fitness_figure(rows, title, preset)
    _save(fig, path)


def fitness_figure(rows: list[dict[str, Any]], title: str, preset: str | None = None) -> Any:
    """The figure of :func:`plot_fitness` (a matplotlib Figure, not drawn on any screen)."""
    from matplotlib.figure import Figure
    g = np.array([r["generation"] for r in rows])
    col = lambda k: np.array([float(r.get(k, math.nan)) for r in rows])  # noqa: E731
    fig = Figure(figsize=(9, 4.8), layout="constrained")
    ax = fig.subplots()
    if all("p10_fitness" in r for r in rows):
        ax.fill_between(g, col("p10_fitness"), col("p90_fitness"), color="tab:blue", alpha=0.15,
                        label="10th-90th percentile")
        ax.fill_between(g, col("p25_fitness"), col("p75_fitness"), color="tab:blue", alpha=0.3,
                        label="25th-75th percentile")
        ax.plot(g, col("median_fitness"), "-", color="tab:blue", label="median")
    ax.plot(g, col("mean_fitness"), ":", color="0.3", label="mean")
    ax.plot(g, col("best_fitness"), "-o", ms=3, color="tab:red", label="best")
    ax.set_xlabel("generation")
    from matplotlib.ticker import MaxNLocator
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))  # whole generations, also on short runs
    ax.set_ylabel("fitness" + (f" ({preset})" if preset else ""))
    sub = f"\nfitness {PRESET_TEXT.get(preset, preset)}" if preset else ""
    ax.set_title(f"fitness of the population per generation: {title}{sub}", fontsize=10)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return fig


def _species_colours(n: int) -> list[Any]:
    """``n`` distinct colours: tab10, then tab20's light shades, then golden-angle hues."""
    import colorsys

    import matplotlib
    base = [matplotlib.colormaps["tab10"](i) for i in range(10)]
    base += [matplotlib.colormaps["tab20"](2 * i + 1) for i in range(10)]
    if n <= len(base):
        return base[:n]
    return base + [colorsys.hls_to_rgb((i * 0.618034) % 1.0, 0.35 + 0.3 * (i % 3) / 2, 0.75)
                   for i in range(n - len(base))]


def plot_species(path: Path, rows: list[dict[str, Any]]) -> None:
    """species.png: stacked species sizes per generation (NEAT), one distinct colour per species."""
    from ..mpl import pyplot
    plt = pyplot()
    sizes = [dict((int(a), int(b)) for a, b in (t.split(":") for t in r.get("species_sizes", "").split()))
             for r in rows]
    ids = sorted({sid for s in sizes for sid in s})
    g = [r["generation"] for r in rows]
    curves = np.array([[s.get(sid, 0) for s in sizes] for sid in ids]) if ids else np.zeros((1, len(rows)))
    fig, ax = plt.subplots(figsize=(9, 4.8), layout="constrained")
    colours = _species_colours(max(len(ids), 1))
    ax.stackplot(g, curves, colors=colours, labels=[f"species {sid}" for sid in ids] or ["(none)"],
                 edgecolor="white", linewidth=0.3)
    ax.set_xlabel("generation")
    from matplotlib.ticker import MaxNLocator
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))  # whole generations, also on short runs
    ax.set_ylabel("genomes per species (stacked)")
    ax.set_title(f"NEAT speciation: population share of each species ({len(ids)} species over the run)",
                 fontsize=10)
    ax.set_xlim(min(g), max(g)) if len(g) > 1 else None
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, ncol=1 if len(ids) <= 20 else 2)
    _save(fig, path)
    plt.close(fig)


def _save(fig: Any, path: Path) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    write_atomic(path, buf.getvalue())
