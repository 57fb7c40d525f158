"""Checks on the humanoid riders: standing growth, seated eq. 58, pumping from rest (energy: energy_checks,
chain modes: chain_checks).

Body rotation of a non-rigid rider. Eq. 58 and the fast-rotation increment are
written for a rigid body turning by beta about its own centre of mass relative
to the rope. For the PyBullet swing (rod or chain, seat and rider) the exact
statement is L = M d^2 theta' + L_c, dL/dt = -M g d sin(theta), with theta the
angle of the pivot-to-COM line (``SwingWorld.swing_angle``), d its length and L_c
the angular momentum about the system COM. Eq. 58 follows with I1 = M d^2,
I2 = I_c and I_c (theta' + beta') = L_c, so the body rotation compared here is
beta(t) = integral of (L_c / I_c - theta') dt, the mean rotation of the body
relative to the COM line; for a rigid body it is its angle relative to the rope.
What eq. 58 then leaves out is only the change of d and I_c with posture.
"""

from __future__ import annotations

import math

import numpy as np

from .. import analytic
from ..controllers import make_controller
from ..mass_properties import inertia_about_com
from ..theory import BodyHistoryParams, run_body_history
from ..recording import half_cycle_peaks
from .base import (CheckResult, Curve, FunctionController, Plot, deg, make_world, record, row,
                   system_com_state)


CONTROL_HZ = "240"  # control and sampling rate of the humanoid scenarios, Hz
RIGID_TOL = 0.015  # relative, full-cycle (1 - cos) ratio vs the rigid-rider formula (measured 0.6 %: the stand
# takes ~0.03 s, starting at the bottom, and turns the segments); see the check's docstring and its ablation
RIGID_GAIN_TOL = 0.1  # relative, the gain (ratio - 1) vs the formula's (measured 6 % short at 3840 Hz)
RIGID_THETA0_DEG = 10.0  # deg
RIGID_MAX_DEG = 70.0  # deg: compare cycles below this, where the 3000 N m caps never saturate
# Standing rider as close to the rigid-rider assumptions as the model allows: near-massless rod and seat
# (the formula has a massless rope), fast stiff leg muscles (near-instantaneous squat / stand).
RIGID_SCENARIO = {"swing.kind": "rod", "swing.rope_mass": "0.01", "swing.seat_mass": "0.01",
                  "standing.max_speed_deg": "2000", "standing.knee_torque": "3000", "standing.hip_torque": "3000",
                  "standing.ankle_torque": "3000", "standing.kp": "20000", "standing.kd": "60",
                  "standing.squat_knee_deg": "40", "sim.control_hz": CONTROL_HZ, "sim.physics_hz": "3840"}
# A shallow 40 deg squat (default 80): the segments turn less (closer to a rigid rider) and the swing grows
# slowly, so ~8 full cycles fit below RIGID_MAX_DEG instead of 2.
SETTLE_S = 1.0  # s a held posture is given to settle before its geometry is read

SEATED_HISTORY_TOL_DEG = 1.0  # deg: max |theta_PyBullet - theta_eq58| over 20 s (issue)
SEATED_THETA0_DEG = 5.0  # deg
# Hip sine about -10 deg, +-10 deg at the swing's natural frequency: eq. 58 holds d and I_c fixed, and this
# keeps them within 2 cm and 14 % (+-20 deg gives 7 cm and 29 % and a 0.95 deg trajectory error over 20 s).
SEATED_HIP_MEAN_DEG = -10.0  # deg: trunk rotation centre (leaned back a little)
SEATED_HIP_AMP_DEG = 10.0  # deg: hip sine amplitude
INCREMENT_TOL = 0.05  # relative, fast rotation vs the corrected increment (issue)
INCREMENT_HIP_DEG = -40.0  # deg: the fast lean back
INCREMENT_WINDOW_S = 0.1  # s: rotation done, gravity has barely acted (omega^2 t^2 / 2 ~ 2 %)
FAST_HIP = {"swing.kind": "rod", "seated.max_speed_deg": "3000", "seated.hip_torque": "5000",
            "seated.max_accel_deg": "1e6",
            "seated.kp": "20000", "seated.kd": "60", "sim.control_hz": CONTROL_HZ}

