"""Pump-phase analysis: where in the swing the rider stands up and squats (the report's figure 42).

A *channel* is one way of pumping, measured on the action: the projection of
the action onto the line from a low posture to a high one (0 at the low
posture, 1 at the high one). Each rider names its channels
(:meth:`swingbullet.riders.Rider.pump_channels`):

- pendulum and standing: one channel, squat (0) -> stand (1) (pendulum: the
  length joint only; standing: every joint the two postures differ in);
- seated: two channels, the hip (lean back 0 -> sit up 1) and the knee
  (legs out 0 -> tuck 1).

An *event* is the control step at which the projection crosses to the other
side of 1/2 from the previous control step's (so the move from the start posture to the first
action is not an event: :func:`moves_from_start` counts it; eq. 70/71's n counts the same way) (with a Schmitt trigger of +-``HYSTERESIS``, so a network hovering
at 1/2 does not count as pumping at 60 Hz). At each event we record the swing
angle theta and rate the controller saw when it decided, and:

- ``angle_past_bottom`` = theta * sign(theta_dot), rad: 0 at the bottom,
  positive after passing it, negative before (the same on the forward and the
  backward swing, so a rider who stands 5 deg late every time gives one peak
  at +5 deg rather than two at +-5 deg);
- ``phase`` in degrees of the half cycle: atan2(theta, theta_dot / omega)
  folded onto 180 deg: 0 at the bottom, 90 at a turning point (omega from the
  recorded half periods). Means and spreads of the phase are circular.

For every event kind with at least ``MIN_FIT_EVENTS`` events a histogram of
``angle_past_bottom`` gets a Gaussian fit
A exp(-(x - mu)^2 / 2 sigma^2) (scipy ``curve_fit``, with 1-sigma errors from
its covariance), as in the seed, beside the plain sample mean and standard
deviation.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..recording import Recording
from ..riders import Channel

HYSTERESIS = 0.1  # half-width of the Schmitt trigger around 1/2 of the posture line (dimensionless)
MIN_FIT_EVENTS = 10  # fewer events than this: no Gaussian fit (sample statistics only)
_DEFAULT_OMEGA = 2.0  # rad/s: used for the phase when the swing never crossed the bottom twice


@dataclass(frozen=True)
class PumpEvent:
    t: float  # s
    kind: str  # "stand", "squat", "lean back", ...
    channel: str
    theta: float  # rad, when the controller decided
    theta_dot: float  # rad/s
    angle_past_bottom: float  # rad
    phase_deg: float  # deg of the half cycle, in [0, 180): 0 bottom, 90 turning point


def channels_for(world: Any) -> list[Channel]:
    """The pumping channels of a world's rider (``rider.pump_channels``; see the module docstring)."""
    return world.rider.pump_channels(world)


def swing_omega(rec: Recording) -> float:
    """Angular frequency of the swing, rad/s: pi / median half period between bottom crossings."""
    th = rec.theta
    s = np.sign(th)
    idx = np.nonzero((s[1:] != s[:-1]) & (s[1:] != 0))[0]
    if idx.size >= 2:
        half = float(np.median(np.diff(rec.t[idx])))
        if half > 0:
            return math.pi / half
    return _DEFAULT_OMEGA


def _phase_deg(theta: float, theta_dot: float, omega: float) -> float:
    return math.degrees(math.atan2(theta, theta_dot / omega)) % 180.0


def pump_events(rec: Recording, channels: list[Channel]) -> list[PumpEvent]:
    """Every crossing of every channel, in time order."""
    omega = swing_omega(rec)
    events: list[PumpEvent] = []
    n = len(rec.t) - (0 if rec.ok else 1)  # a blown-up run's last row has no action
    for ch in channels:
        lev = ch.level(rec.action[:n])
        if lev.size == 0:
            continue
        high = bool(lev[0] >= 0.5)
        for k in range(1, lev.size):
            if high and lev[k] < 0.5 - HYSTERESIS:
                high, kind = False, ch.down
            elif not high and lev[k] > 0.5 + HYSTERESIS:
                high, kind = True, ch.up
            else:
                continue
            th, thd = float(rec.theta[k]), float(rec.theta_dot[k])
            events.append(PumpEvent(float(rec.t[k]), kind, ch.name, th, thd, th * (1.0 if thd >= 0 else -1.0),
                                    _phase_deg(th, thd, omega)))
    events.sort(key=lambda e: e.t)
    return events


