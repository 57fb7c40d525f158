"""The ``convergence`` check's measurement: completed half cycles, the share of the allowance, the decisions
replayed open loop, and that it fails where the motion is not converged (issue 9)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swingbullet.validation import CHECKS, run_check
from swingbullet.validation.convergence_checks import (CONVERGENCE_LIMITS, CONVERGENCE_QUICK_ANGLES_DEG, OPEN_LOOP_CHECKED,
                                                       _run, amplitude_share, complete_peaks_deg, decision_steps,
                                                       start_rows)


def test_the_half_cycle_under_way_at_the_end_is_not_compared():
    """2.125 cycles of a 10 deg swing from the bottom: four completed half cycles; the fifth (at 7.1 deg
    when the run ends, still rising) is not a peak."""
    theta = np.radians(10.0) * np.sin(np.linspace(0.0, 4.25 * math.pi, 2000))
    peaks = complete_peaks_deg(theta)
    assert len(peaks) == 4
    assert np.allclose(peaks, 10.0, atol=1e-3)
    assert np.allclose(complete_peaks_deg(np.radians([1.0, 3.0, 2.0])), [3.0])  # never crosses: one peak


def test_share_of_the_allowance():
    fine = np.array([5.0, 20.0, 50.0])
    assert amplitude_share(fine, fine)[0] == 0.0
    worst, k, n, capped = amplitude_share(fine + [0.25, 0.2, 1.5], fine)  # 0.5 of 0.5 deg, 0.5, 1.5 of 1 deg
    assert (worst, k, n, capped) == (pytest.approx(1.5), 2, 3, False)
    assert amplitude_share(np.array([5.0, 20.0]), fine)[0] == 0.0  # one crossing apart at the end: compared
    assert amplitude_share(np.array([5.0]), fine)[0] == math.inf  # two apart: a different motion
    worst, _, n, capped = amplitude_share(np.array([100.0, 151.0, 160.0]), np.array([100.0, 149.0, 140.0]))
    assert (worst, n, capped) == (0.0, 1, True)  # above 150 deg not compared


def test_decision_steps():
    a = np.array([[1.0, 0.0], [1.0, 0.0], [-1.0, 0.0], [-1.0, 0.0], [1.0, 0.5], [9.0, 9.0]])
    assert decision_steps(a).tolist() == [2, 4]  # the last row is never applied


def test_open_loop_replay_at_the_same_rate_is_the_same_motion():
    """Replaying a run's own decisions at its own rate moves exactly as the controller did."""
    closed = _run("pendulum", "bangbang", 4.0, 240.0, 10.0)
    replay = _run("pendulum", "bangbang", 4.0, 240.0, 10.0, actions=closed.action)
    assert len(decision_steps(closed.action)) >= 4
    assert np.array_equal(closed.theta, replay.theta)


def test_standing_at_300_hz_is_not_converged():
    """The check fails where the motion is not converged: the standing rider at 300 Hz from 20 deg, its
    1200 Hz decisions replayed (measured 1.44 of the allowance over 12 s; 600 Hz vs 2400 Hz: 0.77)."""
    fine = _run("standing", "heuristic", 12.0, 1200.0, 20.0)
    coarse = _run("standing", "heuristic", 12.0, 300.0, 20.0, actions=fine.action)
    worst, k, n, _ = amplitude_share(complete_peaks_deg(coarse.theta), complete_peaks_deg(fine.theta))
    assert worst > 1.2, f"half cycle {k + 1} of {n}"


def test_convergence_rows_from_every_start():
    rows = {r.name: r for r in run_check(CHECKS["convergence"], quick=True).rows}
    for model in ("pendulum", "standing", "seated"):
        for a in CONVERGENCE_QUICK_ANGLES_DEG:
            closed, opened = rows[f"convergence.{model}.{a:g}deg"], rows[f"convergence.{model}.{a:g}deg.open_loop"]
            assert closed.tolerance == 1.0 and "decisions" in closed.notes
            assert (opened.tolerance == 1.0) == (model in OPEN_LOOP_CHECKED)
            assert closed.passed and opened.passed, (closed.notes, opened.notes)
    assert len(rows) == 2 * 3 * len(CONVERGENCE_QUICK_ANGLES_DEG)


def test_the_known_limits_are_information_rows_that_measure_the_limit():
    """Standing from 35 deg at the default 600 Hz is not converged (measured 1.30 closed / 1.15 open loop of the
    allowance against 2400 Hz): its rows say so as information, with the cause, not as a pass. When a change makes
    it converge this test fails: then make the rows checked."""
    closed, opened = start_rows("standing", "heuristic", 35.0, 12.0, CONVERGENCE_LIMITS["standing"][35.0])[0]
    assert closed.tolerance is None and opened.tolerance is None
    assert closed.error > 1.2 and opened.error > 1.1, (closed.notes, opened.notes)
    assert "not converged at the default rate" in closed.notes and "first order" in opened.notes
