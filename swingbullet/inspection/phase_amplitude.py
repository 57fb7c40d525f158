"""Pumping phase against amplitude: does the rider move earlier as the swing grows, as people do?

Per pump event of the rider's main kind (stand-up for the standing rider and the
pendulum, lean-back for the seated rider) we pair the swing angle at the event
(``angle_past_bottom``: 0 at the bottom, negative before it, -A at the turning
point the swing comes from) with the amplitude A of that turning point (the last
one before the event). Published statements to hold this against:

- standing, the exact-map optimum (Wirkus, Rand & Ruina 1998, College Math. J.
  29, 266): stand at the bottom (angle 0) and squat at the extremes, whatever
  the amplitude;
- seated (Hirata et al. 2023, Phys. Rev. E 107, 044203): at small amplitude people
  lean back as the swing passes the bottom going forward, and lean back earlier,
  toward the backward extreme, as the amplitude grows (a negative slope of the
  angle against A, bounded by the extreme, angle = -A);
- Post et al. 2007 (Motor Control 11, 136): 18 people pumping from standstill drew
  most energy from rotating the body about the seat and less from raising the
  centre of mass, the latter's share growing with amplitude (a statement about
  energy sources, noted on the plot, not a phase).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..recording import Recording
from ..riders import get_rider

POST_2007 = ("Post et al. 2007 (18 people from standstill): most energy from rotating the body about the seat, "
             "less from raising the centre of mass; the latter's share grows with amplitude")


def turning_points(rec: Recording) -> tuple[np.ndarray, np.ndarray]:
    """(times s, |theta| rad) of every turning point of the swing (sign change of theta_dot)."""
    thd = np.asarray(rec.theta_dot, dtype=float)
    k = np.nonzero((thd[1:] * thd[:-1] < 0))[0] + 1
    return np.asarray(rec.t)[k], np.abs(np.asarray(rec.theta)[k])


def phase_vs_amplitude(rec: Recording, events: Sequence[Any], kind: str | None = None) -> dict[str, Any]:
    """Per event of ``kind`` (default: the rider's ``pump_event``).

    Returns ``kind``; ``points``: list of {t_s, amplitude_deg, angle_past_bottom_deg, phase_deg}, the
    amplitude being that of the last turning point before the event (the first event of a half cycle
    only, so chatter cannot outweigh the rest); ``slope_deg_per_deg`` and ``intercept_deg`` of the
    least-squares line angle = slope * A + intercept (None with fewer than 3 points or one amplitude).
    """
    rider = get_rider(rec.meta.get("model"))
    kind = kind or rider.pump_event
    tt, amp = turning_points(rec)
    points, used = [], set()
    for e in events:
        if e.kind != kind:
            continue
        i = int(np.searchsorted(tt, e.t, side="right")) - 1
        if i < 0 or i in used:
            continue
        used.add(i)
        points.append({"t_s": float(e.t), "amplitude_deg": math.degrees(float(amp[i])),
                       "angle_past_bottom_deg": math.degrees(e.angle_past_bottom), "phase_deg": float(e.phase_deg)})
    slope = intercept = None
    if len(points) >= 3:
        a = np.array([p["amplitude_deg"] for p in points])
        y = np.array([p["angle_past_bottom_deg"] for p in points])
        if np.ptp(a) > 0:
            slope, intercept = (float(v) for v in np.polyfit(a, y, 1))
    return {"kind": kind, "points": points, "slope_deg_per_deg": slope, "intercept_deg": intercept,
            "statement": rider.phase_statement.text if rider.phase_statement else "", "post_2007": POST_2007}


def draw_phase_amplitude(ax: Any, data: dict[str, Any], model: str) -> None:
    """One panel: our events (angle past the bottom vs amplitude) beside the published statements."""
    pts = data["points"]
    a = np.array([p["amplitude_deg"] for p in pts]) if pts else np.zeros(0)
    y = np.array([p["angle_past_bottom_deg"] for p in pts]) if pts else np.zeros(0)
    top = max(float(a.max()) if a.size else 10.0, 10.0) * 1.05
    x = np.array([0.0, top])
    statement = get_rider(model).phase_statement
    trend = statement.trend if statement else ""
    ax.axhline(0.0, color="tab:green", lw=1.5, label="at the bottom" + (" (exact-map optimum, WRR 1998)"
                                                                       if trend == "bottom" else ""))
    ax.plot(x, -x, color="0.5", ls="--", lw=1, label="at the turning point the swing comes from (angle = -A)")
    if trend == "earlier":
        ax.annotate("", xy=(0.8 * top, -0.45 * top), xytext=(0.1 * top, -0.02 * top),
                    arrowprops=dict(arrowstyle="->", color="tab:green", lw=1.5))
        ax.text(0.45 * top, -0.15 * top, "people: earlier with amplitude\n(Hirata et al. 2023)", color="tab:green",
                fontsize=8, ha="left")
    if a.size:
        ax.scatter(a, y, s=14, color="#1f5fbf", zorder=3, label=f"this rider: {data['kind']} (n = {a.size})")
    if data["slope_deg_per_deg"] is not None:
        ax.plot(x, data["slope_deg_per_deg"] * x + data["intercept_deg"], color="#1f5fbf", lw=1,
                label=f"fit: slope {data['slope_deg_per_deg']:+.3f} deg/deg")
    ax.set_xlim(0, top)
    ax.set_xlabel("amplitude of the turning point before the event, deg")
    ax.set_ylabel(f"swing angle past the bottom at {data['kind']}, deg")
    ax.legend(fontsize=7, loc="lower left")
    ax.set_title(f"{data['kind']} against amplitude", fontsize=9)


def plot_phase_amplitude(data: dict[str, Any], model: str, path: str | Path, title: str = "") -> None:
    """pump_phase_amplitude.png: :func:`draw_phase_amplitude` with the published statements as text."""
    from ..mpl import pyplot
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 5.2), layout="constrained")
    draw_phase_amplitude(ax, data, model)
    note = (data.get("statement") or "") + "\n" + data.get("post_2007", "")
    fig.text(0.01, 0.005, note, fontsize=6.5, color="0.3", va="bottom", wrap=True)
    fig.get_layout_engine().set(rect=(0, 0.08, 1, 0.92))
    fig.suptitle(title or "pump phase against amplitude", fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)