def moves_from_start(rec: Recording, channels: list[Channel], start_action: np.ndarray) -> int:
    """How many channels' first action left the start posture (``SwingWorld.start_action``) across 1/2
    (with :func:`pump_events`' hysteresis): the moves :func:`pump_events` does not list, which
    :func:`swingbullet.recording.count_length_moves` and the exact half-cycle map count.
    ``len(pump_events(...)) + moves_from_start(...)`` is every posture change of the episode."""
    if len(rec.action) == 0:
        return 0
    start = np.asarray(start_action, dtype=float).reshape(1, -1)
    moves = 0
    for ch in channels:
        s0, a0 = float(ch.level(start)[0]), float(ch.level(rec.action[:1])[0])
        moves += (a0 < 0.5 - HYSTERESIS) if s0 >= 0.5 else (a0 > 0.5 + HYSTERESIS)
    return int(moves)


def _gaussian(x: np.ndarray, a: float, mu: float, sigma: float) -> np.ndarray:
    return a * np.exp(-(x - mu) ** 2 / (2.0 * sigma ** 2))


def gaussian_fit(values: np.ndarray) -> dict[str, Any] | None:
    """Histogram of ``values`` and the fit of A exp(-(x-mu)^2/2 sigma^2): A, mu, sigma and their errors."""
    v = np.asarray(values, dtype=float)
    if v.size < MIN_FIT_EVENTS:
        return None
    from scipy.optimize import OptimizeWarning, curve_fit
    spread = float(v.std())
    edges = np.histogram_bin_edges(v, bins=max(5, min(30, v.size // 2)))
    if spread == 0.0:
        edges = np.linspace(v[0] - 1e-3, v[0] + 1e-3, 6)
    counts, edges = np.histogram(v, bins=edges)
    centres = 0.5 * (edges[1:] + edges[:-1])
    width = float(edges[1] - edges[0])
    p0 = (float(counts.max()), float(v.mean()), max(spread, width / 2))
    hist = {"counts": counts.tolist(), "edges": edges.tolist()}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OptimizeWarning)
            popt, pcov = curve_fit(_gaussian, centres, counts.astype(float), p0=p0, maxfev=5000)
        err = np.sqrt(np.diag(pcov))
        ok = bool(np.all(np.isfinite(popt)) and np.all(np.isfinite(err)) and abs(popt[2]) > 0)
        # a fit that disagrees with the data it was fitted to (peak far outside the histogram, a
        # centre far from the sample mean) is worse than none: fall back to the moments below
        ok = (ok and popt[0] <= 2.0 * counts.max() and abs(popt[1] - v.mean()) <= 2.0 * spread + width
              and abs(popt[2]) <= 1.5 * spread + width)
    except (RuntimeError, ValueError):
        ok = False
    if ok:
        return {"method": "histogram least squares", "A": float(popt[0]), "mu": float(popt[1]),
                "sigma": float(abs(popt[2])), "A_err": float(err[0]), "mu_err": float(err[1]),
                "sigma_err": float(err[2]), **hist}
    # The histogram is not bell-shaped enough to fit (few events, or one-sided): the maximum-likelihood
    # Gaussian (sample moments) instead, with its standard errors.
    n = v.size
    sigma = max(spread, width / 2)
    return {"method": "moments (histogram fit did not converge)", "A": n * width / (math.sqrt(2 * math.pi) * sigma),
            "mu": float(v.mean()), "sigma": sigma, "A_err": None, "mu_err": sigma / math.sqrt(n),
            "sigma_err": sigma / math.sqrt(2 * n), **hist}


def _circular(deg: np.ndarray) -> tuple[float, float]:
    """Circular mean and standard deviation of angles with period 180 deg (deg)."""
    a = np.radians(np.asarray(deg) * 2.0)
    c, s = float(np.cos(a).mean()), float(np.sin(a).mean())
    r = min(math.hypot(c, s), 1.0)
    mean = math.degrees(math.atan2(s, c)) / 2.0 % 180.0
    std = math.degrees(math.sqrt(max(-2.0 * math.log(r), 0.0))) / 2.0 if r > 0 else math.inf
    return mean, std


def analyse(events: list[PumpEvent]) -> dict[str, Any]:
    """Per event kind: count, sample and fitted statistics of the angle past the bottom (deg), phase (deg)."""
    out: dict[str, Any] = {}
    for kind in dict.fromkeys(e.kind for e in events):
        ev = [e for e in events if e.kind == kind]
        ang = np.degrees([e.angle_past_bottom for e in ev])
        theta = np.degrees([e.theta for e in ev])
        pmean, pstd = _circular(np.array([e.phase_deg for e in ev]))
        fit = gaussian_fit(ang)
        out[kind] = {
            "count": len(ev), "channel": ev[0].channel,
            "angle_past_bottom_mean_deg": float(ang.mean()), "angle_past_bottom_std_deg": float(ang.std()),
            "theta_mean_deg": float(theta.mean()), "abs_theta_mean_deg": float(np.abs(theta).mean()),
            "phase_mean_deg": pmean, "phase_std_deg": pstd,
            "fit_deg": fit,
        }
    return out


def events_table(events: list[PumpEvent]) -> list[dict[str, Any]]:
    return [asdict(e) for e in events]


def plot_phase(events: list[PumpEvent], stats: dict[str, Any], path: str | Path, title: str = "") -> None:
    """pump_phase.png: per event kind (one column each), the histogram of the swing angle past the
    bottom at the decision (with a Gaussian fit when there are ``MIN_FIT_EVENTS`` events or more) and
    the histogram of the phase in the half cycle."""
    from ..mpl import pyplot
    plt = pyplot()
    kinds = list(stats) or ["(no pumps)"]
    fig, axes = plt.subplots(2, len(kinds), figsize=(max(5.0 * len(kinds), 6.0), 7.0), squeeze=False,
                             layout="constrained")
    for j, kind in enumerate(kinds):
        ax, axp = axes[0, j], axes[1, j]
        st = stats.get(kind)
        if st is None:
            ax.text(0.5, 0.5, "no pump events", ha="center", transform=ax.transAxes)
            ax.set_axis_off()
            axp.set_axis_off()
            continue
        ang = np.degrees([e.angle_past_bottom for e in events if e.kind == kind])
        fit = st["fit_deg"]
        edges = fit["edges"] if fit else max(3, min(15, len(ang)))
        counts, _, _ = ax.hist(ang, bins=edges, color="#7fa7d9", edgecolor="black",
                               label=f"events, mean {st['angle_past_bottom_mean_deg']:.2f} "
                                     f"sd {st['angle_past_bottom_std_deg']:.2f} deg")
        top = max(float(np.max(counts)), 1.0)
        if fit and fit["mu"] is not None:
            x = np.linspace(min(fit["edges"]), max(fit["edges"]), 200)
            ax.plot(x, _gaussian(x, fit["A"], fit["mu"], fit["sigma"]), "r-",
                    label=f"Gaussian fit ({fit['method'].split(' (')[0]}): mu {fit['mu']:.2f}, "
                          f"sigma {fit['sigma']:.2f} deg")
            note = ""
        else:
            note = f"\n(no Gaussian fit: {st['count']} events, a fit needs {MIN_FIT_EVENTS})"
        ax.set_ylim(0, top * 1.35)  # the bars set the scale, room above them for the legend
        ax.set_title(f"{kind}: {st['count']} events{note}", fontsize=10)
        ax.set_xlabel("swing angle past the bottom, deg\n(+ after the bottom, - before it)")
        ax.set_ylabel("events")
        ax.legend(fontsize=7, loc="upper left")
        ph = [e.phase_deg for e in events if e.kind == kind]
        axp.hist(ph, bins=np.linspace(0, 180, 37), color="#f0b27a", edgecolor="black")
        axp.set_xlim(0, 180)
        axp.set_xticks([0, 45, 90, 135, 180])
        axp.set_xlabel("phase in the half cycle, deg\n(0 bottom, 90 turning point)")
        axp.set_ylabel("events")
        axp.set_title(f"phase {st['phase_mean_deg']:.1f} +- {st['phase_std_deg']:.1f} deg (circular mean, sd)",
                      fontsize=10)
    fig.suptitle(title or "pump phase: where in the swing the rider decides", fontsize=11)
    fig.savefig(path, dpi=110)
    plt.close(fig)