FROM_REST_MIN_DEG = 2.0  # deg: the seated rider from rest must reach at least this amplitude


# --------------------------------------------------------------------------- standing rigid rider

def _posture_geometry(world, posture: str) -> tuple[float, float]:
    """(pivot-to-rider-COM distance m, rider radius of gyration about its COM m) holding ``posture`` at rest."""
    world.reset(0.0)
    a = world.action_for(world.posture(posture))
    for _ in range(int(round(SETTLE_S / world.control_dt))):
        world.step(a)
    m, inertia, _ = inertia_about_com(world)
    return world.com_radius(), math.sqrt(inertia / m)


class _EarlyStand:
    """Bang-bang that stands ``lead_s`` before the bottom (predicted as |theta / theta_dot| < lead_s)."""

    def __init__(self, world, lead_s: float) -> None:
        self._bb = make_controller("bangbang", world)
        self._high = world.action_for(world.posture("stand"))
        self.lead_s = lead_s

    def reset(self) -> None:
        self._bb.reset()

    def act(self, obs: np.ndarray) -> np.ndarray:
        th, thd = float(obs[0]), float(obs[1])
        if th * thd < 0 and abs(th) < self.lead_s * abs(thd):
            return self._high
        return self._bb.act(obs)


def rigid_gain(overrides: dict[str, str], lead_s: float = 0.0, duration: float = 20.0) -> dict:
    """Standing bang-bang in the ``overrides`` scenario: measured (1 - cos) ratio per half cycle vs the formula.

    Returns ``measured``, ``reference`` ((l_s/l_t)(l_s^2 + k_s^2)/(l_t^2 + k_t^2) with the radii measured in
    this scenario), ``gain_share`` ((measured - 1)/(reference - 1)), ``cycles`` (full cycles averaged),
    ``l_t``, ``l_s``, ``k_t``, ``k_s`` (m) and ``peaks`` (rad) and ``ref_mean_k``.
    ``lead_s`` > 0 stands that long before the bottom (a stand that straddles the bottom).
    """
    world = make_world("standing", **{**overrides, "sim.theta0_deg": str(RIGID_THETA0_DEG)})
    with world:
        l_t, k_t = _posture_geometry(world, "stand")
        l_s, k_s = _posture_geometry(world, "squat")
        world.reset(math.radians(RIGID_THETA0_DEG))
        ctl = _EarlyStand(world, lead_s) if lead_s > 0 else make_controller("bangbang", world)
        rec = record(world, ctl, duration)
    ref = (l_s / l_t) * (l_s ** 2 + k_s ** 2) / (l_t ** 2 + k_t ** 2)
    peaks = np.abs(half_cycle_peaks(rec.theta))[1:-1]  # first: the release, before any pump; last: cut short
    if np.any(deg(peaks) > RIGID_MAX_DEG):
        peaks = peaks[: int(np.argmax(deg(peaks) > RIGID_MAX_DEG))]
    one_minus_cos = 1.0 - np.cos(peaks)
    n_pairs = (len(peaks) - 1) // 2
    if n_pairs < 1:
        raise RuntimeError(f"standing_rigid: only {len(peaks)} usable half cycles")
    full = one_minus_cos[2:2 * n_pairs + 1:2] / one_minus_cos[0:2 * n_pairs - 1:2]
    measured = float(np.exp(np.mean(np.log(full)) / 2.0))
    return {"measured": measured, "reference": ref, "gain_share": (measured - 1.0) / (ref - 1.0),
            "cycles": n_pairs, "l_t": l_t, "l_s": l_s, "k_t": k_t, "k_s": k_s, "peaks": peaks,
            "ref_mean_k": analytic.rigid_rider_ratio(l_s, l_t, 0.5 * (k_s + k_t))}


