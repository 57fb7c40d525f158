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
The angle past the bottom jumps from +A to -A across a turning point (just before it the swing still
moves out, just after it moves back), so for events near a turning point its slope against A is +1 or -1
by which side of the turning point they fall on. Beside it each point has its ``cycle_phase_deg``, which
is continuous there: atan2(theta, theta_dot / omega) over the whole cycle, 0 at the bottom going forward,
+90 at the forward extreme, +-180 at the bottom going backward, -90 at the backward extreme (omega from the
recorded half periods), with its own slope against A. Hirata et al.'s people go from about 0 at small
amplitude toward -90 as it grows (a negative slope of the cycle phase).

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
from .body_phase import MIN_DEPTH, body_phase_per_cycle

POST_2007 = ("Post et al. 2007 (18 people from standstill): most energy from rotating the body about the seat, "
             "less from raising the centre of mass; the latter's share grows with amplitude")


def turning_points(rec: Recording) -> tuple[np.ndarray, np.ndarray]:
    """(times s, |theta| rad) of every turning point of the swing (sign change of theta_dot)."""
    thd = np.asarray(rec.theta_dot, dtype=float)
    k = np.nonzero((thd[1:] * thd[:-1] < 0))[0] + 1
    return np.asarray(rec.t)[k], np.abs(np.asarray(rec.theta)[k])


def _unwrap_cycle_phase(points: list[dict[str, Any]]) -> None:
    """Put every point's cycle phase within 180 deg of their circular mean (in place), so a fit is not cut at
    +-180 deg; the mean itself stays in (-180, 180]."""
    ph = np.radians([p["cycle_phase_deg"] for p in points if math.isfinite(p["cycle_phase_deg"])])
    if ph.size == 0:
        return
    mean = math.atan2(float(np.sin(ph).mean()), float(np.cos(ph).mean()))
    for p in points:
        if math.isfinite(p["cycle_phase_deg"]):
            d = (math.radians(p["cycle_phase_deg"]) - mean + math.pi) % (2 * math.pi) - math.pi
            p["cycle_phase_deg"] = math.degrees(mean + d)


def _fit(points: list[dict[str, Any]], key: str) -> tuple[float | None, float | None]:
    """(slope, intercept) of ``key`` against amplitude_deg by least squares; (None, None) with fewer than 3
    finite points or a single amplitude."""
    pts = [p for p in points if math.isfinite(p[key])]
    if len(pts) < 3:
        return None, None
    a = np.array([p["amplitude_deg"] for p in pts])
    y = np.array([p[key] for p in pts])
    if np.ptp(a) == 0:
        return None, None
    slope, intercept = (float(v) for v in np.polyfit(a, y, 1))
    return slope, intercept


def phase_vs_amplitude(rec: Recording, events: Sequence[Any], kind: str | None = None) -> dict[str, Any]:
    """Per event of ``kind`` (default: the rider's ``pump_event``).

    Returns ``kind``; ``event_count``: the events of ``kind`` in the episode (before the pairing below);
    ``points``: list of {t_s, amplitude_deg, angle_past_bottom_deg, phase_deg,
    cycle_phase_deg}, the amplitude being that of the last turning point before the event (the first
    event of a half cycle only, so chatter cannot outweigh the rest); ``slope_deg_per_deg`` and
    ``intercept_deg`` of the least-squares line angle = slope * A + intercept, and
    ``cycle_phase_slope_deg_per_deg`` / ``cycle_phase_intercept_deg`` of the cycle phase's (see the
    module docstring; None with fewer than 3 points or one amplitude); ``body_phase``: the pump posture's
    peak phase per cycle from the motion itself (:func:`.body_phase.body_phase_per_cycle`).
    """
    from .phase import swing_omega
    rider = get_rider(rec.meta.get("model"))
    kind = kind or rider.pump_event
    tt, amp = turning_points(rec)
    omega = swing_omega(rec)
    points, used, count = [], set(), 0
    for e in events:
        if e.kind != kind:
            continue
        count += 1
        i = int(np.searchsorted(tt, e.t, side="right")) - 1
        if i < 0 or i in used:
            continue
        used.add(i)
        points.append({"t_s": float(e.t), "amplitude_deg": math.degrees(float(amp[i])),
                       "angle_past_bottom_deg": math.degrees(e.angle_past_bottom), "phase_deg": float(e.phase_deg),
                       "cycle_phase_deg": (math.degrees(math.atan2(e.theta, e.theta_dot / omega))
                                           if omega > 0 and math.isfinite(omega) else math.nan)})
    _unwrap_cycle_phase(points)
    slope, intercept = _fit(points, "angle_past_bottom_deg")
    cslope, cintercept = _fit(points, "cycle_phase_deg")
    return {"kind": kind, "event_count": count, "points": points,
            "slope_deg_per_deg": slope, "intercept_deg": intercept,
            "cycle_phase_slope_deg_per_deg": cslope, "cycle_phase_intercept_deg": cintercept,
            "body_phase": body_phase_per_cycle(rec),
            "statement": rider.phase_statement.text if rider.phase_statement else "", "post_2007": POST_2007}


