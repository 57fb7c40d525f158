"""scipy models: invariants over every model, and quantitative checks against analytic results."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from swingbullet import analytic
from swingbullet.theory import (MODELS, AdaptivePendulumParams, BarbellParams, BodyHistoryParams,
                                DampedPendulumParams, HingedParams, LengthHistoryParams, SeedSeatedParams,
                                SinePendulumParams, SquarePendulumParams, build_params, run_adaptive_pendulum,
                                run_barbell, run_body_history, run_damped_pendulum, run_hinged,
                                run_length_history, run_seed_seated, run_sine_pendulum, run_square_pendulum)
from swingbullet.errors import UserError
from swingbullet.recording import half_cycle_peaks

SHORT = {"duration": 8.0}

# every model with its driving switched off (constant length / body angle), 20 s, no friction
UNDRIVEN = [
    ("damped_pendulum", lambda: run_damped_pendulum(DampedPendulumParams(gamma=0.0, duration=20.0))),
    ("pendulum_sine", lambda: run_sine_pendulum(SinePendulumParams(l_amplitude=0.0, gamma=0.0, theta0_deg=40,
                                                                   duration=20.0))),
    ("pendulum_square", lambda: run_square_pendulum(SquarePendulumParams(l_amplitude=0.0, gamma=0.0,
                                                                         theta0_deg=40, duration=20.0))),
    ("hinged_standing", lambda: run_hinged(HingedParams(drive="constant", c_hinge=0.0, theta0_deg=40,
                                                        duration=20.0))),
    ("barbell", lambda: run_barbell(BarbellParams(drive="fast", d_beta_deg=0.0, theta0_deg=40, duration=20.0))),
    ("seated_seed_lagrangian", lambda: run_seed_seated(SeedSeatedParams(alpha_amp_deg=0.0, theta0_deg=40,
                                                                        duration=20.0))),
    ("body_history", lambda: run_body_history(BodyHistoryParams(theta0_deg=40), np.linspace(0, 20, 201),
                                              np.full(201, 0.3))),
    ("pendulum_history", lambda: run_length_history(LengthHistoryParams(theta0_deg=40), np.linspace(0, 20, 201),
                                                    np.full(201, 2.5))),
]


@pytest.mark.parametrize("name,run", UNDRIVEN, ids=[u[0] for u in UNDRIVEN])
def test_energy_conserved_with_driving_off(name, run):
    # Tolerance 1e-7 relative over 20 s (the integrator runs at rtol 1e-9).
    tr = run()
    assert np.all(np.isfinite(tr.energy))
    assert np.ptp(tr.energy) <= 1e-7 * np.max(np.abs(tr.energy))
    assert np.max(np.abs(tr.theta)) > math.radians(25)  # it really swung


DRIVEN = [
    ("pendulum_sine", lambda: run_sine_pendulum(SinePendulumParams(duration=8.0, sample_hz=2000))),
    ("pendulum_square", lambda: run_square_pendulum(SquarePendulumParams(duration=4.0, sample_hz=4000))),
    ("pendulum_adaptive", lambda: run_adaptive_pendulum(AdaptivePendulumParams(duration=8.0, sample_hz=2000))),
    ("hinged_square", lambda: run_hinged(HingedParams(drive="square", duration=4.0, sample_hz=4000))),
    ("hinged_adaptive", lambda: run_hinged(HingedParams(duration=6.0, sample_hz=2000))),
    ("barbell_sine", lambda: run_barbell(BarbellParams(duration=10.0, sample_hz=1000, gamma=0.02))),
    ("barbell_square", lambda: run_barbell(BarbellParams(drive="square", duration=6.0, sample_hz=2000))),
    ("seed_seated", lambda: run_seed_seated(SeedSeatedParams(duration=10.0, sample_hz=1000))),
]


@pytest.mark.parametrize("name,run", DRIVEN, ids=[d[0] for d in DRIVEN])
def test_energy_change_equals_actuator_work(name, run):
    # E(t) - E(0) = integral of (actuator + friction) power. The power is computed from the
    # generalised force of the derived equations, so this checks the equations of motion.
    # Tolerance 1e-3 of the energy scale (trapezoid quadrature of the sampled power).
    tr = run()
    scale = max(np.ptp(tr.energy), 1.0)
    assert np.ptp(tr.energy) > 1.0  # the drive really did work
    assert np.max(np.abs(tr.work_balance_error())) < 1e-3 * scale


def test_damped_pendulum_decay_matches_viscous_law():
    # theta'' = -(g/l) sin th - gamma th': zeta = gamma / (2 w0) at small amplitude.
    p = DampedPendulumParams(gamma=0.2, theta0_deg=2.0, duration=20.0, sample_hz=1000)
    tr = run_damped_pendulum(p)
    peaks = np.abs(half_cycle_peaks(tr.theta))
    w0 = math.sqrt(9.81 / p.length)
    ratio = peaks[3] / peaks[1]  # one full cycle apart
    assert ratio == pytest.approx(analytic.viscous_decay_ratio(p.gamma / (2 * w0)), rel=2e-3)


def test_adaptive_instantaneous_follows_exact_map():
    # switch_time = 0: the stand at the bottom conserves m l^2 theta', so each half cycle
    # must follow 1 - cos th' = (ls/lt)^3 (1 - cos th). Peaks sampled at 2 kHz: 1e-5 rel.
    p = AdaptivePendulumParams(switch_time=0.0, gamma=0.0, theta0_deg=5.0, duration=9.0, sample_hz=2000)
    peaks = np.abs(half_cycle_peaks(run_adaptive_pendulum(p).theta))
    th = math.radians(5.0)
    for measured in peaks[1:5]:
        th = analytic.standing_half_cycle(th, p.l_squat, p.l_stand)
        assert measured == pytest.approx(th, rel=1e-5)


def test_adaptive_fast_smooth_switch_near_map():
    # A 20 ms quintic ramp: within 1 % of the instantaneous map per half cycle.
    p = AdaptivePendulumParams(switch_time=0.02, gamma=0.0, theta0_deg=5.0, duration=7.0, sample_hz=1000)
    peaks = np.abs(half_cycle_peaks(run_adaptive_pendulum(p).theta))
    for a, b in zip(peaks[:3], peaks[1:4]):
        assert b == pytest.approx(analytic.standing_half_cycle(a, p.l_squat, p.l_stand), rel=0.01)


def test_variable_pendulum_at_rest_stays_at_rest():
    for tr in (run_adaptive_pendulum(AdaptivePendulumParams(theta0_deg=0.0, **SHORT)),
               run_square_pendulum(SquarePendulumParams(theta0_deg=0.0, **SHORT))):
        assert np.max(np.abs(tr.theta)) == 0.0


def test_history_model_reproduces_the_sine_model():
    # The sine length sampled at 60 Hz and splined must give the same swing as the closed-form drive.
    p = SinePendulumParams(gamma=0.0, duration=10.0)
    ref = run_sine_pendulum(p)
    w = 2 * math.sqrt(9.81 / p.l_mean)
    ts = np.arange(0, 10.0 + 1e-9, 1 / 60)
    tr = run_length_history(LengthHistoryParams(theta0_deg=p.theta0_deg, duration=10.0), ts,
                            p.l_mean + p.l_amplitude * np.sin(w * ts))
    assert np.max(np.abs(np.degrees(tr.theta - ref.theta))) < 0.05


def test_history_model_matches_instantaneous_map_with_fast_switches():
    # An adaptive run with 20 ms switches, its length history sampled at 240 Hz, replayed.
    p = AdaptivePendulumParams(switch_time=0.02, gamma=0.0, theta0_deg=8.0, duration=6.0, sample_hz=240)
    src = run_adaptive_pendulum(p)
    tr = run_length_history(LengthHistoryParams(theta0_deg=8.0, sample_hz=240), src.t, src.drive)
    assert np.max(np.abs(np.degrees(tr.theta - src.theta))) < 0.2


def test_sine_growth_rate_small_eps():
    # l = l0 (1 + eps sin 2 w0 t) started from rest at a turning point: the growing phase.
    l0, eps = 3.0, 0.01
    tr = run_sine_pendulum(SinePendulumParams(l_mean=l0, l_amplitude=eps * l0, gamma=0.0, theta0_deg=0.5,
                                              duration=100.0, sample_hz=50))
    w0 = math.sqrt(9.81 / l0)
    amp = np.sqrt(tr.theta ** 2 + (tr.theta_dot / w0) ** 2)
    s = np.polyfit(tr.t, np.log(amp), 1)[0]
    assert s == pytest.approx(analytic.sinusoidal_growth_rate(eps, w0), rel=0.05)


def test_hinged_small_amplitude_modes():
    # Undriven, no friction: the two FFT peaks of theta1 match the linear analysis of a
    # point-mass double pendulum (m1 at l1, m2 at l1 + l2). Tolerance 1 %.
    p = HingedParams(drive="constant", c_hinge=0.0, theta0_deg=0.5, duration=120.0, sample_hz=20)
    tr = run_hinged(p)
    modes = analytic.double_pendulum_modes(p.m1, p.m2, p.l1, p.l_stand, 0.0, 0.0, p.l1, p.l_stand)
    x = tr.extra["theta2_rad"] - tr.extra["theta2_rad"].mean()
    spec = np.abs(np.fft.rfft(x * np.hanning(len(x))))
    freqs = np.fft.rfftfreq(len(x), 1 / p.sample_hz)
    slow = freqs[np.argmax(spec)]
    assert slow == pytest.approx(modes.frequency_hz[0], rel=0.01)
    # the fast mode: strongest peak above 1.5 x the slow frequency
    hi = freqs > 1.5 * slow
    fast = freqs[hi][np.argmax(spec[hi])]
    assert fast == pytest.approx(modes.frequency_hz[1], rel=0.01)


def test_barbell_fast_rotation_increment():
    # Rotation by -90 deg in 10 ms at the turning point theta0 = 10 deg: the swing angle jumps by
    # the corrected increment with the central mass (not the report's eq. 54). Tolerance 1 %.
    p = BarbellParams(drive="fast", theta0_deg=10.0, rotation_time=0.01, duration=0.02, sample_hz=1000)
    tr = run_barbell(p)
    jump = tr.theta[-1] - tr.theta[0]
    expected = analytic.barbell_increment(math.radians(-90), p.end_mass, p.arm, p.length, p.central_mass)
    assert jump == pytest.approx(expected, rel=0.01)
    seed = analytic.seed_eq54_increment(p.arm, p.length)
    assert abs(jump - seed) > 0.1 * seed


def test_seated_starts_from_rest():
    # The report's fig. 21: from theta = 0 at rest the sine-driven barbell gains amplitude, linearly
    # at first: the peak over 20-30 s is well above that over 0-10 s.
    tr = run_barbell(BarbellParams(duration=30.0))
    first = np.max(np.abs(tr.theta[tr.t < 10]))
    last = np.max(np.abs(tr.theta[tr.t > 20]))
    assert first > math.radians(1) and last > 2 * first


def test_body_history_reproduces_barbell():
    # Same body rotation history: the spline-driven model and the closed-form drive agree (< 0.05 deg over 20 s).
    p = BarbellParams(duration=20.0)
    ref = run_barbell(p)
    ts = np.arange(0, 20.0 + 1e-9, 1 / 60)
    w = math.sqrt(9.81 / p.length)
    beta = p.accel / w ** 2 * np.sin(w * ts)  # centred sine: alpha'' = -accel sin(w t)
    tr = run_body_history(BodyHistoryParams(length=p.length, total_mass=p.total_mass, i_body=p.i_body,
                                            duration=20.0), ts, beta)
    assert np.max(np.abs(np.degrees(tr.theta - ref.theta))) < 0.05


def test_seed_seated_equals_barbell_with_mirrored_drive():
    # Eq. 47 corrected is eq. 58 with I1 = 3 m l^2, I2 = 2 m a^2 and alpha'' -> -alpha''.
    sp = SeedSeatedParams(duration=20.0)
    seed = run_seed_seated(sp)
    w = math.sqrt(9.81 / sp.length)
    ts = np.arange(0, 20.0 + 1e-9, 1 / 100)
    tr = run_body_history(BodyHistoryParams(length=sp.length, total_mass=3 * sp.mass,
                                            i_body=2 * sp.mass * sp.arm ** 2, duration=20.0),
                          ts, -math.radians(sp.alpha_amp_deg) * np.sin(w * ts))
    assert np.max(np.abs(np.degrees(tr.theta - seed.theta))) < 0.05


def test_registry_and_params():
    assert {"damped_pendulum", "pendulum_sine", "pendulum_square", "pendulum_adaptive", "pendulum_history",
            "hinged_standing", "barbell", "body_history", "seated_seed_lagrangian"} <= set(MODELS)
    for spec in MODELS.values():
        for f in dataclasses.fields(spec.params):
            assert f.metadata["unit"] and f.metadata["doc"]
    p = build_params(SquarePendulumParams, {"delta": "0.01"})
    assert p.delta == 0.01
    for bad in ({"delta": "abc"}, {"nope": "1"}, {"mass": "-3"}, {"l_amplitude": "5"}):
        with pytest.raises(UserError):
            build_params(SquarePendulumParams, bad)
