"""A smooth scripted seated pump against an evolved rider, like with like (issue 12's effort comparison).

The rider's posture follows the swing's phase: action = mid + tanh(g (cos phi x + sin phi v)) half, x = theta /
(the largest |theta| so far), v = theta_dot / (the largest |theta_dot| so far) (each at least 0.5 deg and 3 deg/s,
so the swing from rest reads at once), mid and half the centre and half-difference of the rider's upright and
lean posture actions. phi = 270 deg (the default) leans back while the swing moves forward and sits up while it
moves backward (leaning back from the backward extreme on), smoothly at small gains g, a square wave at large ones. For each g it runs the seated model from
rest for ``--duration`` s and, if ``--against RUN`` is given, replays that run's best rider in its own episode and
compares them as ``pareto`` does: effort per joule gained at 25 % muscle efficiency from the start until the
amplitude reaches the smaller of the two amplitudes (swingbullet.pump_metrics.effort_to_amplitude).

    python tools/seated_smooth_pump.py --gains 1.5,2,2.5,3 --against DIR/runs/effort_scale=0
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:  # tools/toolargs.py, also when a test imports this file
    sys.path.insert(0, _HERE)
from toolargs import SECONDS, ToolParser, number, numbers, returns_code, show  # noqa: E402

FLOOR = (math.radians(0.5), math.radians(3.0))  # rad, rad/s: least maxima of the phase inputs


class SmoothPump:
    """The smooth phase-following pump of the module docstring."""

    def __init__(self, world, gain: float, phi_deg: float = 270.0) -> None:
        lean, up = world.action_for(world.posture("lean")), world.action_for(world.posture("upright"))
        self._mid, self._half = (lean + up) / 2.0, (up - lean) / 2.0
        self._c, self._s, self._g = math.cos(math.radians(phi_deg)), math.sin(math.radians(phi_deg)), gain
        self.reset()

    def reset(self) -> None:
        self._mt, self._mr = FLOOR

    def act(self, obs: np.ndarray) -> np.ndarray:
        th, thd = float(obs[0]), float(obs[1])
        self._mt, self._mr = max(self._mt, abs(th)), max(self._mr, abs(thd))
        z = self._g * (self._c * th / self._mt + self._s * thd / self._mr)
        return np.clip(self._mid + math.tanh(z) * self._half, -1.0, 1.0)


def run(gain: float, duration: float, phi_deg: float = 270.0, overrides: dict[str, str] | None = None):
    """The seated Recording of :class:`SmoothPump` from rest."""
    from swingbullet.episode import run_episode
    from swingbullet.params import load_params
    from swingbullet.world import SwingWorld
    with SwingWorld(load_params("seated", overrides={**(overrides or {}), "sim.theta0_deg": "0"})) as world:
        world.reset(0.0)
        return run_episode(world, SmoothPump(world, gain, phi_deg), duration)


@returns_code
def main(argv: list[str] | None = None) -> int:
    from swingbullet.cli import report_error
    from swingbullet.errors import UserError
    from swingbullet.pump_metrics import effort_to_amplitude, pumping_metrics
    from swingbullet.recording import half_cycle_peaks
    ap = ToolParser("seated_smooth_pump", __doc__)
    ap.add_argument("--gains", type=numbers(number(0.0, 1000.0, low_open=True)), default=[1.5, 2.0, 2.5, 3.0],
                    help="gains g, comma-separated, each in (0, 1000] (default 1.5,2,2.5,3)")
    ap.add_argument("--phi", type=number(-360.0, 360.0, unit="degrees"), default=270.0,
                    help="phase of the lean, deg, in [-360, 360] (default 270)")
    ap.add_argument("--duration", type=SECONDS, default=60.0, help="episode, s, in (0, 600] (default 60)")
    ap.add_argument("--against", type=Path, help="an evolve run directory of the seated model to compare with")
    args = ap.parse_args(argv)
    try:
        gains = args.gains
        ref = ref_amp = None
        if args.against is not None:
            if not (args.against / "best.json").is_file():
                raise UserError(f"--against {args.against} has no best.json: give an evolve run directory")
            from swingbullet.inspection.source import load_genome
            model = load_genome(args.against / "best.json").doc.get("model")
            if model != "seated":
                raise UserError(f"--against {args.against} is a {model} run: give an evolve run of the seated "
                                f"model (this tool's rider)")
            from swingbullet.commands.pareto import evaluate_best
            ref, _ = evaluate_best(args.against, None)
            ref_amp = float(np.degrees(np.max(np.abs(half_cycle_peaks(ref.theta)))))
        for g in gains:
            rec = run(g, args.duration, args.phi)
            amp = float(np.degrees(np.max(np.abs(half_cycle_peaks(rec.theta)))))
            m = pumping_metrics(rec, efficiency=0.25)
            stops = 0.0 - float(np.sum(rec.stop_work)) if rec.stop_work.size else 0.0  # 0.0 -: no "-0"
            line = (f"g {g:g}: {amp:.1f} deg in {args.duration:g} s, whole episode "
                    f"{show(m['effort_per_joule_gained'])} J/J, median "
                    f"{show(m['switches_per_half_cycle_median'], 'g')} switches per half cycle, stops "
                    f"{100 * stops / max(rec.positive_work(), 1e-9):.1f} % of W+")
            if ref is not None:
                common = min(amp, ref_amp)
                mine, theirs = effort_to_amplitude(rec, common, 0.25), effort_to_amplitude(ref, common, 0.25)
                if mine and theirs and mine["effort_per_joule"] and theirs["effort_per_joule"]:
                    line += (f"; to {common:.1f} deg {mine['effort_per_joule']:.1f} against "
                             f"{theirs['effort_per_joule']:.1f} J/J ({100 * (mine['effort_per_joule'] / theirs['effort_per_joule'] - 1):+.1f} %) "
                             f"at {100 * (amp / ref_amp - 1):+.1f} % amplitude")
            print(line, flush=True)
    except UserError as exc:
        return report_error("seated_smooth_pump", exc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
