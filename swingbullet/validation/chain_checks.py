"""The chain's normal modes: a seated rider held upright on a two-link chain vs the linear theory."""

from __future__ import annotations

import math

import numpy as np
import scipy.optimize

from .. import analytic
from .base import CheckResult, Curve, Plot, make_world, row
from .humanoid_checks import CONTROL_HZ

MODES_TOL = 0.02  # relative, chain normal-mode frequencies vs the linearised double pendulum (issue)
MODES_THETA0_DEG = 2.0  # deg: small amplitude (linear)
# The held rider must be stiff next to the chain: at the default kp (3000 N m/rad) the trunk on its hip is a
# ~3 Hz spring that couples with the ~2 Hz fast mode and pulls it 12 % low.
STIFF_RIDER = {"seated.kp": "200000", "seated.kd": "100"}


def _fit_two_modes(t: np.ndarray, ys: list[np.ndarray], guess: tuple[float, float]) -> np.ndarray:
    """Angular frequencies (2,) rad/s of the best fit of sum_j (a cos + b sin)(omega_j t) + c to every y."""
    def resid(w):
        cols = [np.ones_like(t)]
        for wj in w:
            cols += [np.cos(wj * t), np.sin(wj * t)]
        a = np.column_stack(cols)
        out = []
        for y in ys:
            coef, *_ = np.linalg.lstsq(a, y, rcond=None)
            out.append((a @ coef - y) / np.std(y))
        return np.concatenate(out)
    sol = scipy.optimize.least_squares(resid, np.asarray(guess), x_scale=np.asarray(guess))
    return np.sort(sol.x)


def _spectral_peaks(t: np.ndarray, ys: list[np.ndarray]) -> tuple[float, float]:
    """The two strongest spectral peaks (rad/s) of the signals, zero-padded FFT."""
    n = 16 * len(t)
    dt = t[1] - t[0]
    spec = sum(np.abs(np.fft.rfft((y - y.mean()) * np.hanning(len(y)), n)) / np.max(np.abs(y - y.mean()))
               for y in ys)
    f = np.fft.rfftfreq(n, dt)
    i = np.flatnonzero((spec[1:-1] > spec[:-2]) & (spec[1:-1] >= spec[2:])) + 1
    top = i[np.argsort(spec[i])[::-1][:2]]
    return tuple(sorted(2 * math.pi * f[top]))


def check_chain_modes(quick: bool) -> CheckResult:
    """Seated rider (held upright) on a two-link chain released at 2 deg: both mode frequencies vs the linear theory.

    Link 1 is the upper chain link; link 2 is everything below the hinge (lower link,
    seat, rider) treated as one rigid body, its mass, centre and inertia read from
    PyBullet at rest. The rider's PD-held joints make it slightly non-rigid.
    """
    world = make_world("seated", **{"swing.kind": "chain", "swing.links": "2", "sim.control_hz": CONTROL_HZ,
                                    "sim.theta0_deg": str(MODES_THETA0_DEG), **STIFF_RIDER})
    with world:
        world.reset(0.0)
        pos = world.link_states()[0]
        m = world.link_masses
        inertia_y = world.link_inertias[:, 1]  # every link starts unrotated at theta = 0
        sw = world.params.swing
        l1 = sw.length / sw.links
        up = world.link_index("rope_1")
        below = np.array([k != up for k in range(len(m))])
        m1, c1, i1 = float(m[up]), float(world.pivot_height - pos[up, 2]), float(inertia_y[up])
        m2 = float(m[below].sum())
        com2 = (m[below] @ pos[below]) / m2
        hinge = np.array([0.0, 0.0, world.pivot_height - l1])
        dr = pos[below] - com2
        i2 = float(np.sum(inertia_y[below]) + np.sum(m[below] * (dr[:, 0] ** 2 + dr[:, 2] ** 2)))
        c2 = float(math.hypot(*(com2 - hinge)[[0, 2]]))
        modes = analytic.double_pendulum_modes(m1, m2, l1, max(c2, sw.length - l1), i1, i2, c1, c2)
        world.reset(math.radians(MODES_THETA0_DEG))
        hold = world.start_action
        n = int(round((20.0 if quick else 60.0) / world.control_dt))
        t = np.arange(n) * world.control_dt
        th1, th2 = np.zeros(n), np.zeros(n)
        for k in range(n):
            q = world.all_joint_angles()
            th1[k], th2[k] = q["pivot"], q["pivot"] + q["chain_2"]
            world.step(hold)
    ys = [th1 - th1.mean(), th2 - th2.mean()]
    guess = _spectral_peaks(t, ys)
    omega = _fit_two_modes(t, ys, guess)
    rows = [row(f"chain_modes.{label}", omega[j] / (2 * math.pi), modes.frequency_hz[j], MODES_TOL, "Hz",
                notes=f"{label} mode, fit over {t[-1]:.0f} s (FFT guess {guess[j] / (2 * math.pi):.4f} Hz); "
                      f"m1 = {m1:.2f}, m2 = {m2:.2f} kg, c2 = {c2:.4f} m, I2 = {i2:.3f} kg m^2")
            for j, label in enumerate(("slow", "fast"))]
    n_fft = 16 * len(t)
    f = np.fft.rfftfreq(n_fft, t[1] - t[0])
    spec = np.abs(np.fft.rfft(ys[1] * np.hanning(len(t)), n_fft))
    band = f < 2.0 * modes.frequency_hz[1]
    plot = Plot("chain_modes: spectrum of the lower link angle", "frequency (Hz)", "|FFT| (-)", [
        Curve("PyBullet", f[band], spec[band] / spec.max()),
        Curve("slow mode (theory)", np.full(2, modes.frequency_hz[0]), np.array([0.0, 1.0]), reference=True),
        Curve("fast mode (theory)", np.full(2, modes.frequency_hz[1]), np.array([0.0, 1.0]), reference=True)])
    return CheckResult(rows, [plot])