# The ablation of tools/standing_gain_ablation.py: name -> (overrides, stand lead s). Measured (20 s, README):
# the gain share rises with the physics rate, 0.67 (960 Hz) 0.85 (1920) 0.94 (3840) 0.95 (7680); standing
# 0.05 s before the bottom adds ~0.02-0.35; a squat of 20 deg instead of 40 reaches 0.96 at 960 Hz.
_RIGID_960 = {**RIGID_SCENARIO, "sim.physics_hz": "960"}
ABLATION_CASES: dict[str, tuple[dict[str, str], float]] = {
    "check scenario at 960 Hz physics": (_RIGID_960, 0.0),
    "physics 1920 Hz": ({**RIGID_SCENARIO, "sim.physics_hz": "1920"}, 0.0),
    "physics 3840 Hz (the check)": (RIGID_SCENARIO, 0.0),
    "physics 7680 Hz": ({**RIGID_SCENARIO, "sim.physics_hz": "7680"}, 0.0),
    "960 Hz, stand 0.025 s before the bottom": (_RIGID_960, 0.025),
    "960 Hz, stand 0.05 s before the bottom": (_RIGID_960, 0.05),
    "3840 Hz, stand 0.05 s before the bottom": (RIGID_SCENARIO, 0.05),
    "960 Hz, muscles 8000 deg/s": ({**_RIGID_960, "standing.max_speed_deg": "8000"}, 0.0),
    "3840 Hz, muscles 8000 deg/s": ({**RIGID_SCENARIO, "standing.max_speed_deg": "8000"}, 0.0),
    "960 Hz, default muscles (360 deg/s, kp 3000)": (
        {k: v for k, v in _RIGID_960.items() if not k.startswith("standing.") or k == "standing.squat_knee_deg"},
        0.0),
    "960 Hz, squat 20 deg (less segment rotation)": ({**_RIGID_960, "standing.squat_knee_deg": "20"}, 0.0),
    "960 Hz, squat 60 deg": ({**_RIGID_960, "standing.squat_knee_deg": "60"}, 0.0),
    "960 Hz, 2-link chain instead of the rod": ({**_RIGID_960, "swing.kind": "chain", "swing.links": "2"}, 0.0),
}


def check_standing_rigid(quick: bool) -> CheckResult:
    """Standing bang-bang: (1 - cos theta) ratio per half cycle vs the rigid-rider formula.

    Assumptions of the formula and how the scenario meets them: massless rope (rod
    and seat 0.01 kg); squat at the turning point and stand at the bottom, fast
    (2000 deg/s joint targets, stiff 3000 N m legs: the 40 deg knee change takes
    ~0.03 s of a 2.3 s period); the rider turns with the rope as one rigid body.
    The last is only approximate: squatting turns the shank, thigh and torso by
    different amounts, which at a turning point shifts the swing like a seated
    pump, forward on one side and backward on the other. The ratio is therefore
    taken over full cycles (two half cycles, geometric mean), where that cancels.
    The rider's radius of gyration differs between the postures (k_t, k_s), so the
    reference is the formula's general form (l_s/l_t)(l_s^2 + k_s^2)/(l_t^2 + k_t^2),
    which is ``analytic.rigid_rider_ratio`` for k_s = k_t.

    Physics at 3840 Hz: the stiff PD muscles (kp 20000 N m/rad) are integrated explicitly
    with the physics step, and the ablation (tools/standing_gain_ablation.py) measured that
    this is what took a third off the gain at 960 Hz (gain share 0.67 at 960 Hz, 0.94 at
    3840, 0.95 at 7680). The rest (~5 %) is the stand's finite duration starting at the bottom.
    """
    g = rigid_gain(RIGID_SCENARIO, duration=10.0 if quick else 20.0)
    measured, ref, peaks = g["measured"], g["reference"], g["peaks"]
    r = row("standing_rigid", measured, ref, RIGID_TOL, "-",
            notes=f"(1-cos) ratio per half cycle, mean over {g['cycles']} full cycles; l_t = {g['l_t']:.4f}, "
                  f"l_s = {g['l_s']:.4f} m, k_t = {g['k_t']:.4f}, k_s = {g['k_s']:.4f} m; rigid_rider_ratio(mean k) "
                  f"= {g['ref_mean_k']:.4f}, point mass {(g['l_s'] / g['l_t']) ** 3:.4f}; physics 3840 Hz")
    gain = row("standing_rigid.gain", measured - 1.0, ref - 1.0, RIGID_GAIN_TOL, "-",
               notes="the gain part (ratio - 1): short of the formula by the stand's finite duration (it starts "
                     "at the bottom); at 960 Hz physics it was a third short (integration of the stiff muscles)")
    k = np.arange(len(peaks))
    one_minus_cos = 1.0 - np.cos(peaks)
    plot = Plot("standing_rigid: amplitude per half cycle", "half cycle", "amplitude (deg)", [
        Curve("PyBullet", k, deg(peaks)),
        Curve("rigid-rider map from the first", k,
              deg(np.arccos(np.clip(1 - one_minus_cos[0] * ref ** k, -1, 1))), reference=True)], markers=True)
    return CheckResult([r, gain], [plot])


