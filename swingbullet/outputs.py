"""Writing a run's files: atomic JSON, the episode outputs shared by simulate and replay."""

from __future__ import annotations

import json
import logging
import os
from pathlib import Path
from typing import Any

from .plots import plot_angle, plot_energy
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
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tmp = out / ".trajectory.csv.tmp"
    rec.write_csv(tmp)
    os.replace(tmp, out / "trajectory.csv")
    summ = summary(rec)
    summ["complete"] = rec.ok
    if extra:
        summ.update(extra)
    write_json_atomic(out / "summary.json", summ)
    if extra and "controller" in extra:
        rec.meta.setdefault("controller", extra["controller"])
    plot_angle(rec, out / "angle.png", events)
    plot_energy(rec, out / "energy.png")
    log.info("wrote %s", out)
    return summ
