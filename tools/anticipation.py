"""Bang-bang with a lead: how many length changes the pendulum needs to reach 90 deg when the rider switches early.

    python tools/anticipation.py [--leads 0 0.05 0.1 0.15 0.2] [--episode 14]

Bang-bang (stand while rising, theta * theta_dot > 0; squat while falling) applied to the state
predicted ``tau`` seconds ahead by the linear oscillator (theta + theta_dot tau, theta_dot -
w0^2 theta tau, w0^2 = g / 3 m), with one lead for the squat (while rising) and one for the stand
(while falling). Prints, per pair of leads, the length changes until |theta| first reaches 90 deg
(every move counted, the first from the start posture included: ``recording.count_length_moves``),
the time, and eq. 71's n over the episode. Lead 0, 0 is plain bang-bang. Not imported by the package.
"""

from __future__ import annotations

import itertools
import math
import sys
from pathlib import Path

import numpy as np

from swingbullet.episode import run_episode
from swingbullet.params import load_params
from swingbullet.recording import count_length_moves, count_pumps
from swingbullet.world import SwingWorld

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:  # tools/toolargs.py, also when a test imports this file
    sys.path.insert(0, _HERE)
from toolargs import SECONDS, ToolParser, number, returns_code  # noqa: E402

W0_SQ = 9.81 / 3.0  # 1/s^2: g over the mean of the 2.5 / 3.5 m lengths
HALF_PERIOD_S = math.pi / math.sqrt(W0_SQ)  # s: half a period of that oscillator (1.74 s); a lead is shorter


class LeadBangBang:
    """Bang-bang on the state predicted ``tau_squat`` (while rising) or ``tau_stand`` (while falling) s ahead."""

    def __init__(self, world: SwingWorld, tau_squat: float, tau_stand: float) -> None:
        high, low = world.rider.postures
        self._high, self._low = world.action_for(world.posture(high)), world.action_for(world.posture(low))
        self._taus = (tau_squat, tau_stand)

    def reset(self) -> None:
        pass

    def act(self, obs: np.ndarray) -> np.ndarray:
        th, td = float(obs[0]), float(obs[1])
        tau = self._taus[0] if th * td > 0 else self._taus[1]
        return self._high if (th + td * tau) * (td - W0_SQ * th * tau) > 0 else self._low


def changes_to_90(tau_squat: float, tau_stand: float, episode: float) -> tuple[float, float, int]:
    """(length changes to 90 deg or NaN, time s or NaN, eq. 71's n over the episode)."""
    with SwingWorld(load_params("pendulum", overrides={"sim.duration": episode})) as w:
        w.reset(math.radians(10.0))
        start = w.start_action
        rec = run_episode(w, LeadBangBang(w, tau_squat, tau_stand), episode, energy=False)
    hit = np.nonzero(np.abs(np.degrees(rec.theta)) >= 90.0)[0]
    if not hit.size:
        return math.nan, math.nan, count_pumps(rec.action)
    return float(count_length_moves(rec.action[: hit[0] + 1], start)), float(rec.t[hit[0]]), count_pumps(rec.action)


@returns_code
def main(argv: list[str] | None = None) -> int:
    from swingbullet.cli import report_error
    from swingbullet.errors import UserError
    ap = ToolParser("anticipation", __doc__)
    ap.add_argument("--leads", type=number(0.0, HALF_PERIOD_S, high_open=True, unit="seconds"), nargs="+",
                    default=[0.0, 0.05, 0.1, 0.15, 0.2], metavar="S",
                    help=f"leads tau, s, each in [0, {HALF_PERIOD_S:.2f}) (half a period); every pair is run, "
                         f"squat lead x stand lead (default 0 0.05 0.1 0.15 0.2)")
    ap.add_argument("--episode", type=SECONDS, default=14.0, help="episode length, s, in (0, 600] (default 14)")
    a = ap.parse_args(argv)
    try:
        load_params("pendulum", overrides={"sim.duration": a.episode})  # e.g. shorter than a control step
    except UserError as exc:
        return report_error("anticipation", UserError(f"--episode: {exc}"))
    print(f"{'squat lead s':>12s} {'stand lead s':>12s} {'changes to 90':>13s} {'at s':>6s} {'n in episode':>12s}")
    for tq, ts in itertools.product(a.leads, a.leads):
        moves, t, n = changes_to_90(tq, ts, a.episode)
        reached = not math.isnan(moves)  # "-": 90 deg not reached within --episode
        print(f"{tq:12.3f} {ts:12.3f} {format(moves, '.0f') if reached else '-':>13s} "
              f"{format(t, '.2f') if reached else '-':>6s} {n:12d}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
