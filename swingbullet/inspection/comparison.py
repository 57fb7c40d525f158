"""Several genomes side by side: one row each, amplitude against time and fitness against generation.

Each genome is replayed in its own world (its model and evolution episode;
``duration_s`` / ``theta0_deg`` override all of them alike, so a NEAT and a GA
rider can be set against each other from the same start) with the analysis of
:mod:`.replay`.
"""

from __future__ import annotations

import csv
import io
import logging
import math
from pathlib import Path
from typing import Any

from ..params import load_params
from . import replay as rp
from .genome_view import graph_of
from .source import Genome

log = logging.getLogger(__name__)

COLUMNS = ("label", "algo", "model", "network", "preset", "generation", "fitness_evolved", "fitness_replayed",
           "hidden", "enabled_connections", "max_amplitude_deg", "reference_max_deg", "ratio_to_reference",
           "pump_kind", "pump_events", "pump_angle_mean_deg", "pump_angle_sd_deg", "pump_phase_mean_deg",
           "positive_work_J", "metabolic_J", "model_effort_J")


def _unique_labels(genomes: list[Genome]) -> list[str]:
    labels = [g.label for g in genomes]
    return [f"{lab} #{i + 1}" if labels.count(lab) > 1 else lab for i, lab in enumerate(labels)]


def compare(genomes: list[Genome], duration_s: float | None = None,
            theta0_deg: float | None = None, video_fps: float | None = None) -> list[dict[str, Any]]:
    """One entry per genome: ``row`` (COLUMNS), ``analysis`` (as replay's summary) and the replay itself.

    ``video_fps``: also keep video frames of each genome's episode (entry ``frames``, a render.FrameLog).
    """
    from ..world import SwingWorld
    out = []
    for genome, label in zip(genomes, _unique_labels(genomes)):
        over = rp.genome_overrides(genome)
        if duration_s is not None:
            over["sim.duration"] = duration_s
        if theta0_deg is not None:
            over["sim.theta0_deg"] = theta0_deg
        params = load_params(genome.doc["model"], overrides=over)
        frames = None
        with SwingWorld(params) as world:
            rp.check_fits(genome, world)
            if video_fps is not None:
                from ..render import FrameLog
                frames = FrameLog(world, video_fps)
            replay = rp.run(genome, world, params, frames)
        analysis = rp.analyse(replay)
        out.append({"label": label, "row": _row(label, genome, analysis), "analysis": analysis, "replay": replay,
                    "frames": frames})
        log.info("compared %s", label)
    return out


def _row(label: str, genome: Genome, a: dict[str, Any]) -> dict[str, Any]:
    net = genome.doc["network"]
    counts = net["counts"] if genome.policy is not None else graph_of(genome.doc).counts()
    phase = a["pump_phase"]
    first = next(iter(phase), None)  # the first kind of pump the rider made (stand, lean back, ...)
    st = phase.get(first, {})
    amp = a["amplitude"]
    eff = a["effort"]
    return {
        "label": label, "algo": genome.doc["algo"], "model": genome.doc["model"],
        "network": genome.doc["network"]["kind"], "preset": a["genome"]["fitness_preset"],
        "generation": a["genome"]["generation"], "fitness_evolved": a["genome"]["fitness_evolved"],
        "fitness_replayed": a["fitness_replayed"]["total"] if a["fitness_replayed"] else None,
        "hidden": counts["hidden"], "enabled_connections": counts["enabled"],
        "max_amplitude_deg": amp["max_deg"], "reference_max_deg": amp["reference_max_deg"],
        "ratio_to_reference": amp["ratio_to_reference"],
        "pump_kind": first or "", "pump_events": st.get("count", 0),
        "pump_angle_mean_deg": st.get("angle_past_bottom_mean_deg"),
        "pump_angle_sd_deg": st.get("angle_past_bottom_std_deg"),
        "pump_phase_mean_deg": st.get("phase_mean_deg"),
        "positive_work_J": eff["work_J"]["positive"], "metabolic_J": eff["metabolic_total_J"],
        "model_effort_J": eff["model_effort_J"],
    }


def _fmt(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}" if math.isfinite(v) else str(v)
    return str(v)


def format_table(rows: list[dict[str, Any]]) -> str:
    """The rows as an aligned text table (one genome per row)."""
    cells = [[_fmt(r[c]) for c in COLUMNS] for r in rows]
    widths = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(COLUMNS)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(COLUMNS, widths))]
    lines += ["  ".join(v.ljust(w) for v, w in zip(row, widths)) for row in cells]
    return "\n".join(lines) + "\n"


def rows_csv(rows: list[dict[str, Any]]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(COLUMNS), lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r[k] is None else r[k]) for k in COLUMNS})
    return buf.getvalue()


def read_stats(path: Path | None) -> list[tuple[int, float, float]]:
    """(generation, best fitness, mean fitness) rows of a run's stats.csv (empty when there is none)."""
    if path is None:
        return []
    try:
        with open(path, newline="") as fh:
            return [(int(r["generation"]), float(r["best_fitness"]), float(r["mean_fitness"]))
                    for r in csv.DictReader(fh)]
    except (OSError, KeyError, ValueError) as exc:
        log.warning("cannot read %s (%s): no fitness curve for it", path, exc)
        return []


def plot_comparison(results: list[dict[str, Any]], out: Path) -> None:
    """amplitude.png (half-cycle amplitude against time, references dashed) and fitness.png."""
    from ..mpl import pyplot
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9, 4.5))
    refs_drawn: set[str] = set()
    for i, r in enumerate(results):
        colour = f"C{i % 10}"
        t, a = rp.peaks_with_times(r["replay"].rec)
        ax.plot(t, a, "o-", ms=3, color=colour, label=r["label"])
        ref = r["replay"].reference
        key = f"{r['row']['model']}/{r['replay'].reference_controller}/{r['replay'].params.sim.theta0_deg}"
        if key not in refs_drawn:
            refs_drawn.add(key)
            tr, ar = rp.peaks_with_times(ref)
            ax.plot(tr, ar, "--", color="grey", lw=1, label=f"{r['replay'].reference_controller} ({r['row']['model']})")
    ax.set_xlabel("time, s")
    ax.set_ylabel("amplitude per half cycle, deg")
    ax.set_title("amplitude against time", fontsize=10)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "amplitude.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(9, 4.5))
    for i, r in enumerate(results):
        colour = f"C{i % 10}"
        stats = read_stats(r["replay"].genome.stats_csv)
        if stats:
            ax.plot([s[0] for s in stats], [s[1] for s in stats], "-", color=colour, label=f"{r['label']} best")
            ax.plot([s[0] for s in stats], [s[2] for s in stats], ":", color=colour, label=f"{r['label']} mean")
        else:
            ax.plot([r["row"]["generation"] or 0], [r["row"]["fitness_evolved"] or 0], "o", color=colour,
                    label=f"{r['label']} (no stats.csv)")
    presets = {r["row"]["preset"] for r in results}
    ax.set_xlabel("generation")
    from matplotlib.ticker import MaxNLocator
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))  # whole generations, also on short runs
    ax.set_ylabel("fitness" + ("" if len(presets) == 1 else " (presets differ: scales not comparable)"))
    ax.set_title("fitness against generation: " + ", ".join(sorted(p or "?" for p in presets)), fontsize=10)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "fitness.png", dpi=110)
    plt.close(fig)
