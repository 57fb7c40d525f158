"""Where the energy of a recorded episode goes: a budget of named terms, J.

A pure function of a :class:`~swingbullet.recording.Recording`. Per control step
``k`` (from ``t[k-1]`` to ``t[k]``) the residual of the energy balance is

    r_k = (E_k - E_k-1) - sum_j work_kj - friction_work_k,

the energy change that no logged force explains. The world logs every muscle
torque and friction torque exactly; what it cannot log are the impulses of the
joint stops (PyBullet's limit constraints, inelastic) and the error of the time
integration (including the hand loop's constraint). A *stop-contact step* is a
step in which some joint is within ``stop_tol`` of one of its limits at either
end of the step while moving (``|qd| > rate_tol`` at either end): the residual of
those steps is ``lost_in_stops``; the residual of every other step is
``integrator_residual``. A joint resting on its stop is not moving and does not
count, so the two residuals separate the impacts from the drift.

Budget terms (their sum is ``swing_energy_gained`` exactly, by construction):

==========================  ================================================
muscle_positive_work        work of the muscles in steps where it is > 0, per joint
muscle_negative_work        work of the muscles in steps where it is < 0, per joint
friction_work               pivot and joint friction (<= 0)
lost_in_stops               residual in stop-contact steps (impacts at the joint limits)
integrator_residual         residual in every other step (time integration, hand loop)
==========================  ================================================

Breakdown of the muscle work (not summed again): ``pd_damping_work`` is the part
done by the damping term kd (v_ref - v) of the PD torques (logged by the world per
physics step; ``nan`` for a recording without that channel) and ``pd_spring_work``
the rest, so that ``pd_spring_work + pd_damping_work`` is the net muscle work.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping

import numpy as np

from .recording import Recording, split_work

STOP_TOL_RAD = math.radians(1.0)  # rad: a joint this near its limit (or past it) is at its stop
STOP_TOL_M = 1e-3  # m: the same for prismatic joints (the pendulum's length)
RATE_TOL = 0.05  # rad/s or m/s: a joint slower than this is resting, not hitting
BUDGET_TERMS = ("muscle_positive_work", "muscle_negative_work", "friction_work", "lost_in_stops",
                "integrator_residual")


@dataclass(frozen=True)
class EnergyBudget:
    """Named terms (J) whose sum is ``gained``, the muscle-work breakdown and diagnostics.

    Attributes:
        terms: read-only mapping of the :data:`BUDGET_TERMS`, J.
        gained: swing energy gained E_end - E_start, J (== sum of ``terms``).
        breakdown: ``pd_spring_work``, ``pd_damping_work`` (J; nan when not logged).
        info: ``stop_contact_steps`` (count), ``max_abs_cumulative_residual_J`` (largest
            |running sum| of the integrator residual, J), ``initial_energy_J``.
    """
    terms: Mapping[str, float]
    gained: float
    breakdown: Mapping[str, float]
    info: Mapping[str, float]

    def as_dict(self) -> dict[str, float]:
        """Flat ``{name}_J`` dictionary for summary.json (plus the counts)."""
        out = {"swing_energy_gained_J": self.gained}
        out.update({f"{k}_J": v for k, v in self.terms.items()})
        out.update({f"{k}_J": v for k, v in self.breakdown.items()})
        out.update(self.info)
        return out


def stop_contacts(q: np.ndarray, qd: np.ndarray, lower: np.ndarray, upper: np.ndarray, units: tuple[str, ...],
                  stop_tol_rad: float = STOP_TOL_RAD, stop_tol_m: float = STOP_TOL_M,
                  rate_tol: float = RATE_TOL) -> np.ndarray:
    """(T-1,) bool: step k -> k+1 is a stop contact (see the module docstring).

    Args:
        q, qd: (T, J) joint positions (rad or m) and rates. lower, upper: (J,) limits.
        units: "rad" or "m" per joint.
    """
    q = np.asarray(q, dtype=float)
    qd = np.asarray(qd, dtype=float)
    if q.shape[0] < 2 or q.shape[1] == 0:
        return np.zeros(max(q.shape[0] - 1, 0), dtype=bool)
    tol = np.array([stop_tol_m if u == "m" else stop_tol_rad for u in units])
    near = (q <= np.asarray(lower) + tol) | (q >= np.asarray(upper) - tol)
    moving = np.abs(qd) > rate_tol
    either_moving = moving[:-1] | moving[1:]
    contact = (near[:-1] | near[1:]) & either_moving
    return contact.any(axis=1)


def step_terms(rec: Recording, stop_tol_rad: float = STOP_TOL_RAD, stop_tol_m: float = STOP_TOL_M,
               rate_tol: float = RATE_TOL) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Per control step (T-1 rows): each budget term and ``swing_energy_gained``, J; and the contact mask.

    Joint limits come from ``rec.meta["joint_lower"/"joint_upper"]``; a recording
    without them has no stop-contact steps (all residual is integrator residual).
    """
    e = np.asarray(rec.energy, dtype=float)
    work = np.asarray(rec.work, dtype=float)[1:]
    fric = np.asarray(rec.friction_work, dtype=float)[1:]
    resid = np.diff(e) - work.sum(axis=1) - fric
    lower, upper = rec.meta.get("joint_lower"), rec.meta.get("joint_upper")
    contact = np.zeros(resid.size, dtype=bool)
    if lower is not None and upper is not None and len(lower) == work.shape[1]:
        contact = stop_contacts(rec.q, rec.qd, np.asarray(lower), np.asarray(upper), rec.joint_units,
                                stop_tol_rad, stop_tol_m, rate_tol)
    positive, negative = split_work(work, axis=1)
    parts = {"swing_energy_gained": np.diff(e), "muscle_positive_work": positive,
             "muscle_negative_work": negative, "friction_work": fric,
             "lost_in_stops": np.where(contact, resid, 0.0), "integrator_residual": np.where(contact, 0.0, resid)}
    return parts, contact


