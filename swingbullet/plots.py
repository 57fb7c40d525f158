"""Plots of a recorded episode (matplotlib, Agg backend: no display needed).

``angle.png``: the swing angle against time with the pump events marked, and
the body's joint positions. ``energy.png``: the energy budget, every term
cumulative from t = 0 so that the gained energy is the sum of the terms:

    E(t) - E(0) = muscle work + friction work + [other terms the recording
                  provides] + residual

The residual is whatever the listed terms do not explain (inelastic joint
stops, the integrator); it is drawn so the budget always closes.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np

from .recording import Recording
from .mpl import pyplot

plt = pyplot()

DPI = 110  # dots per inch of every PNG

# Extra per-step work arrays a recording may carry, (attribute, legend label, colour). Each is
# (T,) or (T, J), J per step, and joins the budget when present and not all zero.
OPTIONAL_TERMS: tuple[tuple[str, str, str], ...] = (
    ("stop_work", "joint stops (impacts, holding at a limit)", "tab:purple"),
    ("damping_work", "muscle damping (PD kd part)", "tab:olive"),
    ("pivot_friction_work", "pivot friction", "tab:brown"),
    ("joint_friction_work", "joint friction", "tab:pink"),
)


def _title(rec: Recording, what: str) -> str:
    model = rec.meta.get("model", "")
    ctrl = rec.meta.get("controller")
    head = f"{model} / {ctrl}" if ctrl else model
    return f"{head}: {what}" + ("" if rec.ok else f" (stopped early: {rec.status})")


def pump_times(rec: Recording) -> tuple[np.ndarray, np.ndarray]:
    """(up times s, down times s) of the first action channel's switches (the summary's ``pumps``).

    "Up" is a switch to a positive action (stand / longer joint target), "down" to a negative one.
    """
    if rec.action.size == 0 or len(rec.t) < 2:
        return np.zeros(0), np.zeros(0)
    s = np.sign(np.asarray(rec.action)[:, 0])
    up, down, last = [], [], 0.0
    for k, v in enumerate(s):
        if v == 0:
            continue
        if last != 0 and v != last:
            (up if v > 0 else down).append(rec.t[min(k + 1, len(rec.t) - 1)])
        last = v
    return np.asarray(up), np.asarray(down)


def plot_angle(rec: Recording, path: str | Path, events: Sequence[Any] | None = None) -> None:
    """angle.png: swing angle against time with pump events marked (top), joint positions (bottom).

    ``events``: pump events with ``t`` (s), ``theta`` (rad) and ``kind`` (e.g. inspection.phase.PumpEvent);
    without them, the switches of the first action channel are marked.
    """
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True, layout="constrained")
    _draw_angle(rec, ax1, ax2, events)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def figure_recording(rec: Recording, events: Sequence[Any] | None = None) -> Any:
    """One matplotlib Figure of an episode (for notebooks): angle and events, joints, energy budget."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(10, 9.5), layout="constrained")
    ax1, ax2, ax3 = fig.subplots(3, 1, sharex=True)
    _draw_angle(rec, ax1, ax2, events)
    _draw_energy(rec, ax3)
    ax2.set_xlabel("")
    return fig


