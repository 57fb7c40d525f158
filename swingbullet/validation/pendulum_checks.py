"""Checks on the variable-length pendulum: period, bang-bang pumping, rest, pivot friction.

The PyBullet pendulum is a 0.01 kg rope link with a 70 kg bob on a prismatic
length joint; the closed forms treat it as a compound pendulum through its
equivalent length I_pivot / (M d) (differs from the bob length by ~1e-5).
"""

from __future__ import annotations

import math

import numpy as np

from .. import analytic
from ..constants import G
from ..controllers import make_controller
from ..theory import LengthHistoryParams, run_length_history
from ..recording import half_cycle_peaks
from .base import (CheckResult, Curve, Plot, deg, make_world, record, row, system_com_state, turning_points,
                   upward_crossings)

PERIOD_TOL = 1e-3  # relative: the bound for the period against the exact elliptic-integral form
MAP_TOL = 0.02  # relative error per half cycle of the amplitude against the exact standing map (issue)
HISTORY_TOL_DEG = 1.0  # deg: largest |theta_PyBullet - theta_scipy| over the run (issue)
REST_TOL_DEG = 1e-7  # deg: a pendulum at rest at theta = 0 must stay there (symmetry, no round-off source)
DAMPING_TOL = 0.05  # relative: friction decay against the viscous / Coulomb laws (issue)

SAMPLE_HZ = "240"  # control (= sampling) rate of the pendulum checks, Hz: 1/4 ms of a 3 s period
# A fast length muscle, so the bang-bang length switches are near-instantaneous as the exact map assumes:
# 1e6 N/m on 70 kg is a 19 Hz muscle, kd near critical, physics at 960 Hz keeps the explicit PD stable
# (sim.muscles = python); the implicit servo gets a 5 ms time constant and no acceleration limit.
FAST_MUSCLE = {"pendulum.length_force": "1e6", "pendulum.length_kp": "1e6", "pendulum.length_kd": "8000",
               "pendulum.length_accel": "1e5", "pendulum.length_tau": "0.005",
               "sim.physics_hz": "960", "sim.control_hz": SAMPLE_HZ}
MAP_THETA0_DEG = 2.0  # deg: start small so several half cycles fit below MAP_MAX_DEG
MAP_MAX_DEG = 90.0  # deg: a rope can go slack above 90 deg (tension < 0); the map is only compared below
HISTORY_L_SQUAT = "2.9"  # m: milder pumping than the default 3.5 m so 20 s stay below ~50 deg
HISTORY_THETA0_DEG = 3.0  # deg
VISCOUS_ZETA = 0.02  # damping ratio of the viscous friction check, -
COULOMB_DROP_DEG = 0.5  # deg per cycle of the Coulomb check
FRICTION_THETA0_DEG = {"viscous": 5.0, "coulomb": 10.0}  # deg: small amplitude, where the laws are linear


def _equivalent(world) -> tuple[float, float, float]:
    """(I_pivot kg m^2, M d kg m, equivalent length I_pivot / (M d) m) at the current posture."""
    d, _, _, _, ic = system_com_state(world)
    mt = world.total_mass
    i_pivot = ic + mt * d * d
    return i_pivot, mt * d, i_pivot / (mt * d)


def check_period(theta0_deg: float, quick: bool) -> CheckResult:
    """Free pendulum (length held at l_stand) released at theta0: mean period vs T = 4 sqrt(L/g) K(m)."""
    duration = 12.0 if quick else 25.0  # s: at least 3 periods (T = 3.2-3.7 s)
    world = make_world("pendulum", **{"sim.theta0_deg": str(theta0_deg), "sim.control_hz": SAMPLE_HZ})
    with world:
        _, _, l_eq = _equivalent(world)
        rec = record(world, make_controller("none", world), duration)
    crossings = upward_crossings(rec.t, rec.theta)
    measured = float(np.diff(crossings).mean())
    exact = analytic.exact_period(l_eq, math.radians(theta0_deg))
    name = f"period_{theta0_deg:g}"
    r = row(name, measured, exact, PERIOD_TOL, "s", notes=f"{len(crossings) - 1} periods, L_eq = {l_eq:.5f} m")
    n = len(crossings) - 1
    plot = Plot(f"{name}: period per cycle", "cycle", "period (s)", [
        Curve("PyBullet", np.arange(n), np.diff(crossings)),
        Curve("exact (elliptic K)", np.arange(n), np.full(n, exact), reference=True)], markers=True)
    return CheckResult([r], [plot])


