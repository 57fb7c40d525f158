"""Plots of a recorded episode (matplotlib, Agg backend: no display needed)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .recording import Recording  # noqa: E402


def plot_angle(rec: Recording, path: str | Path) -> None:
    """Swing angle against time (top) and the body's joint positions (bottom)."""
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    ax1.plot(rec.t, np.degrees(rec.theta), lw=1.0, color="tab:blue")
    ax1.set_ylabel("swing angle theta (deg)")
    ax1.axhline(0, color="0.7", lw=0.5)
    ax1.set_title(f"{rec.meta.get('model', '')}: swing angle" + ("" if rec.ok else f" ({rec.status})"))
    for j, (name, unit) in enumerate(zip(rec.joint_names, rec.joint_units)):
        y = rec.q[:, j] if unit == "m" else np.degrees(rec.q[:, j])
        ax2.plot(rec.t, y, lw=1.0, label=f"{name} ({'m' if unit == 'm' else 'deg'})")
    ax2.set_xlabel("time (s)")
    ax2.set_ylabel("joint position")
    if rec.joint_names:
        ax2.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_energy(rec: Recording, path: str | Path) -> None:
    """Total energy, cumulative actuator and friction work, and the balance error, against time."""
    fig, ax = plt.subplots(figsize=(9, 4.5))
    e0 = rec.energy[0] if len(rec.energy) else 0.0
    ax.plot(rec.t, rec.energy - e0, label="energy change E(t) - E(0)", color="tab:red")
    ax.plot(rec.t, rec.work.sum(axis=1).cumsum(), label="actuator work", color="tab:green", ls="--")
    if np.any(rec.friction_work):
        ax.plot(rec.t, rec.friction_work.cumsum(), label="friction work", color="tab:brown", ls=":")
    ax.plot(rec.t, rec.energy_balance_error(), label="E - E0 - work (stops, integrator)", color="0.4", lw=0.8)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("J")
    ax.set_title(f"{rec.meta.get('model', '')}: energy (E(0) = {e0:.1f} J)")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
