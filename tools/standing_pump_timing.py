"""Does another stand / squat timing buy the standing rider a cheaper joule than the bang-bang pump? (issue 12)

Runs the standing rider of ``neat_configs/neat_standing_rising.ini`` (rod, hand loop, 480 Hz, 100 solver
iterations) from 5 deg with scripted two-posture pumps: the bang-bang pump (stand at the bottom, squat at each
extreme), standing up early (while falling, once |theta| < s A, A the last half cycle's amplitude) or late
(after the bottom, once |theta| > s A), and the bang-bang pump with a shallower or deeper squat
(``standing.squat_knee_deg``). Prints, for each, metabolic energy at 25 % muscle efficiency and effort per
joule gained from the start until the amplitude reaches 30, 45 and 65 deg
(:func:`swingbullet.pump_metrics.effort_to_amplitude`).

    python tools/standing_pump_timing.py --duration 40
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

PINNED = {"swing.kind": "rod", "sim.physics_hz": "480", "standing.arm_targets": "loop",
          "sim.solver_iterations": "100"}
VARIANTS = (("bang-bang", 0.0, {}), ("stand early, 0.15 A", 0.15, {}), ("stand early, 0.3 A", 0.3, {}),
            ("stand late, 0.15 A", -0.15, {}), ("squat knee 60 deg", 0.0, {"standing.squat_knee_deg": "60"}),
            ("squat knee 100 deg", 0.0, {"standing.squat_knee_deg": "100"}))


def run(early: float, duration: float, overrides: dict[str, str] | None = None, theta0_deg: float = 5.0):
    """The Recording of the timed pump: ``early`` > 0 stands while falling once |theta| < early A, < 0 stands
    after the bottom once |theta| > -early A, 0 is the bang-bang pump; squats at each extreme."""
    from swingbullet.controllers import BangBangController
    from swingbullet.episode import run_episode
    from swingbullet.params import load_params
    from swingbullet.world import SwingWorld

    class Timed(BangBangController):
        def reset(self) -> None:
            super().reset()
            self._amp, self._cur, self._side = math.radians(theta0_deg), 0.0, 0

        def act(self, obs: np.ndarray) -> np.ndarray:
            th, thd = float(obs[0]), float(obs[1])
            side = 1 if th > 0 else -1
            if side != self._side:
                if self._cur > 0:
                    self._amp = self._cur
                self._cur, self._side = 0.0, side
            self._cur = max(self._cur, abs(th))
            rising = th * thd > 0
            if early >= 0:
                return self._out(False if (not rising and abs(th) < early * self._amp) else not rising)
            return self._out(not (abs(th) >= -early * self._amp) if rising else True)

    over = {**PINNED, **(overrides or {}), "sim.theta0_deg": str(theta0_deg)}
    with SwingWorld(load_params("standing", overrides=over)) as world:
        return run_episode(world, Timed(world), duration)


def main(argv: list[str] | None = None) -> int:
    from swingbullet.pump_metrics import effort_to_amplitude
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=40.0, help="episode, s (default 40)")
    args = ap.parse_args(argv)
    if not (math.isfinite(args.duration) and 0 < args.duration <= 600):
        print("standing_pump_timing: error: --duration must be a number of seconds in (0, 600]", file=sys.stderr)
        return 2
    for label, early, extra in VARIANTS:
        rec = run(early, args.duration, extra)
        cells = []
        for a in (30.0, 45.0, 65.0):
            e = effort_to_amplitude(rec, a, efficiency=0.25)
            cells.append(f"{a:g} deg: -" if e is None else
                         f"{a:g} deg: {e['metabolic_J'] / 1000:.1f} kJ, "
                         f"{'-' if e['effort_per_joule'] is None else format(e['effort_per_joule'], '.1f')} J/J "
                         f"at {e['t_s']:.1f} s")
        print(f"{label:20s} max {np.degrees(np.abs(rec.theta).max()):5.1f} deg | " + " | ".join(cells), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
