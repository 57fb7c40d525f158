"""Closed forms of swingbullet.analytic against independent numerical integration.

Every ODE here is written out in the test itself (not taken from
swingbullet.theory) so that the check is independent of the models package.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from swingbullet import analytic
from swingbullet.constants import G

RTOL = 1e-10
ATOL = 1e-12


def _turning_time(length: float, theta0: float) -> float:
    """Time from rest at theta0 to the first zero crossing (a quarter period), s."""
    def f(t, y):
        return [y[1], -G / length * math.sin(y[0])]

    def cross(t, y):
        return y[0]
    cross.terminal = True
    cross.direction = -1
    sol = solve_ivp(f, (0, 100), [theta0, 0.0], events=cross, rtol=RTOL, atol=ATOL)
    return float(sol.t_events[0][0])


@pytest.mark.parametrize("deg", [10, 30, 60, 90, 150])
def test_exact_period_matches_integration(deg):
    # Tolerance 1e-6 relative: the integration is good to ~1e-9.
    th = math.radians(deg)
    measured = 4 * _turning_time(2.2, th)
    assert analytic.exact_period(2.2, th) == pytest.approx(measured, rel=1e-6)


@pytest.mark.parametrize("deg,ratio", [(10, 1.00191), (30, 1.01741), (60, 1.07318), (90, 1.18034)])
def test_period_ratio_table(deg, ratio):
    # T/T0 of the exact period (elliptic integral), to 5 decimals
    assert analytic.period_ratio(math.radians(deg)) == pytest.approx(ratio, abs=6e-6)


def test_exact_period_rejects_over_the_top():
    with pytest.raises(ValueError):
        analytic.exact_period(1.0, math.pi)


def _pump_half_cycle(theta_n: float, ls: float, lt: float, k: float = 0.0) -> float:
    """Integrate one ideal half cycle: fall at ls, stand at the bottom (L conserved), rise at lt.

    Rigid rider: d/dt((l^2 + k^2) theta') = -g l sin(theta) at fixed l.
    """
    def f(l):
        return lambda t, y: [y[1], -G * l * math.sin(y[0]) / (l * l + k * k)]

    def bottom(t, y):
        return y[0]
    bottom.terminal = True

    def turn(t, y):
        return y[1]
    turn.terminal = True
    s1 = solve_ivp(f(ls), (0, 100), [theta_n, 0.0], events=bottom, rtol=RTOL, atol=ATOL)
    w = s1.y_events[0][0][1] * (ls ** 2 + k ** 2) / (lt ** 2 + k ** 2)
    s2 = solve_ivp(f(lt), (0, 100), [0.0, w], events=turn, rtol=RTOL, atol=ATOL)
    return abs(float(s2.y_events[0][0][0]))


@pytest.mark.parametrize("deg", [1, 10, 40, 55])
def test_standing_half_cycle_matches_integration(deg):
    th = math.radians(deg)
    assert analytic.standing_half_cycle(th, 3.5, 2.5) == pytest.approx(_pump_half_cycle(th, 3.5, 2.5), rel=1e-7)


def test_standing_half_cycle_over_the_top():
    assert analytic.standing_half_cycle(math.radians(170), 3.5, 2.5) == math.pi


def test_small_amplitude_factor_is_the_limit_of_the_map():
    th = 1e-4
    assert analytic.standing_half_cycle(th, 3.5, 2.5) / th == pytest.approx(
        analytic.standing_small_amplitude_factor(3.5, 2.5), rel=1e-7)
    assert analytic.standing_small_amplitude_factor(3.5, 2.5) == pytest.approx(1.4 ** 1.5, rel=1e-12)


@pytest.mark.parametrize("k", [0.0, 0.3, 0.8])
def test_rigid_rider_matches_integration(k):
    th = math.radians(20)
    got = analytic.rigid_rider_half_cycle(th, 1.9, 1.6, k)
    assert got == pytest.approx(_pump_half_cycle(th, 1.9, 1.6, k), rel=1e-7)
    if k == 0.0:
        assert analytic.rigid_rider_ratio(1.9, 1.6, 0.0) == pytest.approx((1.9 / 1.6) ** 3)


def test_pumps_to_reach_closed_form():
    # n = ceil(log((1 - cos target)/(1 - cos theta0)) / log((ls/lt)^3)) half cycles.
    th0, target, ls, lt = math.radians(9.5), math.pi / 2, 3.5, 2.5
    n = math.ceil(math.log((1 - math.cos(target)) / (1 - math.cos(th0))) / (3 * math.log(ls / lt)))
    got = analytic.pumps_to_reach(th0, target, ls, lt)
    assert got.half_cycles == n == 5
    assert got.length_changes == 2 * n
    assert analytic.pumps_to_reach(0.5, 0.4, ls, lt).half_cycles == 0
    with pytest.raises(ValueError):
        analytic.pumps_to_reach(0.0, 0.4, ls, lt)


def test_sinusoidal_growth_rate_matches_integration():
    # l = l0 (1 + eps cos 2 w0 t), corrected EOM theta'' = -(g/l) sin th - 2 (l'/l) th'.
    # Started in the growing phase (theta ~ cos(w0 t + pi/4)); peaks fitted over 30 periods.
    # Tolerance 3 %: the rate is first order in eps (eps = 0.01 here).
    l0, eps = 2.0, 0.01
    w0 = math.sqrt(G / l0)

    def f(t, y):
        l = l0 * (1 + eps * math.cos(2 * w0 * t))
        ld = -2 * w0 * l0 * eps * math.sin(2 * w0 * t)
        return [y[1], -G / l * math.sin(y[0]) - 2 * ld / l * y[1]]

    a = 1e-3
    T = 30 * 2 * math.pi / w0
    t = np.linspace(0, T, 30001)
    sol = solve_ivp(f, (0, T), [a * math.cos(math.pi / 4), -a * w0 * math.sin(math.pi / 4)],
                    t_eval=t, rtol=RTOL, atol=1e-14)
    energy_amp = np.sqrt(sol.y[0] ** 2 + (sol.y[1] / w0) ** 2)
    s = np.polyfit(t, np.log(energy_amp), 1)[0]
    assert s == pytest.approx(analytic.sinusoidal_growth_rate(eps, w0), rel=0.03)


def _rotate_barbell(theta0: float, d_beta: float, tau: float, m: float, a: float, mc: float,
                    l: float) -> float:
    """Integrate eq. 58 (I1 + I2) th'' = -I2 beta'' - M g l sin th over a smooth rotation of duration tau."""
    I2 = 2 * m * a * a
    M = mc + 2 * m
    I1 = M * l * l

    # beta(t) = d_beta (t/tau - sin(2 pi t/tau)/(2 pi)): beta'' = d_beta 2 pi / tau^2 sin(2 pi t / tau)
    def f(t, y):
        bdd = d_beta * 2 * math.pi / tau ** 2 * math.sin(2 * math.pi * t / tau) if t < tau else 0.0
        return [y[1], -(I2 * bdd + M * G * l * math.sin(y[0])) / (I1 + I2)]

    sol = solve_ivp(f, (0, tau), [theta0, 0.0], rtol=RTOL, atol=ATOL, max_step=tau / 50)
    return float(sol.y[0, -1] - theta0)


@pytest.mark.parametrize("mc", [0.0, 30.0])
def test_barbell_increment_matches_fast_rotation(mc):
    # A 1 ms rotation at a turning point: gravity moves theta by ~g sin(th)/l tau^2/2 ~ 1e-7 rad.
    got = _rotate_barbell(0.0, -math.pi / 2, 1e-3, 10.0, 0.4, mc, 2.0)
    assert analytic.barbell_increment(-math.pi / 2, 10.0, 0.4, 2.0, mc) == pytest.approx(got, rel=1e-4)


def test_seed_eq54_is_the_massless_centre_case():
    a, l = 0.4, 2.0
    assert analytic.seed_eq54_increment(a, l) == pytest.approx(a * a * math.pi / (2 * (l * l + a * a)))
    assert analytic.seed_eq54_increment(a, l) == pytest.approx(abs(analytic.barbell_increment(math.pi / 2, 5, a, l)))
    # with the report's own three equal masses the gain is smaller
    assert abs(analytic.barbell_increment(math.pi / 2, 5, a, l, 5)) < analytic.seed_eq54_increment(a, l)


def test_point_mass_double_pendulum_modes():
    # Equal point masses and lengths: w^2 = (g/l)(2 -+ sqrt 2), shapes (1, +-sqrt 2).
    modes = analytic.double_pendulum_modes(1.0, 1.0, 1.5, 1.5, 0.0, 0.0, 1.5, 1.5)
    np.testing.assert_allclose(modes.omega ** 2, G / 1.5 * np.array([2 - math.sqrt(2), 2 + math.sqrt(2)]),
                               rtol=1e-12)
    np.testing.assert_allclose(modes.shapes[1], [math.sqrt(2), -math.sqrt(2)], rtol=1e-12)


def _fft_peaks(x: np.ndarray, dt: float, n: int = 2) -> np.ndarray:
    """The n strongest spectral peaks (Hann window, parabolic interpolation), Hz, ascending."""
    w = np.hanning(len(x))
    spec = np.abs(np.fft.rfft((x - x.mean()) * w))
    freqs = np.fft.rfftfreq(len(x), dt)
    idx = [i for i in range(1, len(spec) - 1) if spec[i] > spec[i - 1] and spec[i] >= spec[i + 1]]
    idx = sorted(idx, key=lambda i: spec[i], reverse=True)[:n]
    out = []
    for i in idx:
        a, b, c = np.log(spec[i - 1:i + 2])
        out.append(freqs[i] + 0.5 * (a - c) / (a - 2 * b + c) * (freqs[1] - freqs[0]))
    return np.sort(out)


def test_compound_double_pendulum_modes_match_fft():
    # Full nonlinear compound double pendulum released at ~0.5 deg (both modes excited), 200 s.
    # Tolerance 0.3 %: FFT resolution 1/200 Hz with interpolation, nonlinearity ~1e-5.
    m1, m2, l1, l2 = 2.0, 60.0, 1.8, 1.2
    c1, c2 = 0.9, 0.5
    I1, I2 = m1 * l1 ** 2 / 12, 8.0
    a11 = I1 + m1 * c1 ** 2 + m2 * l1 ** 2
    a22 = I2 + m2 * c2 ** 2
    b = m2 * l1 * c2

    def f(t, y):
        t1, t2, w1, w2 = y
        d = t1 - t2
        M = np.array([[a11, b * math.cos(d)], [b * math.cos(d), a22]])
        rhs = np.array([-b * math.sin(d) * w2 ** 2 - (m1 * c1 + m2 * l1) * G * math.sin(t1),
                        b * math.sin(d) * w1 ** 2 - m2 * c2 * G * math.sin(t2)])
        acc = np.linalg.solve(M, rhs)
        return [w1, w2, acc[0], acc[1]]

    dt, T = 0.05, 200.0
    t = np.arange(0, T, dt)
    sol = solve_ivp(f, (0, T), [0.01, -0.01, 0, 0], t_eval=t, rtol=1e-9, atol=1e-12)
    peaks = _fft_peaks(sol.y[0], dt)
    modes = analytic.double_pendulum_modes(m1, m2, l1, l2, I1, I2, c1, c2)
    np.testing.assert_allclose(peaks, modes.frequency_hz, rtol=3e-3)


def test_viscous_decay_ratio_matches_integration():
    zeta, w = 0.05, 2.0

    def f(t, y):
        return [y[1], -2 * zeta * w * y[1] - w * w * y[0]]

    def turn(t, y):
        return y[1]
    turn.direction = 1  # minima of theta
    sol = solve_ivp(f, (0, 20), [1.0, 0.0], events=turn, rtol=RTOL, atol=ATOL)
    mins = sol.y_events[0][:, 0]
    assert mins[1] / mins[0] == pytest.approx(analytic.viscous_decay_ratio(zeta), rel=1e-6)


def test_damping_ratio():
    assert analytic.damping_ratio(2.0, 4.0, 9.0) == pytest.approx(2.0 / (2 * 6.0))


def test_coulomb_drop_matches_integration():
    # Compound pendulum, linear stiffness m g d, friction tau_f: integrate half cycles with
    # the friction sign fixed, restarting at each turning point.
    m, d, I, tau_f = 50.0, 2.0, 220.0, 5.0
    k = m * G * d
    th, sign = 0.3, -1.0  # start at +0.3 rad, moving toward negative
    peaks = [th]
    for _ in range(4):
        def f(t, y, s=sign):
            return [y[1], (-k * y[0] - tau_f * s) / I]

        def turn(t, y):
            return y[1]
        turn.terminal = True
        turn.direction = -sign
        sol = solve_ivp(f, (0, 100), [th, 0.0], events=turn, rtol=RTOL, atol=ATOL)
        th = float(sol.y_events[0][0][0])
        peaks.append(th)
        sign = -sign
    drop = peaks[0] - peaks[2]
    assert drop == pytest.approx(analytic.coulomb_drop_per_cycle(tau_f, m, d), rel=1e-6)
    assert peaks[2] - peaks[4] == pytest.approx(drop, rel=1e-6)


def test_quadratic_drag_matches_integration():
    # Light drag (beta A0 = 0.02): averaging is good to ~1 %.
    beta, w, a0 = 0.1, 2.0, 0.2

    def f(t, y):
        return [y[1], -w * w * y[0] - beta * y[1] * abs(y[1])]

    T = 200.0
    t = np.linspace(0, T, 40001)
    sol = solve_ivp(f, (0, T), [a0, 0.0], t_eval=t, rtol=1e-9, atol=1e-12)
    amp = np.sqrt(sol.y[0] ** 2 + (sol.y[1] / w) ** 2)
    expected = analytic.quadratic_drag_amplitude(a0, t, beta, w)
    assert amp[-1] < 0.8 * a0  # the decay is substantial
    np.testing.assert_allclose(amp[::4000], expected[::4000], rtol=0.01)
