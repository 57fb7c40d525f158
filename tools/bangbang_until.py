"""The bang-bang pump until the swing reaches an amplitude, then standing still: the standing effort target's yardstick.

Stands while rising, squats while falling (``--controller bangbang``) until |theta| has reached
``--stop-deg``, then holds the stand posture; prints the numbers of issue 12's standing target
(amplitude, median posture switches per half cycle, stand-up angle past the bottom, metabolic power at
the report's 15 %, and the positive work per joint, by the whole body and passed between joints).

    python tools/bangbang_until.py --stop-deg 62 --param standing.arm_targets=loop --param sim.physics_hz=480
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np


def run(stop_deg: float, duration: float = 60.0, theta0: float = 5.0, overrides: dict[str, str] | None = None):
    """The standing rider's Recording: bang-bang until |theta| reaches ``stop_deg`` deg, then standing."""
    from swingbullet.controllers import BangBangController
    from swingbullet.episode import run_episode
    from swingbullet.params import load_params
    from swingbullet.world import SwingWorld
    stop = math.radians(stop_deg)

    class Until(BangBangController):
        def reset(self) -> None:
            super().reset()
            self._peak = 0.0

        def act(self, obs: np.ndarray) -> np.ndarray:
            self._peak = max(self._peak, abs(float(obs[0])))
            return self._out(False) if self._peak >= stop else super().act(obs)

    over = {**(overrides or {}), "sim.theta0_deg": str(theta0)}
    with SwingWorld(load_params("standing", overrides=over)) as world:
        return run_episode(world, Until(world), duration)


def main(argv: list[str] | None = None) -> int:
    from swingbullet.cli import report_error
    from swingbullet.errors import UserError
    from swingbullet.params import parse_overrides
    from swingbullet.pump_metrics import joint_transfer, pumping_metrics

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--stop-deg", type=float, default=62.0, help="stop pumping once |theta| reaches this, deg")
    ap.add_argument("--duration", type=float, default=60.0, help="episode, s (default 60)")
    ap.add_argument("--theta0", type=float, default=5.0, help="start angle, deg (default 5)")
    ap.add_argument("--param", action="append", default=[], metavar="KEY=VALUE", help="parameter override")
    args = ap.parse_args(argv)
    try:
        rec = run(args.stop_deg, args.duration, args.theta0, parse_overrides(args.param))
    except UserError as exc:
        return report_error("bangbang_until", exc)
    p, t = pumping_metrics(rec), joint_transfer(rec.work)
    pa = p["pump_angle"]
    print(f"{math.degrees(float(np.abs(rec.theta).max())):.1f} deg in {args.duration:g} s; switches per half cycle "
          f"(median) {p['switches_per_half_cycle_median']:g}; stand-up {pa['mean_deg']:.1f} +- {pa['sd_deg']:.1f} deg "
          f"past the bottom ({pa['count']}); {p['mean_metabolic_power_W']:.0f} W metabolic at 15 %, "
          f"{p['mean_mechanical_power_W']:.0f} W mechanical; positive work {t['joint_positive_J']:.0f} J by the "
          f"joints, {t['body_positive_J']:.0f} J by the whole body, {t['transferred_J']:.0f} J passed between joints")
    return 0


if __name__ == "__main__":
    sys.exit(main())
