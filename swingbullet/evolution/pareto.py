"""The amplitude-effort Pareto front of a sweep over one effort weight (``swingbullet pareto``).

Pure helpers: which points are non-dominated (more amplitude and less effort per
joule is better), which one is the knee, and the CSV and PNG of the sweep. The
*knee* is the non-dominated point nearest the ideal corner (largest amplitude,
least effort per joule) once both axes are scaled to [0, 1] over the points.
"""

from __future__ import annotations

import csv
import math
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Sequence


@dataclass(frozen=True)
class ParetoPoint:
    """One evolved rider of the sweep, measured in its evaluation episode."""
    weight: float  # value of the swept effort weight (unit of that weight)
    seed: int
    run_dir: str
    best_fitness: float  # the evolved fitness (preset units)
    max_amplitude_deg: float  # largest half-cycle amplitude in the evaluation episode, deg
    effort_per_joule: float  # metabolic J per J of swing energy gained (inf if nothing was gained)
    metabolic_J: float
    gained_J: float  # total mechanical energy (swing and rider) at the episode's last instant minus its first, J
    mean_metabolic_power_W: float
    switches_per_half_cycle_median: float
    pump_angle_mean_deg: float
    pump_angle_sd_deg: float
    amplitude_counted_deg: float = math.nan  # max_amplitude_deg up to the config's amplitude cap, deg
    # the like-with-like measure (swingbullet.pump_metrics.effort_to_amplitude): metabolic J per J gained from
    # the start until the swing's amplitude reaches the sweep's common amplitude (the smallest amplitude_counted_deg)
    common_amplitude_deg: float = math.nan
    effort_per_joule_to_common: float = math.nan


def non_dominated(points: Sequence[ParetoPoint]) -> list[bool]:
    """Per point: True if no other point has at least its amplitude and at most its effort, one strictly."""
    out = []
    for p in points:
        dom = any(q.max_amplitude_deg >= p.max_amplitude_deg and q.effort_per_joule <= p.effort_per_joule
                  and (q.max_amplitude_deg > p.max_amplitude_deg or q.effort_per_joule < p.effort_per_joule)
                  for q in points if q is not p)
        out.append(not dom)
    return out


def knee_index(points: Sequence[ParetoPoint]) -> int | None:
    """Index of the knee (see the module docstring); None without a finite point."""
    finite = [i for i, p in enumerate(points) if math.isfinite(p.effort_per_joule)]
    if not finite:
        return None
    front = [i for i, nd in zip(range(len(points)), non_dominated(points)) if nd and i in finite] or finite
    amps = [points[i].max_amplitude_deg for i in finite]
    effs = [points[i].effort_per_joule for i in finite]

    def scaled(v: float, lo: float, hi: float) -> float:
        return (v - lo) / (hi - lo) if hi > lo else 0.0
    a_lo, a_hi, e_lo, e_hi = min(amps), max(amps), min(effs), max(effs)
    return min(front, key=lambda i: math.hypot(1.0 - scaled(points[i].max_amplitude_deg, a_lo, a_hi),
                                               scaled(points[i].effort_per_joule, e_lo, e_hi)))


def write_csv(points: Sequence[ParetoPoint], path: str | Path) -> None:
    """pareto.csv: one row per point, the ParetoPoint fields plus ``non_dominated`` and ``knee``."""
    knee = knee_index(points)
    nd = non_dominated(points)
    names = [f.name for f in fields(ParetoPoint)]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names + ["non_dominated", "knee"])
        for i, p in enumerate(points):
            d = asdict(p)
            w.writerow([f"{d[n]:.9g}" if isinstance(d[n], float) else d[n] for n in names]
                       + [int(nd[i]), int(i == knee)])


NOTE_HEADROOM = 1.35  # y axis top / the largest amplitude when pareto.png has only the no-gain note: points <= 0.74


def plot(points: Sequence[ParetoPoint], path: str | Path, weight_name: str, title: str = "") -> None:
    """pareto.png: final amplitude against effort per joule, one labelled point per run, the knee marked."""
    from ..mpl import pyplot
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 5), layout="constrained")
    knee = knee_index(points)
    nd = non_dominated(points)
    pts = [(p.effort_per_joule, p.max_amplitude_deg) for p in points]
    ax.scatter([x for x, _ in pts], [y for _, y in pts], c=["#1f5fbf" if f else "0.6" for f in nd], s=36, zorder=3)
    front = sorted((pts[i] for i in range(len(points)) if nd[i] and math.isfinite(pts[i][0])))
    if len(front) > 1:
        ax.plot([x for x, _ in front], [y for _, y in front], color="#1f5fbf", lw=1, label="non-dominated")
    labels: dict[tuple[float, float], list[str]] = {}  # points that coincide share one label
    for p, (x, y) in zip(points, pts):
        labels.setdefault((round(x, 6), round(y, 6)), []).append(f"{p.weight:g}")
    for (x, y), weights in labels.items():
        ax.annotate(f"{weight_name}={', '.join(weights)}", (x, y), textcoords="offset points", xytext=(5, 4),
                    fontsize=7)
    matched = [(p.effort_per_joule_to_common, p.amplitude_counted_deg) for p in points
               if math.isfinite(p.effort_per_joule_to_common)]
    if matched:
        ax.scatter([x for x, _ in matched], [y for _, y in matched], marker="s", s=30, facecolors="none",
                   edgecolors="tab:green", zorder=3, label=f"to the common {points[0].common_amplitude_deg:.1f} deg "
                   f"(y: amplitude up to the cap)")
    if knee is not None:
        ax.scatter([pts[knee][0]], [pts[knee][1]], s=160, facecolors="none", edgecolors="tab:red", lw=2, zorder=4,
                   label=f"knee ({weight_name} = {points[knee].weight:g})")
    ax.set_xlabel("effort per joule of swing energy gained (metabolic J / J)")
    ax.set_ylabel("final amplitude, deg")
    ax.set_title(title or f"amplitude against effort, sweep over {weight_name}", fontsize=10)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    if knee is None:  # no finite effort per joule: no x to draw at; the amplitudes as a strip at x = 0.5
        amps = [p.max_amplitude_deg for p in points if math.isfinite(p.max_amplitude_deg)]
        ax.scatter([0.5] * len(amps), amps, color="0.6", s=36, zorder=3)
        ax.set_xlim(0.0, 1.0)
        ax.set_xticks([])
        ax.set_ylim(0.0, max(amps + [1.0]) * NOTE_HEADROOM)  # the points stay below the note
        ax.text(0.5, 0.93, "no rider gained swing energy (at least 1 J): no effort per joule, no knee",
                transform=ax.transAxes, ha="center", va="center")
    fig.savefig(path, dpi=110)
    plt.close(fig)
