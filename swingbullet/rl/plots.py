"""learning.png: training returns and deterministic evaluations against environment steps."""

from __future__ import annotations

import csv
from pathlib import Path


def _read(path: Path) -> dict[str, list[float]]:
    if not path.is_file():
        return {}
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    out: dict[str, list[float]] = {}
    for key in ("steps", "return", "amplitude_deg"):
        out[key] = [float(r[key]) for r in rows if r.get(key) not in (None, "")]
    return out


def plot_learning(run_dir: Path) -> Path:
    """Write ``learning.png`` (return and amplitude per episode, evaluations as lines) beside the CSVs."""
    from ..mpl import pyplot
    plt = pyplot()
    train, ev = _read(run_dir / "learning.csv"), _read(run_dir / "eval.csv")
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for ax, key, label in ((ax1, "return", "return (= fitness)"), (ax2, "amplitude_deg", "amplitude, deg")):
        if train.get(key):
            ax.plot(train["steps"], train[key], ".", ms=3, alpha=0.5, label="training episodes")
        if ev.get(key):
            ax.plot(ev["steps"], ev[key], "o-", label="deterministic evaluation")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    ax1.legend(loc="best", fontsize=8)
    ax2.set_xlabel("environment steps")
    fig.tight_layout()
    path = run_dir / "learning.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