def _bangbang(quick: bool, overrides: dict[str, str], theta0_deg: float, duration: float):
    world = make_world("pendulum", **{"sim.theta0_deg": str(theta0_deg), "sim.control_hz": SAMPLE_HZ,
                                      **overrides})
    with world:
        rec = record(world, make_controller("bangbang", world), duration)
        p = world.params.pendulum
    return rec, p


def check_bangbang_map(quick: bool) -> CheckResult:
    """Bang-bang pumping (fast muscle) vs the exact map 1 - cos th' = (l_s/l_t)^3 (1 - cos th), per half cycle."""
    rec, p = _bangbang(quick, FAST_MUSCLE, MAP_THETA0_DEG, 9.0 if quick else 20.0)
    peaks = np.abs(half_cycle_peaks(rec.theta))
    meas, pred = [], []
    for a, b in zip(peaks[:-1], peaks[1:]):
        ref = analytic.standing_half_cycle(a, p.l_squat, p.l_stand)
        if deg(ref) > MAP_MAX_DEG:
            break
        meas.append(b)
        pred.append(ref)
    meas, pred = np.array(meas), np.array(pred)
    err = np.abs(meas - pred) / pred
    worst = int(np.argmax(err))
    r = row("bangbang_map", deg(meas[worst]), deg(pred[worst]), MAP_TOL, "deg", error=float(err[worst]),
            notes=f"worst of {len(meas)} half cycles (mean error {err.mean():.4f}); fast muscle "
                  f"kp = {p.length_kp:g} N/m, switches sampled at {SAMPLE_HZ} Hz")
    k = np.arange(1, len(meas) + 1)
    plot = Plot("bangbang_map: amplitude per half cycle", "half cycle", "amplitude (deg)", [
        Curve("PyBullet", k, deg(meas)), Curve("exact map from previous peak", k, deg(pred), reference=True)],
        markers=True)
    return CheckResult([r], [plot])


def check_bangbang_history(quick: bool) -> CheckResult:
    """Bang-bang PyBullet pendulum vs the scipy variable-length model driven by the recorded length history."""
    duration = 8.0 if quick else 20.0
    rec, p = _bangbang(quick, {"pendulum.l_squat": HISTORY_L_SQUAT}, HISTORY_THETA0_DEG, duration)
    j = rec.joint_names.index("length")
    hz = float(SAMPLE_HZ)
    traj = run_length_history(LengthHistoryParams(mass=p.mass, theta0_deg=HISTORY_THETA0_DEG, theta_dot0=0.0,
                                                  duration=float(rec.t[-1]), sample_hz=hz),
                              rec.t, rec.q[:, j])
    n = min(len(traj.t), len(rec.t))
    diff = deg(np.abs(rec.theta[:n] - traj.theta[:n]))
    r = row("bangbang_history", float(deg(np.max(np.abs(rec.theta)))), float(deg(np.max(np.abs(traj.theta)))),
            HISTORY_TOL_DEG, "deg", kind="abs", error=float(diff.max()),
            notes=f"max |theta| compared; error = max trajectory difference over {rec.t[n - 1]:.0f} s, "
                  f"l_squat = {p.l_squat} m, default muscle")
    plot = Plot("bangbang_history: swing angle", "time (s)", "theta (deg)", [
        Curve("PyBullet", rec.t[:n], deg(rec.theta[:n])),
        Curve("scipy, same l(t)", traj.t[:n], deg(traj.theta[:n]), reference=True)])
    return CheckResult([r], [plot])


