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

from .checkpoint import write_atomic
from .evaluate import EvalResult

TIMING_COLUMNS = ("generation", "wall_s", "evaluations_per_s")


def generation_row(generation: int, evaluations: int, fitness: dict[int, float],
                   results: dict[int, EvalResult], species: dict[int, int] | None) -> dict[str, Any]:
    """One stats.csv row: best / mean / stdev fitness, best and mean of each term, failures, species."""
    keys = list(fitness)
    f = np.array([fitness[k] for k in keys], dtype=float)
    best = keys[int(np.argmax(f))]
    row: dict[str, Any] = {"generation": generation, "evaluations": evaluations,
                           "best_fitness": float(f.max()), "mean_fitness": float(f.mean()),
                           "stdev_fitness": float(f.std()), "best_genome": best,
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


def plot_fitness(path: Path, rows: list[dict[str, Any]], title: str) -> None:
    """fitness.png: best and mean (+- stdev) fitness per generation."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    g = [r["generation"] for r in rows]
    best = np.array([r["best_fitness"] for r in rows])
    mean = np.array([r["mean_fitness"] for r in rows])
    sd = np.array([r["stdev_fitness"] for r in rows])
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(g, best, "-o", ms=3, label="best")
    ax.plot(g, mean, "-", label="mean")
    ax.fill_between(g, mean - sd, mean + sd, alpha=0.25, label="mean +- stdev")
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness")
    ax.set_title(title)
    ax.legend()
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)


def plot_species(path: Path, rows: list[dict[str, Any]]) -> None:
    """species.png: stacked species sizes per generation (NEAT)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    sizes = [dict((int(a), int(b)) for a, b in (t.split(":") for t in r.get("species_sizes", "").split()))
             for r in rows]
    ids = sorted({sid for s in sizes for sid in s})
    g = [r["generation"] for r in rows]
    curves = np.array([[s.get(sid, 0) for s in sizes] for sid in ids]) if ids else np.zeros((1, len(rows)))
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.stackplot(g, curves)
    ax.set_xlabel("generation")
    ax.set_ylabel("genomes per species")
    ax.set_title("speciation")
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)


def _save(fig: Any, path: Path) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    write_atomic(path, buf.getvalue())