# --------------------------------------------------------------------------- seated eq. 58

def _record_com(world, controller, duration: float) -> dict[str, np.ndarray]:
    """Step ``world`` under ``controller``; per control step t, theta, theta_dot, d, L_c, I_c, hip angle."""
    n = int(round(duration / world.control_dt))
    out = {k: np.zeros(n + 1) for k in ("t", "theta", "theta_dot", "d", "lc", "ic", "hip")}
    controller.reset()
    hip = world.joint_names.index("hip")
    obs = world.observation()
    for k in range(n + 1):
        d, th, thd, lc, ic = system_com_state(world)
        for key, v in zip(("t", "theta", "theta_dot", "d", "lc", "ic", "hip"),
                          (k * world.control_dt, th, thd, d, lc, ic, obs[2 + hip])):
            out[key][k] = v
        if k < n:
            world.step(controller.act(obs))
            obs = world.observation()
    rate = out["lc"] / out["ic"] - out["theta_dot"]
    out["beta"] = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(out["t"]))])
    return out


def _natural_omega(world) -> float:
    """sqrt(M g d / I_pivot) of the swing at rest in its start posture, rad/s."""
    world.reset(0.0)
    d, _, _, _, ic = system_com_state(world)
    from ..constants import G
    return math.sqrt(world.total_mass * G * d / (ic + world.total_mass * d * d))


def check_seated_history(quick: bool) -> CheckResult:
    """Seated rider on a rod, trunk turned by a hip sine: PyBullet theta(t) vs eq. 58 with the same beta(t)."""
    duration = 8.0 if quick else 20.0
    world = make_world("seated", **{"swing.kind": "rod", "sim.control_hz": CONTROL_HZ})
    with world:
        omega = _natural_omega(world)
        knee = world.posture("upright")["knee"]

        def action(t: float) -> np.ndarray:
            hip = math.radians(SEATED_HIP_MEAN_DEG + SEATED_HIP_AMP_DEG * math.sin(omega * t))
            return world.action_for({"hip": hip, "knee": knee})
        world.reset(math.radians(SEATED_THETA0_DEG))
        rec = _record_com(world, FunctionController(world, action), duration)
        mass = world.total_mass
    length, i_body = float(rec["d"].mean()), float(rec["ic"].mean())
    traj = run_body_history(BodyHistoryParams(length=length, total_mass=mass, i_body=i_body,
                                              theta0_deg=float(deg(rec["theta"][0])),
                                              theta_dot0=float(rec["theta_dot"][0]), duration=float(rec["t"][-1]),
                                              sample_hz=float(CONTROL_HZ)), rec["t"], rec["beta"])
    n = min(len(traj.t), len(rec["t"]))
    diff = deg(np.abs(traj.theta[:n] - rec["theta"][:n]))
    r = row("seated_history", float(deg(np.max(np.abs(rec["theta"])))), float(deg(np.max(np.abs(traj.theta)))),
            SEATED_HISTORY_TOL_DEG, "deg", kind="abs", error=float(diff.max()),
            notes=f"max |theta| compared; error = max trajectory difference over {rec['t'][n - 1]:.0f} s; "
                  f"d = {length:.4f} m ({np.ptp(rec['d']) * 100:.1f} cm range), I_c = {i_body:.3f} kg m^2 "
                  f"({np.ptp(rec['ic']) / i_body * 100:.1f} % range), beta range {np.ptp(deg(rec['beta'])):.1f} deg")
    plot = Plot("seated_history: swing angle", "time (s)", "theta (deg)", [
        Curve("PyBullet", rec["t"][:n], deg(rec["theta"][:n])),
        Curve("eq. 58, same beta(t)", traj.t[:n], deg(traj.theta[:n]), reference=True),
        Curve("beta (body rotation)", rec["t"][:n], deg(rec["beta"][:n]))])
    return CheckResult([r], [plot])


