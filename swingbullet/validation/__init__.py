"""``swingbullet validate``: the PyBullet world held against closed forms and the scipy models.

``CHECKS`` maps a check name to a :class:`~swingbullet.validation.base.Check`;
:func:`run_checks` runs a selection and returns every row. Checks, each with
``quick`` (shorter simulated time, for the test suite):

- ``period_10/30/60/90``: free pendulum period vs the exact elliptic-integral period;
- ``energy_*``: passive energy drift (or balance against the muscles' work) of
  every model over 60 s, friction off;
- ``bangbang_map``: bang-bang pumping vs the exact standing map, per half cycle;
- ``bangbang_history``: vs the scipy variable-length model fed the recorded l(t);
- ``standing_rigid``: standing humanoid's growth vs the rigid-rider formula;
- ``seated_history`` / ``seated_increment``: seated rider vs eq. 58 fed the
  recorded body rotation, and a fast lean vs the corrected increment;
- ``chain_modes``: two-link chain normal-mode frequencies vs the linear theory;
- ``friction_viscous`` / ``friction_coulomb``: pivot friction decay vs the laws;
- ``seated_from_rest`` / ``pendulum_rest``: a seated rider starts from rest, a
  variable pendulum cannot;
- ``convergence`` / ``solver`` / ``convergence_genome`` / ``convergence_evolved`` / ``joint_stops`` / ``long_chain(s)``: the
  simulation's own fidelity (time step, solver: :mod:`.convergence_checks`; evolved riders: :mod:`.genome_checks`; stops, long chains:
  :mod:`.fidelity_checks`).
"""

from __future__ import annotations

import logging
from functools import partial
from typing import Callable, Iterable

from ..errors import UserError
from . import chain_checks
from . import convergence_checks as cc
from . import energy_checks as ec
from . import fidelity_checks as fc
from . import genome_checks as gc
from . import humanoid_checks as hc
from . import pendulum_checks as pc
from .base import Check, CheckResult, Plot, Row

log = logging.getLogger(__name__)

PERIOD_ANGLES_DEG = (10, 30, 60, 90)  # deg, release angles of the period checks

_CHECKS: list[Check] = [
    *(Check(f"period_{a}", f"pendulum period at {a} deg vs the exact period (rel 1e-3)",
            partial(pc.check_period, a)) for a in PERIOD_ANGLES_DEG),
    *(Check(name, f"passive energy over 60 s, {model} {over or 'default'} (step-corrected 0.5 %, at step ends 1 % of "
                  f"the swing energy)",
            partial(ec.check_energy, name)) for name, (model, over) in ec.ENERGY_VARIANTS.items()),
    Check("bangbang_map", "bang-bang pendulum vs the exact half-cycle map (2 % per half cycle)",
          pc.check_bangbang_map),
    Check("bangbang_history", "bang-bang pendulum vs scipy with the same l(t) (1 deg over 20 s)",
          pc.check_bangbang_history),
    Check("standing_rigid", "standing humanoid growth per half cycle vs the rigid-rider formula (5 %)",
          hc.check_standing_rigid),
    Check("seated_history", "seated rider vs eq. 58 with the same body rotation (1 deg over 20 s)",
          hc.check_seated_history),
    Check("seated_increment", "fast lean vs the corrected seated increment (5 %)", hc.check_seated_increment),
    Check("chain_modes", "two-link chain normal-mode frequencies vs the linear analysis (2 %)",
          chain_checks.check_chain_modes),
    Check("friction_viscous", "viscous pivot friction decay vs exp(-2 pi zeta/sqrt(1-zeta^2)) (5 %)",
          pc.check_friction_viscous),
    Check("friction_coulomb", "Coulomb pivot friction drop vs 4 tau_f/(M g d) per cycle (5 %)",
          pc.check_friction_coulomb),
    Check("seated_from_rest", "seated rider from rest gains amplitude", hc.check_seated_from_rest),
    Check("pendulum_rest", "variable pendulum at exactly 0 stays at 0", pc.check_pendulum_rest),
    Check("convergence", "every built-in rider's half-cycle amplitudes over 12 s from 2, 5, 10, 20 and 30 deg, default "
          "rate vs 4x, closed and open loop (2 % or 0.5 deg); the known limits (standing 35 / 40, seated 18 deg) "
          "as information",
          cc.check_convergence),
    Check("solver", "every built-in rider's half-cycle amplitudes over 12 s, default solver iterations vs 1000 "
          "(2 % or 0.5 deg)", cc.check_solver),
    Check("convergence_genome", "an evolved pendulum GA genome's fitness, default rate vs 4x (5 %)",
          cc.check_convergence_genome),
    Check("convergence_evolved", "evolved standing and seated NEAT riders (shipped genomes) closed loop over their "
          "15 s episode, default rate vs 4x: half-cycle amplitudes (2 % or 0.5 deg) and fitness (5 %)",
          gc.check_convergence_evolved),
    Check("joint_stops", "joints pushed into their stops: 3 deg past at most, 0.25 deg once pressed (3 / 1 cm)",
          fc.check_joint_stops),
    Check("long_chain", "a 16-link chain, hands on it, at the least rate the chain check allows: stable, "
          "step-corrected energy within 0.5 %, held-still amplitudes converged (rate vs 4x)",
          fc.check_long_chain),
    Check("long_chains", "32- and 64-link chains, hands on them, as long_chain (the slowest check: minutes)",
          fc.check_long_chains),
]

CHECKS: dict[str, Check] = {c.name: c for c in _CHECKS}


def select(names: Iterable[str] | None) -> list[Check]:
    """The checks named (registry order when None); UserError for an unknown name."""
    if names is None:
        return list(_CHECKS)
    chosen = []
    for name in names:
        if name not in CHECKS:
            raise UserError(f"unknown check {name!r}: choose from {', '.join(CHECKS)} (see --list)")
        chosen.append(CHECKS[name])
    return chosen


def run_check(check: Check, quick: bool) -> CheckResult:
    """Run one check; a scenario that crashes gives one failing row instead of stopping the run."""
    try:
        return check.run(quick)
    except (RuntimeError, ValueError, FloatingPointError) as exc:
        log.error("check %s could not run: %s", check.name, exc)
        return CheckResult([Row(check.name, float("nan"), float("nan"), float("nan"), None, False, "-", "error",
                                f"could not run: {exc}")])


def run_checks(checks: list[Check], quick: bool,
               done: Callable[[Check, CheckResult], None] | None = None) -> list[tuple[Check, CheckResult]]:
    """Run ``checks`` in order; ``done(check, result)`` is called after each (progress, plots)."""
    out = []
    for check in checks:
        log.debug("running check %s", check.name)
        result = run_check(check, quick)
        out.append((check, result))
        if done is not None:
            done(check, result)
    return out


__all__ = ["CHECKS", "Check", "CheckResult", "Plot", "Row", "run_check", "run_checks", "select"]
