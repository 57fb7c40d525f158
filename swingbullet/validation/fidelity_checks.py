"""Checks of the simulation's own fidelity: time-step convergence, joint stops, long chains.

- ``convergence``: each built-in rider's own controller (pendulum bang-bang, the
  humanoids' heuristic) at the default physics rate and at 4x it, from the same
  start; the turning-point amplitude of every half cycle over 12 s must agree
  within 2 % or 0.5 deg (the issue's tolerance). The same actions are decided
  at the same 60 Hz control steps, so what differs is the integration.
- ``solver``: the same half-cycle amplitudes at the default constraint-solver
  iterations vs 1000 iterations to a residual of 1e-9 (same rate), same tolerance:
  the solver's early stop changes the motion no more than the step may.
- ``convergence_genome``: a GA genome evolved on the pendulum (a few quick
  generations, fixed seed) replayed at 4x the rate: fitness within 5 %.
- ``joint_stops``: every actuated joint pushed to both ends of its range for 2 s
  each, in target mode at the defaults (the servos aim 1 deg inside the stops)
  and under full torque in torque mode at the rider's least torque-mode rate:
  at most 3 deg past a stop at impact, at most 0.25 deg once pressed against it
  (the pendulum's length: 3 cm and 1 cm).
- ``long_chain``: a 16-link (quick: 8) seated chain, hands on it, at the least rate
  the chain check allows (:mod:`swingbullet.chain_modes`): 20 s of the heuristic
  without a blow-up, the passive energy balance of the ``energy_*`` checks (over
  60 s; quick: 10 s), and held still, the half-cycle amplitudes at the rate vs 4x.
- ``long_chains``: the same for 32 and 64 links (quick: 32 links, 2 s pumping, 5 s
  passive, 3 s held still). Cost grows as links x rate, about links^2.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from ..chain_modes import MAX_OMEGA_DT, needed_rate
from ..controllers import make_controller
from ..params import load_params
from ..recording import half_cycle_peaks
from ..riders import get_rider
from ..world import SwingWorld
from .base import CheckResult, Curve, Plot, Row, deg, make_world, record, row, swing_energy
from .energy_checks import ENERGY_THETA0_DEG, ENERGY_TOL, SHADOW_ENERGY_TOL, shadow_energy_record

CONVERGENCE_REL = 0.02  # relative, per half-cycle amplitude (issue)
CONVERGENCE_ABS_DEG = 0.5  # deg: or this, whichever is larger
CONVERGENCE_FACTOR = 4  # the finer rate is this many times the default
CONVERGENCE_CAP_DEG = 150.0  # deg: half cycles above this are not compared: near the top an amplitude is
# ill-conditioned (d theta = dE / (M g d sin theta): at 173 deg 8x as sensitive to energy as at 90 deg)
CONVERGENCE_S = 12.0  # s of simulated pumping (quick: 6)
CONVERGENCE_CASES = {"pendulum": "bangbang", "standing": "heuristic", "seated": "heuristic"}
SOLVER_STRICT_ITERATIONS = 1000  # the ``solver`` check's reference: this many constraint-solver iterations
SOLVER_STRICT_RESIDUAL = 1e-9  # and this least-squares residual (PyBullet's default 1e-7)
GENOME_TOL = 0.05  # relative fitness change at 4x the rate (issue)
STOP_TOL_DEG = 3.0  # deg past a stop at impact under full torque (issue)
STOP_HOLD_TOL_DEG = 0.25  # deg past a stop once pressed against it (issue)
STOP_TOL_M = 0.03  # m: the pendulum's length past its stop at impact
STOP_HOLD_TOL_M = 0.01  # m: and once pressed against it
STOP_VARIANTS = {"pendulum": {}, "standing": {}, "standing_chain": {"swing.kind": "chain"}, "seated": {},
                 "seated_arms": {"seated.arms": "true"}}
MAX_PROBE_HZ = 12000.0  # Hz: the rate a long chain's modes are computed at (any rate the chain check allows)
STOP_PUSH_S = 2.0  # s pushing to each side; the second half counts as pressed against the stop
LONG_CHAIN_PUMP_S = 20.0  # s of the seated heuristic on a long chain
LONG_CHAINS = (32, 64)  # links of the long_chains check (quick: the first, with short runs)


def _peaks_deg(model: str, controller: str, duration: float, **over: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    world = make_world(model, **over)
    with world:
        rec = record(world, make_controller(controller, world), duration)
    return np.abs(deg(half_cycle_peaks(rec.theta))), rec.t, deg(rec.theta)


def _amplitude_row(name: str, coarse: np.ndarray, fine: np.ndarray, what: str) -> Row:
    """The worst half-cycle amplitude difference of ``coarse`` from ``fine`` (deg) as a share of max(0.5 deg,
    2 % of ``fine``), up to the first half cycle above the cap; inf if they count different half cycles."""
    n = n_all = min(len(coarse), len(fine))
    above = np.maximum(coarse[:n], fine[:n]) > CONVERGENCE_CAP_DEG
    n = int(np.argmax(above)) if np.any(above) else n
    allow = np.maximum(CONVERGENCE_ABS_DEG, CONVERGENCE_REL * fine[:n])
    share = np.abs(coarse[:n] - fine[:n]) / allow
    k = int(np.argmax(share)) if n else 0
    worst = float(share[k]) if n and (len(coarse) == len(fine) or n < n_all) else math.inf
    capped = f" (then over {CONVERGENCE_CAP_DEG:g} deg: not compared)" if n < n_all else ""
    return row(name, worst, 0.0, 1.0, "-", kind="share", error=worst,
               notes=f"{what}, {n} half cycles{capped}; worst: half cycle {k + 1}, {coarse[k]:.2f} vs "
                     f"{fine[k]:.2f} deg (share of max(0.5 deg, 2 %))" if n else "no half cycles")


def check_convergence(quick: bool) -> CheckResult:
    """Half-cycle amplitudes at the default physics rate vs 4x it, every built-in rider."""
    duration = CONVERGENCE_S / 2 if quick else CONVERGENCE_S
    rows, plots = [], []
    for model, controller in CONVERGENCE_CASES.items():
        hz = load_params(model).sim.physics_hz
        coarse, t0, th0 = _peaks_deg(model, controller, duration, **{"sim.physics_hz": f"{hz:g}"})
        fine, t1, th1 = _peaks_deg(model, controller, duration, **{"sim.physics_hz": f"{CONVERGENCE_FACTOR * hz:g}"})
        rows.append(_amplitude_row(f"convergence.{model}", coarse, fine,
                                   f"{controller}, {duration:g} s at {hz:g} vs {CONVERGENCE_FACTOR * hz:g} Hz"))
        plots.append(Plot(f"convergence.{model}: swing angle", "time (s)", "deg", [
            Curve(f"{hz:g} Hz", t0, th0), Curve(f"{CONVERGENCE_FACTOR * hz:g} Hz", t1, th1, reference=True)]))
    return CheckResult(rows, plots)


def check_solver(quick: bool) -> CheckResult:
    """Half-cycle amplitudes at the default solver iterations vs a strict solver (same rate), every rider."""
    duration = CONVERGENCE_S / 2 if quick else CONVERGENCE_S
    rows, plots = [], []
    strict = {"sim.solver_iterations": f"{SOLVER_STRICT_ITERATIONS}", "sim.solver_residual": f"{SOLVER_STRICT_RESIDUAL:g}"}
    for model, controller in CONVERGENCE_CASES.items():
        its = load_params(model).sim.solver_iterations
        coarse, t0, th0 = _peaks_deg(model, controller, duration)
        fine, t1, th1 = _peaks_deg(model, controller, duration, **strict)
        rows.append(_amplitude_row(f"solver.{model}", coarse, fine,
                                   f"{controller}, {duration:g} s, {its} vs {SOLVER_STRICT_ITERATIONS} solver "
                                   f"iterations (residual {SOLVER_STRICT_RESIDUAL:g})"))
        plots.append(Plot(f"solver.{model}: swing angle", "time (s)", "deg", [
            Curve(f"{its} iterations", t0, th0),
            Curve(f"{SOLVER_STRICT_ITERATIONS} iterations", t1, th1, reference=True)]))
    return CheckResult(rows, plots)


def check_convergence_genome(quick: bool) -> CheckResult:
    """An evolved pendulum GA genome's fitness at the default rate and at 4x it."""
    from ..evolution.evaluate import Evaluator
    from ..evolution.ga import GeneticAlgorithm
    from ..evolution.run_config import default_config_path, load_run_config
    from ..evolution.runner import spec_for
    episode, pop, gens = (10.0, 12, 2) if quick else (20.0, 40, 5)
    rc = load_run_config(default_config_path("ga", "pendulum")).with_overrides(episode_s=episode)
    world = SwingWorld(load_params("pendulum"))
    hz = world.params.sim.physics_hz
    mlp = rc.ga.mlp(len(world.observation_names), len(world.action_names))
    world.close()
    ga = GeneticAlgorithm(dataclasses.replace(rc.ga, population_size=pop), mlp, seed=1)
    spec = spec_for(rc, mlp.as_dict())
    best: tuple[float, Any, Any] = (-math.inf, None, None)
    with Evaluator(spec) as ev:
        for _ in range(gens):
            res = ev.evaluate(list(ga.population.items()))
            fit = {k: (r.fitness if r.ok else -math.inf) for k, r in res.items()}
            key = max(fit, key=lambda k: (fit[k], -k))
            if fit[key] > best[0]:
                best = (fit[key], ga.population[key].copy(), res[key])
            ga.reproduce({k: (v if math.isfinite(v) else -1e9) for k, v in fit.items()})
    over = dict(rc.param_overrides)
    fine_rc = rc.with_overrides(param_overrides={**over, "sim.physics_hz": f"{CONVERGENCE_FACTOR * hz:g}"})
    with Evaluator(spec_for(fine_rc, mlp.as_dict())) as ev:
        fine = ev.evaluate([(0, best[1])])[0]
    f0, f1 = best[0], fine.fitness
    err = abs(f0 - f1) / max(abs(f1), 1e-9) if fine.ok else math.inf
    i0, i1 = best[2].info, fine.info
    return CheckResult([row("convergence_genome", f0, f1, GENOME_TOL, "-", kind="relative", error=err,
                            notes=f"best of a {pop} x {gens} GA run (seed 1, {episode:g} s episodes, eq. 71) at "
                                  f"{hz:g} Hz vs {CONVERGENCE_FACTOR * hz:g} Hz: {i0.get('theta_max_deg', 0):.1f} vs "
                                  f"{i1.get('theta_max_deg', 0):.1f} deg in {i0.get('pumps', 0):g} vs "
                                  f"{i1.get('pumps', 0):g} length changes")])


