"""Which lean timing pumps the seated model best at each amplitude, timed as people's is (issue 12, Hirata et al.).

For each start angle, the smooth phase-following rider of ``tools/seated_smooth_pump.py`` is run with each phase
knob phi of ``--phis`` for ``--duration`` s from that angle. Its command is lean = tanh(g sin(psi + phi)) between the
upright and lean postures, psi the swing's phase (theta / max |theta| = sin psi, theta_dot / max |theta_dot| = cos
psi): phi = 270 asks to be most leaned back at psi = 0, the bottom going forward, and a knob 30 deg larger asks for
it 30 deg earlier; small gains g lean smoothly, large ones (4 and up) nearly switch. Its timing is read from the
motion with ``swingbullet.inspection.body_phase``: the centre of the time spent leaned back (first harmonic; 0 at
the bottom going forward, -90 at the backward extreme) and where the lean is half done, and its pumping is the
swing energy gained per cycle (J), each from one backward extreme to the next. A cycle counts when
``body_phase`` fits it (not the first, which holds the move from the start posture, nor one in which the body
hardly moves) and its amplitude lies in the start angle's amplitude bin: the amplitudes of the best knob's
counted cycles, widened by ``BIN_TOL`` either side, so that every knob of a start angle is compared at the same
amplitudes (the swing grows or decays over a run, by up to 40 % per cycle from 5 deg, and a knob that never
reaches the bin is left out, not averaged in at a smaller amplitude). Per start angle it prints the timing that
gains most (the centre refined by a parabola through the best knob and its neighbours), where that lean is
half done, and the range of centres that gain at least half as much; at the end the slopes of the best centre
and halfway phases against amplitude. About 40 s per gain with the defaults.

    python tools/seated_phase_scan.py --theta0 5,10,20,30,45,60 --gain 1.25
    python tools/seated_phase_scan.py --theta0 10,45 --gain 4 --param sim.physics_hz=3840   # converged?
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:  # tools/toolargs.py, also when a test imports this file
    sys.path.insert(0, _HERE)
from toolargs import ToolParser, number, numbers, returns_code  # noqa: E402

DEFAULT_PHIS = [float(p) for p in range(200, 345, 5)]


BIN_TOL = 0.1  # share of the amplitude: the bin is the best knob's counted amplitudes, this much wider each side


def counted_cycles(rec) -> list[dict]:
    """[{t_s, amplitude_deg, centre_phase_deg, halfway_phase_deg (or None), gain_J}] of the recording's cycles
    that ``body_phase_per_cycle`` fits (all but the first, with depth >= MIN_DEPTH), each a whole cycle from
    one backward extreme to the next, gain_J the swing energy gained over it (J)."""
    from swingbullet.inspection.body_phase import backward_extremes, body_phase_per_cycle
    ext = backward_extremes(rec)
    out = []
    for c in body_phase_per_cycle(rec)["cycles"]:
        j = int(np.searchsorted(ext, c["t_s"], side="right"))
        if not c["fitted"] or j >= len(ext):
            continue
        e0, e1 = np.interp([c["t_s"], float(ext[j])], rec.t, rec.energy)
        out.append({"t_s": c["t_s"], "amplitude_deg": c["amplitude_deg"], "centre_phase_deg": c["centre_phase_deg"],
                    "halfway_phase_deg": c["halfway_phase_deg"], "gain_J": float(e1 - e0)})
    return out


def trial(theta0_deg: float, gain: float, phi_deg: float, duration: float,
          overrides: dict[str, str] | None = None) -> list[dict]:
    """:func:`counted_cycles` of one run of the rider (gain g, knob phi deg) for ``duration`` s from
    ``theta0_deg``."""
    from seated_smooth_pump import SmoothPump
    from swingbullet.episode import run_episode
    from swingbullet.params import load_params
    from swingbullet.world import SwingWorld
    over = {**(overrides or {}), "sim.theta0_deg": f"{theta0_deg:g}"}
    with SwingWorld(load_params("seated", overrides=over)) as world:
        world.reset(math.radians(theta0_deg))
        rec = run_episode(world, SmoothPump(world, gain, phi_deg), duration)
    return counted_cycles(rec)


def _circular_mean(values: list[float]) -> float | None:
    """Circular mean, deg, of phases in deg (None for none)."""
    if not values:
        return None
    ph = np.radians(values)
    return math.degrees(math.atan2(float(np.sin(ph).mean()), float(np.cos(ph).mean())))


def knob_row(cycles: list[dict], lo: float = -math.inf, hi: float = math.inf) -> dict | None:
    """{amplitude_deg, amplitude_range_deg, cycles, centre_phase_deg, halfway_phase_deg (or None),
    gain_J_per_cycle} of one knob's cycles whose amplitude lies in [lo, hi] deg (None without one)."""
    cyc = [c for c in cycles if lo <= c["amplitude_deg"] <= hi]
    if not cyc:
        return None
    amps = [c["amplitude_deg"] for c in cyc]
    return {"amplitude_deg": float(np.mean(amps)), "amplitude_range_deg": (min(amps), max(amps)),
            "cycles": len(cyc), "centre_phase_deg": _circular_mean([c["centre_phase_deg"] for c in cyc]),
            "halfway_phase_deg": _circular_mean([c["halfway_phase_deg"] for c in cyc
                                                 if c["halfway_phase_deg"] is not None]),
            "gain_J_per_cycle": float(np.mean([c["gain_J"] for c in cyc]))}


