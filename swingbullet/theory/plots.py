"""PNG plots of a model trajectory, the figures the report showed (figs 7-25).

Uses the non-interactive Agg backend; each function writes files and returns their paths.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .base import Trajectory
from ..mpl import pyplot

plt = pyplot()

_DPI = 110  # output resolution, dots per inch


def _drive_label(tr: Trajectory) -> str:
    unit = "deg" if tr.drive_unit == "rad" else tr.drive_unit
    return f"{tr.drive_name.replace('_', ' ')} ({unit})"


def plot_trajectory(tr: Trajectory, out_dir: str | Path) -> list[Path]:
    """Write angle_velocity.png, energy.png, drive_overlay.png and power.png into ``out_dir``.

    - angle_velocity: theta (deg) and theta_dot (rad/s) against time (report figs 7, 8, 11-13);
    - energy: total mechanical energy against time (figs 9, 14, 15b, 17b, 22, 24);
    - drive_overlay: theta with the driven length / body angle (and body torque) overlaid
      (figs 15a, 16, 17a, 21, 23);
    - power: dE/dt and the actuator's power against time (fig. 25).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    title = tr.model

    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(tr.t, np.degrees(tr.theta), label="theta (deg)")
    if "theta2_rad" in tr.extra:
        ax.plot(tr.t, np.degrees(tr.extra["theta2_rad"]), label="theta2, rider rod (deg)", lw=0.8)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("angle (deg)")
    ax2 = ax.twinx()
    ax2.plot(tr.t, tr.theta_dot, color="tab:red", lw=0.8, label="theta_dot (rad/s)")
    ax2.set_ylabel("angular velocity (rad/s)")
    _legend(ax, ax2)
    ax.set_title(f"{title}: angle and angular velocity")
    paths.append(_save(fig, out / "angle_velocity.png"))

    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(tr.t, tr.energy)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("energy (J)")
    ax.set_title(f"{title}: total mechanical energy")
    paths.append(_save(fig, out / "energy.png"))

    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(tr.t, np.degrees(tr.theta), label="theta (deg)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("angle (deg)")
    ax2 = ax.twinx()
    drive = np.degrees(tr.drive) if tr.drive_unit == "rad" else tr.drive
    unit = "deg" if tr.drive_unit == "rad" else tr.drive_unit
    ax2.plot(tr.t, drive, color="tab:green", lw=0.9, label=f"{tr.drive_name.replace('_', ' ')} ({unit})")
    ax2.set_ylabel(f"{tr.drive_name.replace('_', ' ')} ({unit})")
    for key in ("body_torque_Nm", "alpha_torque_Nm"):
        if key in tr.extra:
            ax3 = ax.twinx()
            ax3.spines["right"].set_position(("axes", 1.12))
            ax3.plot(tr.t, tr.extra[key], color="tab:purple", lw=0.7, label="body torque (N m)")
            ax3.set_ylabel("torque (N m)")
            _legend(ax, ax2, ax3)
            break
    else:
        _legend(ax, ax2)
    ax.set_title(f"{title}: angle with {_drive_label(tr)} overlaid")
    paths.append(_save(fig, out / "drive_overlay.png"))

    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(tr.t, np.gradient(tr.energy, tr.t), label="dE/dt (W)")
    ax.plot(tr.t, tr.drive_power, lw=0.8, ls="--", label="actuator power (W)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("power (W)")
    ax.legend(loc="upper right")
    ax.set_title(f"{title}: rate of change of energy")
    paths.append(_save(fig, out / "power.png"))
    return paths


def _legend(*axes) -> None:
    handles, labels = [], []
    for a in axes:
        h, lab = a.get_legend_handles_labels()
        handles += h
        labels += lab
    axes[0].legend(handles, labels, loc="upper left", fontsize=8)


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=_DPI)
    plt.close(fig)
    return path
