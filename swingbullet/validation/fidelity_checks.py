"""Checks of the simulation's own fidelity: joint stops and long chains (the time-step and solver
convergence checks are in :mod:`.convergence_checks`).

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

import math

import numpy as np

from ..chain_modes import MAX_OMEGA_DT, needed_rate
from ..controllers import make_controller
from ..params import load_params
from ..riders import get_rider
from ..world import SwingWorld
from .base import CheckResult, Curve, Plot, make_world, record, row, deg, swing_energy
from .convergence_checks import (CONVERGENCE_ABS_DEG, CONVERGENCE_FACTOR, CONVERGENCE_REL, CONVERGENCE_S,
                                 amplitude_share, complete_peaks_deg)
from .energy_checks import ENERGY_THETA0_DEG, ENERGY_TOL, SHADOW_ENERGY_TOL, shadow_energy_record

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
            peaks.append(complete_peaks_deg(record(w, make_controller("none", w), conv_s).theta))
    conv, _, n, _ = amplitude_share(peaks[0], peaks[1])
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
