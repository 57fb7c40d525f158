"""A training run's CSV logs: ``learning.csv`` (every training episode) and ``eval.csv`` (every evaluation).

``learning.csv``: steps, episodes, the episode's unscaled return (the preset's fitness), its terms,
amplitude, status, wall time; ``eval.csv`` the same for each deterministic evaluation
(:mod:`.evaluation`), with the time it took to reach the rider's target amplitude. A resumed run
truncates both to the rows its checkpoint counted.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

from ..riders import get_rider


class CsvLog:
    """Append-only CSV with a fixed header; ``truncate(n)`` keeps the first n data rows."""

    def __init__(self, path: Path, header: list[str]) -> None:
        self.path, self.header = path, header
        if not path.is_file():
            with open(path, "w", newline="") as fh:
                csv.writer(fh).writerow(header)

    def rows(self) -> int:
        with open(self.path) as fh:
            return max(0, sum(1 for _ in fh) - 1)

    def truncate(self, n: int) -> None:
        with open(self.path, newline="") as fh:  # keep the csv module's \r\n line ends
            lines = fh.readlines()[:n + 1]
        with open(self.path, "w", newline="") as fh:
            fh.writelines(lines)

    def append(self, row: dict[str, Any]) -> None:
        with open(self.path, "a", newline="") as fh:
            csv.writer(fh).writerow([_fmt(row.get(k, "")) for k in self.header])


def _fmt(v: Any) -> str:
    return f"{v:.10g}" if isinstance(v, float) else str(v)


def open_logs(out: Path, model: str, term_names: list[str]) -> tuple[CsvLog, CsvLog]:
    """``learning.csv`` and ``eval.csv`` in ``out`` (headers written if new), columns for the fitness terms
    ``term_names`` of the ``model`` rider's run."""
    target = int(get_rider(model).target_amplitude_deg)
    learning = CsvLog(out / "learning.csv", ["steps", "episodes", "return"] + term_names +
                      ["amplitude_deg", "status", "wall_s"])
    evals = CsvLog(out / "eval.csv", ["steps", "episodes", "return"] + term_names +
                   ["amplitude_deg", f"t_{target}deg_s", "status", "wall_s"])
    return learning, evals


__all__ = ["CsvLog", "open_logs"]
