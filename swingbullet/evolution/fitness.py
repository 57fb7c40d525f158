"""Fitness presets: pure functions of a recorded episode returning named terms.

Every preset returns a :class:`FitnessResult` whose ``total`` is exactly the sum
of its ``terms`` (amplitude and effort terms reported separately); ``info``
carries diagnostics that are not summed (amplitude, pumps, ...).

Amplitude is the swing's turning-point amplitude: the largest half-cycle peak
(:func:`swingbullet.recording.half_cycle_peaks`, with hysteresis at the vertical)
of the swing angle after a centred moving average over ``smooth_s`` seconds.
The average removes limb-shaking jitter (tens of Hz) and leaves the swing
itself (period ~3 s) almost untouched, so a rider who shakes to fake amplitude
(the report's DQN, section 4.4.6) gains nothing; the pump count (eq. 70/71) and
the rate and jerk terms (eq. 72) penalise the shaking on top.

Presets (weights are keys of the config's ``[fitness]`` section):

============  ==========================================================
eq70          (theta_max - theta_init) / n, degrees, n = pumps (length changes)
eq71          (theta_max - theta_init)^2 / sqrt(n)   (the report's final choice)
eq73          A theta_max^2 - sum_t E_t, E_t = sum_i B alpha_dot^2 + C alpha_ddot^2 (eq. 72)
eq74          eq73 - D sum_t |hand-foot gap| (eq. 74, the gap penalised)
effort        A theta_max^2 * E_half / (E_half + E), the amplitude discounted by the
              episode's effort E, J: E = W_model * the rider's model effort (eq. 19
              standing, 61 seated, positive work for the pendulum) + W_work * metabolic
              energy (swingbullet.effort.metabolic_energy: W+/muscle_efficiency + |W-|/1.2)
              + W_switch * posture switches + W_step * eq. 72 (B, C)
============  ==========================================================

Why the effort preset discounts instead of subtracting: a subtracted effort (the
earlier ``A theta_max^2 - W E``) is a fight between two scales, and whichever grows
faster with episode length wins. Measured on the standing rider over its 60 s
evaluation episode from 5 deg, with W_model 0.01/J: the bang-bang pump reached
71.5 deg (5112) and paid 5114 in eq. 19 effort, so it scored -1.9 against 5.7 for
holding still, and evolution was taught not to pump. The discount keeps the
amplitude's sign and order: a rider who spends nothing scores A theta_max^2, every
joule of effort takes a share E / (E_half + E) of it, so pumping pays whenever it
multiplies theta_max^2 by more than 1 + E / E_half, and a chatterer, who spends
effort and gains no amplitude, always scores below holding still. Where E >> E_half
the score is about A theta_max^2 E_half / E: amplitude squared (about twice the swing
energy gained, in the rider's units) per joule of effort, the issue's effort per joule
gained turned upside down; where E << E_half it is the amplitude alone. E_half sets
where between the two a run sits (``swingbullet pareto`` sweeps it through effort_scale).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any, Callable

import numpy as np

from ..errors import UserError
from .. import effort
from ..pump_metrics import posture_switches
from ..recording import Recording, count_pumps, half_cycle_peaks



@dataclass(frozen=True)
class FitnessWeights:
    """Weights of the presets (config section ``[fitness]``), with units."""
    amplitude_cap_deg: float = 90.0  # deg: amplitude counted up to this (report: 90)
    smooth_s: float = 0.1  # s: moving-average window applied to theta before peak finding
    A: float = 1.0  # 1/deg^2: amplitude weight (eq. 73/74, effort)
    B: float = 0.01  # s^2/rad^2 per control step: rate weight of eq. 72
    C: float = 1e-5  # s^4/rad^2 per control step: acceleration weight of eq. 72
    D: float = 100.0  # 1/m per control step: hand-foot gap penalty of eq. 74
    # the effort preset's effort E, J, is W_model * model effort + W_work * metabolic + W_switch * switches
    # + W_step * eq. 72; it discounts the amplitude by E_half / (E_half + E)
    W_model: float = 0.25  # J/J: share of the modelling group's effort (eq. 19, 61/62; work for the pendulum)
    W_work: float = 1.0  # J/J: share of metabolic energy (effort.metabolic_energy)
    W_switch: float = 200.0  # J per posture switch (pump event, swingbullet.pump_metrics)
    W_step: float = 0.0  # J per unit of the per-step effort of eq. 72 (with B, C)
    E_half: float = 100_000.0  # J: effort that halves the effort preset's amplitude score
    muscle_efficiency: float = 0.15  # -: mechanical / metabolic energy of positive work (report 0.15; 0.20-0.26 cycling)

    @classmethod
    def from_mapping(cls, values: dict[str, Any], where: str = "[fitness]") -> "FitnessWeights":
        """Build from ``{key: value}`` (strings allowed); unknown keys are refused."""
        known = {f.name.lower(): f.name for f in fields(cls)}  # INI keys arrive lower-cased
        kw = {}
        for raw, val in values.items():
            key = known.get(raw.lower())
            if key is None:
                raise UserError(f"{where}: unknown fitness weight {raw!r} "
                                f"(known: {', '.join(sorted(known.values()))})")
            try:
                kw[key] = float(val)
            except (TypeError, ValueError):
                raise UserError(f"{where}: fitness weight {key} must be a number, got {val!r}") from None
            if not math.isfinite(kw[key]) or kw[key] < 0:
                raise UserError(f"{where}: fitness weight {key} must be finite and >= 0, got {val!r}")
        if kw.get("amplitude_cap_deg", 1.0) <= 0:
            raise UserError(f"{where}: amplitude_cap_deg must be positive")
        if kw.get("E_half", 1.0) <= 0:
            raise UserError(f"{where}: E_half must be positive (J), got {kw['E_half']!r}")
        if not 0 < kw.get("muscle_efficiency", 0.15) <= 1:
            raise UserError(f"{where}: muscle_efficiency must be in (0, 1], got {kw['muscle_efficiency']!r}")
        return cls(**kw)


@dataclass
class FitnessResult:
    """total = sum(terms.values()); info: diagnostics (not summed)."""
    terms: dict[str, float]
    info: dict[str, float] = field(default_factory=dict)

    @property
    def total(self) -> float:
        return float(sum(self.terms.values()))


def smoothed_angle(theta: np.ndarray, dt: float, window_s: float) -> np.ndarray:
    """Centred moving average of ``theta`` over ``window_s`` s (edges: shrinking window), rad."""
    theta = np.asarray(theta, dtype=float)
    n = int(round(window_s / dt)) if dt > 0 else 1
    if n <= 1 or theta.size < n:
        return theta
    kernel = np.ones(n) / n
    num = np.convolve(theta, kernel, mode="same")
    den = np.convolve(np.ones_like(theta), kernel, mode="same")
    return num / den


def amplitude(rec: Recording, w: FitnessWeights) -> float:
    """Turning-point amplitude (largest half-cycle peak of the smoothed angle), rad, uncapped."""
    peaks = half_cycle_peaks(smoothed_angle(rec.theta, rec.dt, w.smooth_s))
    return float(np.max(np.abs(peaks))) if peaks.size else 0.0


def _amplitude_deg(rec: Recording, w: FitnessWeights) -> tuple[float, float]:
    """(capped amplitude, initial amplitude), degrees."""
    amp = min(math.degrees(amplitude(rec, w)), w.amplitude_cap_deg)
    init = math.degrees(abs(float(rec.theta[0]))) if len(rec.theta) else 0.0
    return amp, init


def _base_info(rec: Recording, w: FitnessWeights) -> dict[str, float]:
    amp, init = _amplitude_deg(rec, w)
    return {"theta_max_deg": amp, "theta_init_deg": init, "pumps": float(count_pumps(rec.action))}


def eq70(rec: Recording, w: FitnessWeights) -> FitnessResult:
    info = _base_info(rec, w)
    n = info["pumps"]
    f = (info["theta_max_deg"] - info["theta_init_deg"]) / n if n > 0 else 0.0
    return FitnessResult({"amplitude_per_pump": f}, info)


def eq71(rec: Recording, w: FitnessWeights) -> FitnessResult:
    info = _base_info(rec, w)
    n = info["pumps"]
    gain = info["theta_max_deg"] - info["theta_init_deg"]
    f = math.copysign(gain * gain, gain) / math.sqrt(n) if n > 0 else 0.0
    return FitnessResult({"amplitude_sq_per_sqrt_pump": f}, info)


def _step_effort(rec: Recording, w: FitnessWeights) -> float:
    """sum_t E_t of eq. 72 over every actuated joint (swingbullet.effort.step_effort)."""
    joints = list(rec.joint_names)
    return effort.step_effort(rec, b={j: w.B for j in joints}, c={j: w.C for j in joints}).total


def eq73(rec: Recording, w: FitnessWeights) -> FitnessResult:
    info = _base_info(rec, w)
    amp = info["theta_max_deg"]
    return FitnessResult({"amplitude": w.A * amp * amp, "effort_eq72": -_step_effort(rec, w)}, info)


def eq74(rec: Recording, w: FitnessWeights) -> FitnessResult:
    r = eq73(rec, w)
    r.terms["hand_foot_gap"] = -effort.hand_foot_penalty(rec, weight=w.D)
    return r


def model_effort(rec: Recording) -> float:
    """The modelling group's effort of the episode, J: the recorded rider's effort model.

    standing: eq. 19; seated: eq. 61; pendulum: positive mechanical work
    (:meth:`swingbullet.riders.Rider.model_effort`). Needs ``rec.com_radius``
    (record with energy=True) for a rider with ``effort_needs_com``. A recording
    of a rider that is not registered is refused (UserError).
    """
    from ..riders import get_rider
    return get_rider(rec.meta.get("model")).model_effort(rec)


def discounted_amplitude(amplitude_term: float, efforts: dict[str, float], e_half: float) -> dict[str, float]:
    """Named terms of ``amplitude_term * e_half / (e_half + E)``, E = sum of ``efforts`` (J, each >= 0).

    Terms: ``amplitude`` (the undiscounted amplitude term) and, per effort name, minus its
    share of the discount, ``-amplitude_term * E / (e_half + E) * effort / E``; so the terms sum
    to the discounted score, each effort's term is proportional to its joules, and with no
    effort every effort term is 0. A negative amplitude term is not discounted further.
    """
    if e_half <= 0:
        raise ValueError(f"e_half must be positive, got {e_half}")
    if any(not (v >= 0) for v in efforts.values()):  # also refuses nan
        raise ValueError(f"efforts must be >= 0 J, got {efforts}")
    total = float(sum(efforts.values()))
    cut = max(amplitude_term, 0.0) / (e_half + total)  # discount per joule of effort
    return {"amplitude": float(amplitude_term), **{k: -cut * float(v) for k, v in efforts.items()}}


def effort_preset(rec: Recording, w: FitnessWeights) -> FitnessResult:
    """A theta_max^2 * E_half / (E_half + E), E = W_model model effort + W_work metabolic
    + W_switch switches + W_step eq. 72 (J; see the module docstring and :func:`discounted_amplitude`).

    Terms: ``amplitude`` and each effort's (negative) share of the discount; terms with a zero
    weight are still reported (as 0) so every run's terms line up. The switch count and eq. 72
    are only computed when weighted. ``info`` has the raw efforts and ``effort_J`` (E).
    """
    info = _base_info(rec, w)
    amp = info["theta_max_deg"]
    me = model_effort(rec)
    metabolic = effort.metabolic_energy(rec, efficiency=w.muscle_efficiency).total
    switches = float(len(posture_switches(rec))) if w.W_switch > 0 else 0.0
    step = _step_effort(rec, w) if w.W_step > 0 else 0.0
    efforts = {"model_effort": w.W_model * max(me, 0.0), "metabolic": w.W_work * metabolic,
               "switches": w.W_switch * switches, "effort_eq72": w.W_step * step}
    info.update({"model_effort_J": me, "metabolic_J": metabolic, "posture_switches": switches,
                 "effort_eq72": step, "effort_J": float(sum(efforts.values()))})
    return FitnessResult(discounted_amplitude(w.A * amp * amp, efforts, w.E_half), info)


# presets that need the energy / centre-of-mass read-outs of the episode (slower to record)
NEEDS_COM = {"effort"}


PRESETS: dict[str, Callable[[Recording, FitnessWeights], FitnessResult]] = {
    "eq70": eq70, "eq71": eq71, "eq73": eq73, "eq74": eq74, "effort": effort_preset,
}


# The [fitness] weights each preset reads; a sweep of any other weight changes nothing.
_AMPLITUDE = ("amplitude_cap_deg", "smooth_s")
PRESET_WEIGHTS: dict[str, tuple[str, ...]] = {
    "eq70": _AMPLITUDE, "eq71": _AMPLITUDE, "eq73": _AMPLITUDE + ("A", "B", "C"),
    "eq74": _AMPLITUDE + ("A", "B", "C", "D"),
    # A only scales the effort preset's score (selection and speciation see ranks and ratios): no effect
    "effort": _AMPLITUDE + ("W_model", "W_work", "W_switch", "W_step", "E_half", "muscle_efficiency", "B", "C"),
}


def unused_weight(preset: str, weights: FitnessWeights, name: str) -> str | None:
    """Why changing weight ``name`` cannot change a run under ``preset`` with ``weights``, or None if it can."""
    used = PRESET_WEIGHTS.get(preset, ())
    if name not in used:
        if preset == "effort" and name == "A":
            return "A only scales the effort preset's score, which changes no ranking"
        return f"the {preset} preset reads only {', '.join(used)}"
    if preset == "effort" and name in ("B", "C") and weights.W_step == 0:
        return f"the effort preset reads {name} only through W_step, which is 0 in this config"
    return None


def get_preset(name: str) -> Callable[[Recording, FitnessWeights], FitnessResult]:
    """The preset ``name``; raises UserError listing the known ones."""
    try:
        return PRESETS[name]
    except KeyError:
        raise UserError(f"unknown fitness preset {name!r}: choose one of {', '.join(PRESETS)}") from None


def evaluate(name: str, rec: Recording, weights: FitnessWeights | None = None) -> FitnessResult:
    """Score ``rec`` with preset ``name``."""
    return get_preset(name)(rec, weights or FitnessWeights())
