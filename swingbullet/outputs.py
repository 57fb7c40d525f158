"""Writing a run's files: atomic JSON, the episode outputs shared by simulate and replay."""

from __future__ import annotations

import json
import logging
import os
from pathlib import Path
from typing import Any

from .plots import plot_angle, plot_energy
from .energy_budget import energy_budget
from .pump_metrics import pumping_metrics
from .recording import Recording, summary

log = logging.getLogger(__name__)


def write_json_atomic(path: str | Path, data: Any) -> None:
    """Write JSON to ``path`` via a temporary file and rename, so a reader never sees half a file."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data, indent=2, default=_default) + "\n")
    os.replace(tmp, path)


def _default(obj: Any) -> Any:
    try:
        import numpy as np
        if isinstance(obj, np.generic):
            return obj.item()
        if isinstance(obj, np.ndarray):
            return obj.tolist()
    except ImportError:  # pragma: no cover
        pass
    return str(obj)


def write_episode(rec: Recording, out: str | Path, extra: dict[str, Any] | None = None,
                  events: list[Any] | None = None) -> dict[str, Any]:
    """Write trajectory.csv, summary.json, angle.png and energy.png into ``out``; returns the summary.

    ``events``: pump events to mark on angle.png (inspection.phase.pump_events).
    summary.json carries ``energy_budget`` (J: swing_energy_gained = muscle_positive_work +
    muscle_negative_work + friction_work + lost_in_stops + integrator_residual, with the PD
    spring / damping split of the muscle work; swingbullet.energy_budget) and ``pumping``
    (efficiency, posture switches, pump angle, power; swingbullet.pump_metrics).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tmp = out / ".trajectory.csv.tmp"
    rec.write_csv(tmp)
    os.replace(tmp, out / "trajectory.csv")
    summ = summary(rec)
    summ["complete"] = rec.ok
    summ["energy_budget"] = energy_budget(rec).as_dict()
    summ["pumping"] = pumping_metrics(rec)
    if extra:
        summ.update(extra)
    write_json_atomic(out / "summary.json", summ)
    if extra and "controller" in extra:
        rec.meta.setdefault("controller", extra["controller"])
    plot_angle(rec, out / "angle.png", events)
    plot_energy(rec, out / "energy.png")
    log.info("wrote %s", out)
    return summ


def log_budget(summ: dict[str, Any]) -> None:
    """Two log lines: where the energy went (J) and how the rider pumped."""
    b, m = summ.get("energy_budget"), summ.get("pumping")
    if b:
        log.info("  energy J: gained %.1f = muscle +%.1f %.1f, friction %.1f, stops %.1f, integrator %.1f "
                 "(PD damping did %.1f of the muscle work)", b["swing_energy_gained_J"],
                 b["muscle_positive_work_J"], b["muscle_negative_work_J"], b["friction_work_J"],
                 b["lost_in_stops_J"], b["integrator_residual_J"], b["pd_damping_work_J"])
    if m:
        def f(x: Any, spec: str = ".3g") -> str:
            return "-" if x is None else format(x, spec)
        pa = m["pump_angle"]
        log.info("  pumping: efficiency %s (ideal bang-bang %s), %s switches per cycle (median %s per half "
                 "cycle), %s at %s +- %s deg past the bottom, %s W mechanical, %s W metabolic, %s J per J gained",
                 f(m["mechanical_efficiency"]), f(m["ideal_bangbang_efficiency"]), f(m["switches_per_cycle"]),
                 f(m["switches_per_half_cycle_median"]), pa["kind"], f(pa["mean_deg"], ".1f"),
                 f(pa["sd_deg"], ".1f"), f(m["mean_mechanical_power_W"], ".0f"),
                 f(m["mean_metabolic_power_W"], ".0f"), f(m["effort_per_joule_gained"]))