PEOPLE_COLOR = "tab:green"
PEOPLE_LABEL = "people (Hirata et al. 2023)"  # the band's legend label
PEOPLE_SCALE = "no amplitude scale given: the band is where, the arrow the direction"


def draw_people_earlier(ax: Any, top: float, lower: Sequence[float] | float) -> None:
    """Hirata et al.'s people on one panel, over its whole amplitude axis 0..``top`` deg: a band from the
    bottom (y = 0, where they lean back at small amplitude) to ``lower`` (the backward extreme: -A in angle
    past the bottom, -90 deg in cycle phase; a scalar, or its values at amplitude 0 and ``top``), and an
    arrow across the whole axis from the band's upper edge toward its lower one. Their statement gives no
    amplitude scale, so the band says where they are, the arrow only the direction."""
    x = np.linspace(0.0, top, 50)
    low = np.interp(x, [0.0, top], np.broadcast_to(np.asarray(lower, dtype=float), (2,)))
    ax.fill_between(x, low, 0.0, color=PEOPLE_COLOR, alpha=0.12, lw=0, label=PEOPLE_LABEL)
    ax.annotate("", xy=(0.98 * top, 0.9 * low[-1]), xytext=(0.02 * top, 0.1 * low[-1]),
                arrowprops=dict(arrowstyle="->", color=PEOPLE_COLOR, lw=1.5))


def _events_axes(ax: Any, data: dict[str, Any], model: str, key: str) -> tuple[np.ndarray, np.ndarray, float,
                                                                              np.ndarray, str]:
    """(amplitudes deg, ``key`` values deg, the x axis' top deg, its ends, the rider's published trend) of the
    points with a finite ``key``; with none, a line on ``ax`` says so, so an empty rider is not read as a
    drawing fault."""
    pts = [p for p in data["points"] if math.isfinite(p.get(key, math.nan))]
    a = np.array([p["amplitude_deg"] for p in pts], dtype=float)
    y = np.array([p[key] for p in pts], dtype=float)
    top = max(float(a.max()) if a.size else 10.0, 10.0) * 1.05
    statement = get_rider(model).phase_statement
    if not pts:
        ax.text(0.5, 0.55, no_events_text(data), transform=ax.transAxes, ha="center", va="center", fontsize=9,
                color="#1f5fbf", zorder=5, bbox=dict(boxstyle="round", fc="white", ec="#1f5fbf"))
    return a, y, top, np.array([0.0, top]), statement.trend if statement else ""


def no_events_text(data: dict[str, Any]) -> str:
    """What the panels say when ``data`` (from :func:`phase_vs_amplitude`) has no point to draw."""
    kind, n = data["kind"], int(data.get("event_count", 0))
    if n == 0:
        return f"this rider: no {kind} events"
    events = f"{n} {kind} event" + ("" if n == 1 else "s")
    if data["points"]:
        return f"this rider: {events}, none with a cycle phase (no half period recorded)"
    return f"this rider: {events}, none after a turning point (no amplitude to plot them against)"