def check_seated_increment(quick: bool) -> CheckResult:
    """A fast lean back from rest at theta = 0: swing-angle change vs -d_beta I_c / (I_c + M d^2)."""
    world = make_world("seated", **FAST_HIP)
    with world:
        knee = world.posture("upright")["knee"]
        lean = world.action_for({"hip": math.radians(INCREMENT_HIP_DEG), "knee": knee})
        world.reset(0.0)
        rec = _record_com(world, FunctionController(world, lambda t: lean), INCREMENT_WINDOW_S)
        mass = world.total_mass
    d_theta = float(rec["theta"][-1] - rec["theta"][0])
    d_beta = float(rec["beta"][-1])
    ref = analytic.seated_increment(d_beta, float(rec["ic"].mean()), mass, float(rec["d"].mean()))
    r = row("seated_increment", deg(d_theta), deg(ref), INCREMENT_TOL, "deg",
            notes=f"in {INCREMENT_WINDOW_S:g} s: hip {deg(rec['hip'][-1] - rec['hip'][0]):+.1f} deg, "
                  f"d_beta = {deg(d_beta):+.2f} deg, I_c = {rec['ic'].mean():.3f} kg m^2, d = {rec['d'].mean():.4f} m")
    plot = Plot("seated_increment: swing angle during a fast lean", "time (s)", "deg", [
        Curve("PyBullet theta", rec["t"], deg(rec["theta"] - rec["theta"][0])),
        Curve("-beta I_c/(I_c + M d^2)", rec["t"],
              deg(-rec["beta"] * rec["ic"] / (rec["ic"] + mass * rec["d"] ** 2)), reference=True),
        Curve("beta", rec["t"], deg(rec["beta"]))])
    return CheckResult([r], [plot])


def check_seated_from_rest(quick: bool) -> CheckResult:
    """The seated heuristic from rest at theta = 0 (report 2.10): the amplitude grows."""
    world = make_world("seated", **{"sim.theta0_deg": "0"})
    with world:
        world.reset(0.0)
        rec = record(world, make_controller("heuristic", world), 10.0 if quick else 20.0)
    peaks = np.abs(half_cycle_peaks(rec.theta))
    final = float(deg(peaks[-2] if len(peaks) > 2 else peaks[-1]))  # the last one may be cut short
    growing = len(peaks) > 3 and peaks[-2] > peaks[1]
    err = max(0.0, FROM_REST_MIN_DEG - final) + (0.0 if growing else 1.0)
    r = row("seated_from_rest", final, FROM_REST_MIN_DEG, 0.0, "deg", kind="below", error=err,
            notes=f"last full half-cycle amplitude must reach >= reference and grow; {len(peaks)} half cycles "
                  f"in {rec.t[-1]:.0f} s")
    plot = Plot("seated_from_rest: swing angle", "time (s)", "theta (deg)", [
        Curve("PyBullet", rec.t, deg(rec.theta)),
        Curve("threshold", rec.t, np.full(len(rec.t), FROM_REST_MIN_DEG), reference=True)])
    return CheckResult([r], [plot])