def energy_budget(rec: Recording, stop_tol_rad: float = STOP_TOL_RAD, stop_tol_m: float = STOP_TOL_M,
                  rate_tol: float = RATE_TOL) -> EnergyBudget:
    """The energy budget of ``rec`` (needs ``rec.energy``, i.e. recorded with energy=True); nan without it."""
    e = np.asarray(rec.energy, dtype=float)
    nan = math.nan
    if e.size < 2 or not np.all(np.isfinite(e)):
        return EnergyBudget(MappingProxyType({k: nan for k in BUDGET_TERMS}), nan,
                            MappingProxyType({"pd_spring_work": nan, "pd_damping_work": nan}),
                            MappingProxyType({"stop_contact_steps": 0, "max_abs_cumulative_residual_J": nan,
                                              "initial_energy_J": float(e[0]) if e.size else nan}))
    parts, contact = step_terms(rec, stop_tol_rad, stop_tol_m, rate_tol)
    terms = {k: float(parts[k].sum()) for k in BUDGET_TERMS}
    net = terms["muscle_positive_work"] + terms["muscle_negative_work"]
    damping = np.asarray(rec.pd_damping_work, dtype=float)
    d = float(damping[1:].sum()) if damping.shape == np.asarray(rec.work).shape and damping.size else nan
    breakdown = {"pd_spring_work": net - d, "pd_damping_work": d}
    cum = np.cumsum(parts["integrator_residual"])
    info = {"stop_contact_steps": int(contact.sum()),
            "max_abs_cumulative_residual_J": float(np.max(np.abs(cum))),
            "initial_energy_J": float(e[0])}
    return EnergyBudget(MappingProxyType(terms), float(e[-1] - e[0]), MappingProxyType(breakdown),
                        MappingProxyType(info))


def cumulative_terms(rec: Recording, stop_tol_rad: float = STOP_TOL_RAD, stop_tol_m: float = STOP_TOL_M,
                     rate_tol: float = RATE_TOL) -> dict[str, np.ndarray]:
    """(T,) running sums of each budget term and ``swing_energy_gained``, J (for energy.png).

    Each array starts at 0 at ``t[0]``; the last rows equal :func:`energy_budget`'s terms.
    """
    n = len(rec.energy)
    if n < 2:
        return {k: np.zeros(n) for k in ("swing_energy_gained",) + BUDGET_TERMS}
    parts, _ = step_terms(rec, stop_tol_rad, stop_tol_m, rate_tol)
    return {k: np.concatenate([[0.0], np.cumsum(v)]) for k, v in parts.items()}