def draw_phase_amplitude(ax: Any, data: dict[str, Any], model: str) -> None:
    """One panel: our events (angle past the bottom vs amplitude) beside the published statements."""
    a, y, top, x, trend = _events_axes(ax, data, model, "angle_past_bottom_deg")
    ax.axhline(0.0, color="tab:green", lw=1.5, label="at the bottom" + (" (exact-map optimum, WRR 1998)"
                                                                       if trend == "bottom" else ""))
    ax.plot(x, -x, color="0.5", ls="--", lw=1, label="at the turning point the swing comes from (angle = -A)")
    if trend == "earlier":
        draw_people_earlier(ax, top, [0.0, -top])
        ax.text(0.98 * top, -0.3 * top, "people: from the bottom toward the turning\npoint the swing comes from as "
                "it grows;\n" + PEOPLE_SCALE.replace(": ", ":\n"), color=PEOPLE_COLOR, fontsize=7, ha="right",
                va="top")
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


def draw_cycle_phase(ax: Any, data: dict[str, Any], model: str) -> None:
    """One panel: our events' cycle phase against amplitude (continuous across turning points)."""
    a, y, top, x, trend = _events_axes(ax, data, model, "cycle_phase_deg")
    for level, text in ((0.0, "bottom, going forward"), (-90.0, "backward extreme"), (90.0, "forward extreme")):
        ax.axhline(level, color="0.6", lw=0.8, ls=":")
        ax.text(top, level, text, fontsize=7, color="0.4", ha="right", va="bottom")
    if trend == "earlier":
        draw_people_earlier(ax, top, -90.0)
        ax.text(0.02 * top, -97.0, "people: from the bottom toward the backward extreme as the swing grows;\n"
                + PEOPLE_SCALE, color=PEOPLE_COLOR, fontsize=7, va="top")
    if a.size:
        ax.scatter(a, y, s=14, color="#1f5fbf", zorder=3, label=f"this rider: {data['kind']} (n = {a.size})")
    if data.get("cycle_phase_slope_deg_per_deg") is not None:
        ax.plot(x, data["cycle_phase_slope_deg_per_deg"] * x + data["cycle_phase_intercept_deg"], color="#1f5fbf",
                lw=1, label=f"fit: slope {data['cycle_phase_slope_deg_per_deg']:+.3f} deg/deg")
    lo = min(-120.0, float(y.min()) - 10 if y.size else -120.0)
    hi = max(120.0, float(y.max()) + 10 if y.size else 120.0)
    ax.set_xlim(0, top)
    ax.set_ylim(lo, hi)
    ax.set_xlabel("amplitude of the turning point before the event, deg")
    ax.set_ylabel(f"cycle phase at {data['kind']}, deg")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="upper left")
    ax.set_title(f"{data['kind']}: phase in the whole cycle", fontsize=9)