def scan_row(runs: list[list[dict]]) -> dict | None:
    """The best timing of one start angle from its runs' counted cycles (one list per knob, in knob order):
    :func:`best_timing` of the knobs' cycles within the bin (module docstring), with ``bin_deg`` (lo, hi) and
    ``knobs`` (how many had a cycle in it); None with fewer than 3 knobs with a cycle at all or in the bin."""
    rows = [r for r in (knob_row(c) for c in runs) if r is not None]
    if len(rows) < 3:
        return None
    lo, hi = best_timing(rows)["amplitude_range_deg"]
    lo, hi = lo * (1.0 - BIN_TOL), hi * (1.0 + BIN_TOL)
    rows = [r for r in (knob_row(c, lo, hi) for c in runs) if r is not None]
    if len(rows) < 3:
        return None
    return {**best_timing(rows), "bin_deg": (lo, hi), "knobs": len(rows)}


def best_timing(rows: list[dict]) -> dict:
    """The row that gains most, its centre phase refined by a parabola through it and its neighbours (in knob
    order), and ``half_window_deg``: the lowest and highest centres of the rows gaining at least half as much."""
    g = np.array([r["gain_J_per_cycle"] for r in rows])
    i = int(np.argmax(g))
    best = dict(rows[i])
    if 0 < i < len(rows) - 1:
        y0, y1, y2 = g[i - 1], g[i], g[i + 1]
        den = y0 - 2.0 * y1 + y2
        if den < 0:
            d = 0.5 * (y0 - y2) / den
            p0, p2 = rows[i - 1]["centre_phase_deg"], rows[i + 1]["centre_phase_deg"]
            best["centre_phase_deg"] = rows[i]["centre_phase_deg"] + d * (p2 - p0) / 2.0
    good = [r["centre_phase_deg"] for r in rows if r["gain_J_per_cycle"] >= 0.5 * g[i]]
    best["half_window_deg"] = (min(good), max(good))
    return best


@returns_code
def main(argv: list[str] | None = None) -> int:
    from swingbullet.cli import report_error
    from swingbullet.errors import UserError
    ap = ToolParser("seated_phase_scan", __doc__)
    ap.add_argument("--theta0", type=numbers(number(0.5, 80.0, unit="degrees")), default=[5.0, 10.0, 20.0, 30.0,
                    45.0, 60.0], help="start angles, deg, comma-separated, each in [0.5, 80] (default 5,10,20,30,45,60)")
    ap.add_argument("--gain", type=number(0.0, 1000.0, low_open=True), default=1.25,
                    help="the rider's gain g, in (0, 1000]: small is smooth, large a square wave (default 1.25)")
    ap.add_argument("--phis", type=numbers(number(-360.0, 720.0, unit="degrees")), default=DEFAULT_PHIS,
                    help="phase knobs phi, deg, comma-separated, in increasing order: 270 asks to be most leaned "
                         "back at the bottom going forward, larger is earlier (default 200,205,...,340)")
    ap.add_argument("--duration", type=number(4.0, 60.0, unit="seconds"), default=14.0,
                    help="each run, s, in [4, 60] (default 14: about 4 whole cycles, the first not counted)")
    ap.add_param_option("sim.physics_hz=3840", "for the convergence check")
    args = ap.parse_args(argv)
    try:
        from swingbullet.params import load_params, parse_overrides
        over = parse_overrides(args.param)
        load_params("seated", overrides=over)  # a bad key or value: one line here, before any run
        if len(args.phis) < 3 or any(b <= a for a, b in zip(args.phis, args.phis[1:])):
            raise UserError("--phis needs at least 3 knobs in increasing order (e.g. 240,255,270,285,300)")
        found = []
        for th0 in args.theta0:
            b = scan_row([trial(th0, args.gain, p, args.duration, over) for p in args.phis])
            if b is None:
                print(f"from {th0:g} deg: fewer than 3 knobs with a whole cycle after the first in the amplitude "
                      f"bin: lengthen --duration", flush=True)
                continue
            found.append(b)
            lo, hi = b["half_window_deg"]
            hw = b["halfway_phase_deg"]
            print(f"from {th0:g} deg (amplitude {b['amplitude_deg']:.1f} deg; bin {b['bin_deg'][0]:.1f}-"
                  f"{b['bin_deg'][1]:.1f} deg, reached by {b['knobs']} of {len(args.phis)} knobs): leaned back "
                  f"centred at {b['centre_phase_deg']:+.1f} deg gains most, {b['gain_J_per_cycle']:.1f} J per cycle "
                  f"(the lean half done at {'-' if hw is None else format(hw, '+.1f')} deg); at least half of that "
                  f"with centres from {lo:+.0f} to {hi:+.0f} deg", flush=True)
        if len(found) >= 2:
            amps = [b["amplitude_deg"] for b in found]
            slope = float(np.polyfit(amps, [b["centre_phase_deg"] for b in found], 1)[0])
            line = f"best timing against amplitude: centre slope {slope:+.3f} deg/deg"
            hws = [(a, b["halfway_phase_deg"]) for a, b in zip(amps, found) if b["halfway_phase_deg"] is not None]
            if len(hws) >= 2:
                hs = float(np.polyfit([a for a, _ in hws], [h for _, h in hws], 1)[0])
                line += f", halfway slope {hs:+.3f} deg/deg"
            print(line + " (negative: earlier as the swing grows)", flush=True)
    except UserError as exc:
        return report_error("seated_phase_scan", exc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
