"""Is a run's physics step fine enough for its motion? One warning line when it is not (no silent drift).

Two signs, from a recording alone (pure functions):

- *the rate*: ``sim.physics_hz`` below the rider's default, the rate at which ``swingbullet validate``'s
  convergence rows check its motion (the built-in riders' amplitudes per half cycle within 2 % or 0.5 deg
  of 4x the rate); below it the results move with the rate, by an amount nothing here measures;
- *the energy*: the energy budget's integrator residual (the energy change no logged force explains outside
  the joint-stop impacts, :mod:`.energy_budget`; first order in the step for Bullet's semi-implicit
  integrator) above :data:`DRIFT_WARN_SHARE` of the muscles' positive work.

Measured, the built-in heuristics for 20 s from the default start (``swingbullet simulate --model M
--duration 20 --param sim.physics_hz=HZ``), residual / muscle positive work and amplitude:

=====================  ============================================================================
seated (default 960)   1.4 % 26.1 deg; 480 Hz 2.7 % 26.1; 240 Hz 5.3 % 27.4; 120 Hz 9.8 % 29.1; 60 Hz 15.5 % 34.9
seated with arms       960 Hz 1.7 % 30.2 deg; 240 Hz 6.5 % 30.4
standing rod (600)     0.15 % 103.0 deg; 300 Hz 0.28 % 101.6; 120 Hz 0.55 % 92.8; 60 Hz 1.1 % 76.9
standing chain (600)   1.1 % 75.0 deg; 300 Hz 2.2 % 67.2
pendulum (240)         2.0 % 179.7 deg; 120 Hz 4.3 % 179.8
=====================  ============================================================================

So the energy sign alone misses the standing rider (its muscles pass most of their work from joint to
joint, and a coarse step costs it amplitude, not residual): the rate sign catches it.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

DRIFT_WARN_SHARE = 0.05  # |integrator residual| / muscle positive work above which the step is too coarse


def energy_drift(budget: Mapping[str, float]) -> str | None:
    """What the energy says, as a clause, when the integrator residual exceeds DRIFT_WARN_SHARE of the
    muscles' positive work (``budget``: :meth:`.energy_budget.EnergyBudget.as_dict`'s numbers, J), else None.
    Runs with under 1 J of muscle work are not judged."""
    work = budget.get("muscle_positive_work_J")
    resid = budget.get("integrator_residual_J")
    if work is None or resid is None or not (math.isfinite(work) and math.isfinite(resid)) or work < 1.0:
        return None
    share = abs(resid) / work
    if share <= DRIFT_WARN_SHARE:
        return None
    return (f"the time integration's energy error is {resid:+.1f} J, {100 * share:.1f} % of the muscles' positive "
            f"work ({work:.1f} J; the built-in riders at their default rates: at most 2 %)")


def default_rate(model: str) -> float | None:
    """The rider's default ``sim.physics_hz`` (Hz), or None for a model this installation cannot load."""
    from .errors import UserError
    from .params import load_params
    try:
        return float(load_params(model).sim.physics_hz)
    except (UserError, KeyError, AttributeError, ValueError):
        return None


def step_warning(meta: Mapping[str, Any], budget: Mapping[str, float] | None) -> str | None:
    """One line when the run's physics step looks too coarse for its motion (the rate below the rider's
    default, or the energy residual large), naming what to do; None otherwise. ``meta``: the recording's
    (``model``, ``parameters.sim.physics_hz``)."""
    model = meta.get("model")
    hz = ((meta.get("parameters") or {}).get("sim") or {}).get("physics_hz")
    found = []
    default = default_rate(model) if isinstance(model, str) else None
    if isinstance(hz, (int, float)) and default is not None and hz < default:
        found.append(f"sim.physics_hz = {hz:g} is below the {model} rider's default {default:g} Hz, the rate "
                     f"its motion is checked converged at (`swingbullet validate --only convergence`)")
    energy = energy_drift(budget) if budget else None
    if energy:
        found.append(energy)
    if not found:
        return None
    return ("warning: " + "; ".join(found) + ": the physics step may be too coarse for this motion and the "
            "results move with it: raise sim.physics_hz")