def draw_body_phase(ax: Any, data: dict[str, Any], model: str) -> None:
    """One panel: the pump posture's centre and halfway phases per cycle (from the motion) against the cycle's
    amplitude (:mod:`.body_phase`)."""
    bp = data.get("body_phase") or {}
    cyc = bp.get("cycles") or []
    h = int(bp.get("harmonic") or 1)
    words = bp.get("posture_words") or data.get("kind", "")
    fitted = [c for c in cyc if c["fitted"]]
    rest = [c for c in cyc if not c["fitted"]]
    amps = [c["amplitude_deg"] for c in cyc]
    top = max(max(amps) if amps else 10.0, 10.0) * 1.05
    marks = ((0.0, "bottom, going forward"), (-90.0, "backward extreme"), (90.0, "forward extreme"))
    if h == 2:
        marks = ((0.0, "bottom (either way)"), (-90.0, "an extreme"), (90.0, "an extreme"))
    for level, text in marks:
        ax.axhline(level, color="0.6", lw=0.8, ls=":")
        ax.text(top, level, text, fontsize=7, color="0.4", ha="right", va="bottom")
    statement = get_rider(model).phase_statement
    if statement and statement.trend == "earlier":
        draw_people_earlier(ax, top, -90.0)
        ax.text(0.02 * top, -100.0, "people (Hirata et al. 2023): \"lean all the way back\" as the swing passes the\n"
                "bottom at first, \"start leaning back earlier\" (at the backward extreme) as it grows;\n"
                + PEOPLE_SCALE, color=PEOPLE_COLOR, fontsize=7, va="top")
    elif statement and statement.trend == "bottom":
        ax.axhline(45.0, color="tab:green", lw=1.5, label="exact-map optimum (WRR 1998): centre +45")
        ax.axhline(0.0, color="tab:green", lw=1.0, ls="--", label="and halfway up at the bottom (0)")
    for group, filled in ((fitted, True), (rest, False)):
        if not group:
            continue
        a = [c["amplitude_deg"] for c in group]
        kw = dict(color="#1f5fbf") if filled else dict(facecolors="none", edgecolors="#1f5fbf")
        ax.scatter(a, [c["centre_phase_deg"] for c in group], s=14, zorder=3, **kw,
                   label=(f"centre of the time spent {words} (first harmonic), n = {len(group)}" if filled else
                          f"not fitted: the first cycle, or depth < {MIN_DEPTH:g}") if h == 1 or filled else None)
        hw = [(x, c["halfway_phase_deg"]) for x, c in zip(a, group) if c["halfway_phase_deg"] is not None]
        if hw and filled:
            ax.scatter([x for x, _ in hw], [y for _, y in hw], s=16, marker="x", color="#d0730f", zorder=3,
                       label=f"halfway to {words}")
    x = np.array([0.0, top])
    for key, color in (("centre", "#1f5fbf"), ("halfway", "#d0730f")):
        if bp.get(f"{key}_slope_deg_per_deg") is not None:
            ax.plot(x, bp[f"{key}_slope_deg_per_deg"] * x + bp[f"{key}_intercept_deg"], color=color, lw=1,
                    label=f"fit: {key} slope {bp[f'{key}_slope_deg_per_deg']:+.3f} deg/deg")
    if not cyc:
        ax.text(0.5, 0.55, f"this rider: {bp.get('reason') or 'no whole swing cycle to time'}", transform=ax.transAxes,
                ha="center", va="center", fontsize=9, color="#1f5fbf", wrap=True,
                bbox=dict(boxstyle="round", fc="white", ec="#1f5fbf"))
    ys = [c[k] for c in cyc for k in ("centre_phase_deg", "halfway_phase_deg") if c[k] is not None]
    ax.set_xlim(0, top)
    ax.set_ylim(min(-135.0, min(ys) - 10 if ys else -135.0), max(135.0, max(ys) + 10 if ys else 135.0))
    ax.set_xlabel("amplitude of the cycle (largest |theta| in it), deg")
    ax.set_ylabel(f"cycle phase of the {words} posture, deg" + ("" if h == 1 else f" (one of {h} per cycle)"))
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="upper right" if h == 1 else "lower right")
    ax.set_title(f"from the motion: when the body is {words}", fontsize=9)


def plot_phase_amplitude(data: dict[str, Any], model: str, path: str | Path, title: str = "") -> None:
    """pump_phase_amplitude.png: :func:`draw_phase_amplitude`, :func:`draw_cycle_phase` and
    :func:`draw_body_phase` with the published statements as text."""
    from ..mpl import pyplot
    plt = pyplot()
    fig, (ax, ax2, ax3) = plt.subplots(1, 3, figsize=(17, 5.2), layout="constrained")
    draw_phase_amplitude(ax, data, model)
    draw_cycle_phase(ax2, data, model)
    draw_body_phase(ax3, data, model)
    note = (data.get("statement") or "") + "\n" + data.get("post_2007", "")
    fig.text(0.01, 0.005, note, fontsize=6.5, color="0.3", va="bottom", wrap=True)
    fig.get_layout_engine().set(rect=(0, 0.08, 1, 0.92))
    fig.suptitle(title or "pump phase against amplitude", fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)