def check_pendulum_rest(quick: bool) -> CheckResult:
    """A variable pendulum at exactly theta = 0, at rest, under bang-bang: cannot start (l changes nothing at rest)."""
    rec, _ = _bangbang(quick, {}, 0.0, 5.0 if quick else 20.0)
    worst = float(deg(np.max(np.abs(rec.theta))))
    pumped = int(np.count_nonzero(np.diff(np.sign(rec.action[:, 0]))))
    r = row("pendulum_rest", worst, 0.0, REST_TOL_DEG, "deg", kind="abs",
            notes=f"max |theta| over {rec.t[-1]:.0f} s; length switched {pumped} times")
    plot = Plot("pendulum_rest: swing angle", "time (s)", "theta (deg)", [
        Curve("PyBullet", rec.t, deg(rec.theta)), Curve("stays at 0", rec.t, 0 * rec.t, reference=True)])
    return CheckResult([r], [plot])


def _peaks(rec) -> tuple[np.ndarray, np.ndarray]:
    """Positive turning points (t s, theta rad) of a free swing."""
    t, a = turning_points(rec.t, rec.theta)
    keep = a > 0
    return t[keep], a[keep]


def check_friction_viscous(quick: bool) -> CheckResult:
    """Viscous pivot friction c: logarithmic decrement per cycle vs 2 pi zeta / sqrt(1 - zeta^2)."""
    theta0 = FRICTION_THETA0_DEG["viscous"]
    probe = make_world("pendulum")
    with probe:
        i_pivot, md, _ = _equivalent(probe)
    c = VISCOUS_ZETA * 2.0 * math.sqrt(md * G * i_pivot)
    world = make_world("pendulum", **{"sim.theta0_deg": str(theta0), "sim.control_hz": SAMPLE_HZ,
                                      "pendulum.pivot_viscous": f"{c:.9g}"})
    with world:
        rec = record(world, make_controller("none", world), 12.0 if quick else 30.0)
    tp, ap = _peaks(rec)
    slope = np.polyfit(np.arange(len(ap)), np.log(ap), 1)[0]
    zeta = analytic.damping_ratio(c, i_pivot, md * G)
    ref = -math.log(analytic.viscous_decay_ratio(zeta))
    r = row("friction_viscous", -slope, ref, DAMPING_TOL, "-",
            notes=f"log decrement per cycle, {len(ap)} peaks, c = {c:.3g} N m s/rad, zeta = {zeta:.4f}, "
                  f"theta0 = {theta0:g} deg")
    law = ap[0] * np.exp(-ref * np.arange(len(ap)))
    plot = Plot("friction_viscous: positive peaks", "time (s)", "amplitude (deg)", [
        Curve("PyBullet", tp, deg(ap)), Curve("exp(-2 pi zeta n / sqrt(1-zeta^2))", tp, deg(law), reference=True)],
        markers=True)
    return CheckResult([r], [plot])


def check_friction_coulomb(quick: bool) -> CheckResult:
    """Dry pivot friction tau_f: amplitude drop per cycle vs 4 tau_f / (M g d)."""
    theta0 = FRICTION_THETA0_DEG["coulomb"]
    probe = make_world("pendulum")
    with probe:
        _, md, _ = _equivalent(probe)
        mass = probe.total_mass
    tau_f = math.radians(COULOMB_DROP_DEG) * md * G / 4.0
    world = make_world("pendulum", **{"sim.theta0_deg": str(theta0), "sim.control_hz": SAMPLE_HZ,
                                      "pendulum.pivot_coulomb": f"{tau_f:.9g}"})
    with world:
        rec = record(world, make_controller("none", world), 12.0 if quick else 30.0)
    tp, ap = _peaks(rec)
    slope = np.polyfit(np.arange(len(ap)), ap, 1)[0]
    ref = analytic.coulomb_drop_per_cycle(tau_f, mass, md / mass)
    r = row("friction_coulomb", deg(-slope), deg(ref), DAMPING_TOL, "deg",
            notes=f"amplitude drop per cycle, {len(ap)} peaks, tau_f = {tau_f:.3g} N m, theta0 = {theta0:g} deg")
    law = ap[0] - ref * np.arange(len(ap))
    plot = Plot("friction_coulomb: positive peaks", "time (s)", "amplitude (deg)", [
        Curve("PyBullet", tp, deg(ap)), Curve("A0 - 4 tau_f n / (M g d)", tp, deg(law), reference=True)],
        markers=True)
    return CheckResult([r], [plot])
