"""Energy checks: passive energy drift, or its balance against the muscles' work, of every model over 60 s.

``energy_*`` (``ENERGY_VARIANTS``): friction off, the body held in its start posture
(``--controller none``), released at 10 deg. The check is the step-corrected energy
(:func:`shadow_energy_record`) within 0.5 % of the swing energy; the energy read at
step ends (the former check) stays checked within 1 %.
"""

from __future__ import annotations

import math

import numpy as np

from ..constants import G
from ..controllers import make_controller
from ..world import SwingWorld
from .base import CheckResult, Curve, Plot, make_world, record, row, swing_energy

ENERGY_VARIANTS: dict[str, tuple[str, dict[str, str]]] = {
    "energy_pendulum": ("pendulum", {}),
    "energy_standing_rod": ("standing", {"swing.kind": "rod"}),
    "energy_standing_chain": ("standing", {"swing.kind": "chain", "swing.links": "2"}),
    "energy_seated_rod": ("seated", {"swing.kind": "rod"}),
    "energy_seated_chain": ("seated", {"swing.kind": "chain", "swing.links": "2"}),
    "energy_seated_arms": ("seated", {"swing.kind": "chain", "seated.arms": "true"}),
}
RAW_DRIFT_CHECKS = {"energy_pendulum"}  # no muscle holds a posture against the swing: raw drift is the check
ENERGY_TOL = 0.01  # share of the swing energy: drift / energy balance over 60 s at step ends, friction off
ENERGY_THETA0_DEG = 10.0  # deg, release angle of the energy checks
SHADOW_ENERGY_TOL = 0.005  # share of the swing energy: the step-corrected energy balance over 60 s (issue)


class _GravityPower:
    """Wraps a controller and records the gravity power sum(m g v_z) (W) of the state each action is for."""

    def __init__(self, world: SwingWorld, inner) -> None:
        self._world, self._inner = world, inner
        self.power: list[float] = []

    def reset(self) -> None:
        self._inner.reset()
        self.power = []

    def sample(self) -> None:
        vel = self._world.link_states()[1]
        self.power.append(G * float(self._world.link_masses @ vel[:, 2]))

    def act(self, obs: np.ndarray) -> np.ndarray:
        self.sample()
        return self._inner.act(obs)


def shadow_energy_record(world: SwingWorld, duration: float):
    """Hold the start posture for ``duration`` s: (recording, E' - E'0 - muscle work J, E' - E'0 J).

    Semi-implicit Euler (PyBullet's integrator: v += a dt, then q += v dt) conserves, to
    first order in dt, not E but the modified energy E' = E - (dt/2) sum(m g v_z) (the
    gravity part of its modified Hamiltonian H - (dt/2) grad V . qdot; Hairer, Lubich &
    Wanner, Geometric Numerical Integration, 2nd ed., 2006, ch. IX): E read at step ends
    oscillates by O(dt) about it (a pendulum at 240 Hz: 0.41 % of its swing energy) even
    when nothing drifts. E' shows the drift itself.
    """
    ctrl = _GravityPower(world, make_controller("none", world))
    rec = record(world, ctrl, duration)
    ctrl.sample()  # the final state (run_episode asks for no action there)
    corr = -0.5 * world.dt * (np.array(ctrl.power[:len(rec.t)]) - ctrl.power[0])
    return rec, rec.energy_balance_error() + corr, rec.energy - rec.energy[0] + corr


def check_energy(name: str, quick: bool) -> CheckResult:
    """Body held, friction off: the energy balance over 60 s vs the swing energy.

    The check is the step-corrected energy E' (:func:`shadow_energy_record`)
    within 0.5 %; E read at step ends (the former check) stays checked at 1 %. For the
    pendulum (length pressed on its stop) the drift is the check. For the humanoids the
    muscles that hold the posture do work as the swing's forces flex the joints, so the
    balance E - E0 - muscle work is the check and the raw drift is information.
    """
    model, over = ENERGY_VARIANTS[name]
    duration = 10.0 if quick else 60.0
    world = make_world(model, **over)
    with world:
        e_swing = swing_energy(world, math.radians(ENERGY_THETA0_DEG))
        rec, shadow_bal, shadow_drift = shadow_energy_record(world, duration)
    raw = float(np.max(np.abs(rec.energy - rec.energy[0])) / e_swing)
    bal = float(np.max(np.abs(rec.energy_balance_error())) / e_swing)
    drift = shadow_drift if name in RAW_DRIFT_CHECKS else shadow_bal
    shadow = float(np.max(np.abs(drift)) / e_swing)
    work = float(rec.work.sum())
    notes = f"{duration:.0f} s from {ENERGY_THETA0_DEG:g} deg, swing energy {e_swing:.2f} J, share of it"
    what = "drift" if name in RAW_DRIFT_CHECKS else "E - E0 - muscle work"
    rows = [row(name, shadow, 0.0, SHADOW_ENERGY_TOL, "-", kind="share", error=shadow,
                notes=f"{what} with E' = E - (dt/2) sum(m g v_z); " + notes)]
    if name in RAW_DRIFT_CHECKS:
        rows.append(row(name + ".step_end", raw, 0.0, ENERGY_TOL, "-", kind="share", error=raw,
                        notes="raw drift, E at step ends; " + notes))
    else:
        rows.append(row(name + ".step_end", bal, 0.0, ENERGY_TOL, "-", kind="share", error=bal,
                        notes="E - E0 - muscle work, E at step ends; " + notes))
        rows.append(row(name + ".raw", raw, 0.0, None, "-", kind="share", error=raw,
                        notes=f"raw drift (info: muscles did {work:+.3f} J net); " + notes))
    plot = Plot(f"{name}: energy change", "time (s)", "J", [
        Curve("E - E0", rec.t, rec.energy - rec.energy[0]),
        Curve(f"{what} (E at step ends)", rec.t, rec.energy - rec.energy[0] if name in RAW_DRIFT_CHECKS
              else rec.energy_balance_error()),
        Curve(f"{what}, step-corrected E'", rec.t, drift),
        Curve("conserved", rec.t, 0 * rec.t, reference=True)])
    return CheckResult(rows, [plot])