def _stop_run(model: str, over: dict[str, str]) -> tuple[float, float, bool]:
    """(worst past a stop at any time, worst once pressed, prismatic) in rad or m, pushing both ways."""
    world = SwingWorld(load_params(model, overrides=over))
    with world:
        lim = {j.name: (j.lower, j.upper, j.unit == "m") for j in world.joints if j.limited and not j.torque_only}
        n = int(round(STOP_PUSH_S / world.control_dt))
        worst = hold = 0.0
        prismatic = any(p for _, _, p in lim.values())
        for sign in (1.0, -1.0):
            for k in range(n):
                world.step(np.full(len(world.joint_names), sign))
                q = dict(zip(world.joint_names, world.joint_positions()))
                for name, (lo, hi, _) in lim.items():
                    past = max(lo - q[name], q[name] - hi)
                    worst = max(worst, past)
                    if k >= n // 2:
                        hold = max(hold, past)
    return worst, hold, prismatic


def check_joint_stops(quick: bool) -> CheckResult:
    """Joints pushed into their stops: target mode at the defaults, full torque in torque mode."""
    rows = []
    for name, over in STOP_VARIANTS.items():
        model = name.split("_")[0]
        rider = get_rider(model)
        # every rider also in torque mode, at the slowest rate at which it holds its stops (or its default)
        hz = max(rider.torque_mode_min_hz, load_params(model).sim.physics_hz)
        modes = {"target": dict(over),
                 "torque": {**over, "sim.control_mode": "torque", "sim.physics_hz": f"{hz:g}"}}
        for mode, o in modes.items():
            worst, hold, prismatic = _stop_run(model, o)
            if prismatic:
                tol, hold_tol, unit, conv = STOP_TOL_M, STOP_HOLD_TOL_M, "m", 1.0
            else:
                tol, hold_tol, unit, conv = STOP_TOL_DEG, STOP_HOLD_TOL_DEG, "deg", math.degrees(1.0)
            hz = o.get("sim.physics_hz", f"{load_params(model).sim.physics_hz:g}")
            rows.append(row(f"joint_stops.{name}.{mode}", worst * conv, 0.0, tol, unit, kind="absolute",
                            error=max(worst * conv, 0.0),
                            notes=f"{mode} mode at {hz} Hz, every joint pushed to each end for {STOP_PUSH_S:g} s: "
                                  f"most past a stop at any time"))
            rows.append(row(f"joint_stops.{name}.{mode}.held", hold * conv, 0.0, hold_tol, unit, kind="absolute",
                            error=max(hold * conv, 0.0), notes="most past a stop while pressed against it"))
    return CheckResult(rows)