def _draw_angle(rec: Recording, ax1: Any, ax2: Any, events: Sequence[Any] | None) -> None:
    deg = np.degrees(rec.theta)
    ax1.plot(rec.t, deg, lw=1.0, color="tab:blue", label="swing angle")
    ax1.axhline(0, color="0.7", lw=0.5)
    markers = ["^", "v", "s", "D", "o", "P"]
    colours = ["tab:green", "tab:red", "tab:orange", "tab:purple", "tab:brown", "tab:cyan"]
    fixed = {"stand": ("^", "tab:green"), "squat": ("v", "tab:red")}
    if events:
        kinds = list(dict.fromkeys(e.kind for e in events))
        for i, kind in enumerate(kinds):
            ev = [e for e in events if e.kind == kind]
            m, c = fixed.get(kind, (markers[i % 6], colours[i % 6]))
            ax1.plot([e.t for e in ev], np.degrees([e.theta for e in ev]), m, ms=5,
                     color=c, label=f"{kind} ({len(ev)})", ls="none")
    else:
        up, down = pump_times(rec)
        name = rec.joint_names[0] if rec.joint_names else "action"
        for times, m, c, lab in ((up, "^", "tab:green", f"{name} up"), (down, "v", "tab:red", f"{name} down")):
            if times.size:
                ax1.plot(times, np.interp(times, rec.t, deg), m, ms=5, color=c, ls="none",
                         label=f"{lab} ({times.size})")
    ax1.set_ylabel("swing angle theta, deg")
    ax1.set_title(_title(rec, "swing angle and pump events"))
    ax1.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, title="events (count)",
               title_fontsize=8)
    for j, (name, unit) in enumerate(zip(rec.joint_names, rec.joint_units)):
        y = rec.q[:, j] if unit == "m" else np.degrees(rec.q[:, j])
        ax2.plot(rec.t, y, lw=1.0, label=f"{name} ({'m' if unit == 'm' else 'deg'})")
    ax2.set_xlabel("time, s")
    units = set(rec.joint_units)
    ax2.set_ylabel("joint position, " + ("m" if units == {"m"} else "deg" if units == {"rad"} else "deg or m"))
    ax2.set_title("actuated joints (the rider's posture)", fontsize=10)
    if rec.joint_names:
        ax2.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)


def _cumulative(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.ndim == 2:
        x = x.sum(axis=1)
    return np.nan_to_num(x).cumsum()


def energy_budget(rec: Recording) -> dict[str, tuple[np.ndarray, str, str]]:
    """The cumulative energy-budget terms of ``rec``: name -> ((T,) J, legend label, colour).

    Always "gained" (E(t) - E(0)), "muscle work" and "residual"; friction and any of
    :data:`OPTIONAL_TERMS` the recording carries. ``gained == sum(other terms) + residual``.
    """
    e = np.asarray(rec.energy, dtype=float)
    gained = e - e[0] if e.size else e
    terms: dict[str, tuple[np.ndarray, str, str]] = {
        "gained": (gained, "energy gained, E(t) - E(0)", "black"),
        "muscle": (_cumulative(rec.work), "muscle work (all actuated joints)", "tab:green"),
    }
    if np.any(rec.friction_work):
        terms["friction"] = (_cumulative(rec.friction_work), "friction work (pivot and joints)", "tab:brown")
    for attr, label, colour in OPTIONAL_TERMS:
        val = getattr(rec, attr, None)
        if val is not None and len(val) == len(rec.t) and np.any(val):
            terms[attr] = (_cumulative(val), label, colour)
    explained = sum(v[0] for k, v in terms.items() if k != "gained")
    listed = {k for k in terms if k != "gained"}
    what = "inelastic joint stops, integrator" if "stop_work" not in listed else "integrator"
    terms["residual"] = (gained - explained, f"residual ({what})", "0.5")
    return terms


def plot_energy(rec: Recording, path: str | Path) -> None:
    """energy.png: the energy budget (see the module docstring), J, against time."""
    fig, ax = plt.subplots(figsize=(10, 4.8), layout="constrained")
    _draw_energy(rec, ax)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def _draw_energy(rec: Recording, ax: Any) -> None:
    terms = energy_budget(rec)
    for name, (y, label, colour) in terms.items():
        style = {"gained": dict(lw=2.0), "residual": dict(lw=1.0, ls=":")}.get(name, dict(lw=1.2, ls="--"))
        ax.plot(rec.t, y, color=colour, label=f"{label}: {y[-1]:+.1f} J" if len(y) else label, **style)
    ax.axhline(0, color="0.8", lw=0.5)
    ax.set_xlabel("time, s")
    ax.set_ylabel("energy since t = 0, J")
    e0 = float(rec.energy[0]) if len(rec.energy) else 0.0
    ax.set_title(_title(rec, "energy budget, gained = sum of the terms below"))
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, title="cumulative, J (value at the end)",
              title_fontsize=8)
    ax.text(1.01, 0.0, f"E(0) = {e0:.1f} J: kinetic +\ngravitational energy with\nzero at the ground (z = 0),"
            f"\nnot at the resting swing", transform=ax.transAxes, fontsize=8, va="bottom", color="0.3")