def check_long_chain(quick: bool) -> CheckResult:
    """A long seated chain, hands on it (without them the rider tips over the lowest hinge from 9 links:
    :func:`swingbullet.chain_modes.check_upright`), at the least physics rate the chain check allows:
    pumping stays stable, the passive energy balance (as the ``energy_*`` checks) holds, and held still
    the half-cycle amplitudes converge in the step (as ``convergence``, the rate vs 4x)."""
    links, passive_s, conv_s = (8, 10.0, 6.0) if quick else (16, 60.0, CONVERGENCE_S)
    return _long_chain(links, LONG_CHAIN_PUMP_S, passive_s, conv_s)


def check_long_chains(quick: bool) -> CheckResult:
    """``long_chain`` for the longest chains, 32 and 64 links (quick: 32 links, short runs)."""
    if quick:
        return _long_chain(LONG_CHAINS[0], 2.0, 5.0, 3.0)
    rows, plots = [], []
    for links in LONG_CHAINS:
        res = _long_chain(links, LONG_CHAIN_PUMP_S, 60.0, CONVERGENCE_S)
        rows += res.rows
        plots += res.plots
    return CheckResult(rows, plots)


def _long_chain(links: int, pump_s: float, passive_s: float, conv_s: float) -> CheckResult:
    """The ``long_chain`` rows for a chain of ``links`` links: ``pump_s`` s of the heuristic, the passive
    balance over ``passive_s`` s, the held-still amplitudes over ``conv_s`` s at the rate and 4x."""
    base = {"swing.links": str(links), "seated.arms": "true"}
    probe = make_world("seated", **base, **{"sim.physics_hz": f"{MAX_PROBE_HZ:g}"})
    with probe:
        omega = probe.chain_omega
    hz = needed_rate(omega, probe.params.sim.control_hz)
    world = make_world("seated", **base, **{"sim.physics_hz": f"{hz:g}"})
    with world:
        rec = record(world, make_controller("heuristic", world), pump_s)
        e_swing = swing_energy(world, math.radians(ENERGY_THETA0_DEG))
        held, shadow, _ = shadow_energy_record(world, passive_s)
    peaks = []
    for rate in (hz, CONVERGENCE_FACTOR * hz):
        w = make_world("seated", **base, **{"sim.physics_hz": f"{rate:g}", "sim.theta0_deg": f"{ENERGY_THETA0_DEG:g}"})
        with w:
            peaks.append(np.abs(deg(half_cycle_peaks(record(w, make_controller("none", w), conv_s).theta))))
    n = min(len(p) for p in peaks)
    conv = float(np.max(np.abs(peaks[0][:n] - peaks[1][:n]) /
                        np.maximum(CONVERGENCE_ABS_DEG, CONVERGENCE_REL * peaks[1][:n]))) if n else math.inf
    amp = float(np.max(np.abs(deg(rec.theta))))
    bal = float(np.max(np.abs(shadow)) / e_swing)
    bal_end = float(np.max(np.abs(held.energy_balance_error())) / e_swing)
    mode = f"{links} links, hands on the chain, at {hz:g} Hz (fastest mode {omega / (2 * math.pi):.0f} Hz)"
    return CheckResult([
        row(f"long_chain.{links}", omega / hz, 0.0, MAX_OMEGA_DT, "-", kind="absolute", error=omega / hz,
            notes=f"{mode}: {pump_s:g} s of the seated heuristic without a blow-up, amplitude {amp:.1f} deg"),
        row(f"long_chain.{links}.energy", bal, 0.0, SHADOW_ENERGY_TOL, "-", kind="share", error=bal,
            notes=f"{mode}, held still {passive_s:g} s from {ENERGY_THETA0_DEG:g} deg: E' - E'0 - muscle work (E' "
                  f"step-corrected), share of the swing energy {e_swing:.1f} J"),
        row(f"long_chain.{links}.energy.step_end", bal_end, 0.0, ENERGY_TOL, "-", kind="share", error=bal_end,
            notes="the same with E read at step ends"),
        row(f"long_chain.{links}.convergence", conv, 0.0, 1.0, "-", kind="share", error=conv,
            notes=f"held still {conv_s:g} s from {ENERGY_THETA0_DEG:g} deg, {n} half-cycle amplitudes at {hz:g} vs "
                  f"{CONVERGENCE_FACTOR * hz:g} Hz, worst as a share of max({CONVERGENCE_ABS_DEG:g} deg, "
                  f"{CONVERGENCE_REL:.0%})")],
        [Plot(f"long_chain.{links}: energy change held still", "time (s)", "J", [
            Curve("E - E0 - muscle work", held.t, held.energy_balance_error()),
            Curve("conserved", held.t, 0 * held.t, reference=True)])])
