"""The humanoid hot path's shortcuts change no number: COM-only recording, posture cache, effort without COM."""

from __future__ import annotations

import math

import numpy as np

from swingbullet.controllers import make_controller
from swingbullet.episode import run_episode
from swingbullet.evolution.fitness import FitnessWeights, evaluate
from swingbullet.params import load_params
from swingbullet.riders import get_rider
from swingbullet.world import SwingWorld

# every recorded array that the motion and the muscles fill (energy and COM radius compared separately)
MOTION = ("t", "theta", "theta_dot", "q", "qd", "target", "tau", "work", "tau_sq", "friction_work", "action",
          "hand_gap")


def _episodes(model: str, duration: float, *flags: tuple[bool, bool | None]):
    with SwingWorld(load_params(model)) as w:
        ctrl = make_controller("heuristic", w)
        out = []
        for energy, com in flags:
            w.reset(math.radians(10))
            out.append(run_episode(w, ctrl, duration, energy=energy, com=com))
        return out


def test_com_only_recording_keeps_the_motion_and_the_com():
    """energy=False, com=True: the same motion and COM radius as a full record, and no energy read."""
    full, com_only, bare = _episodes("standing", 3.0, (True, None), (False, True), (False, None))
    for rec in (com_only, bare):
        for name in MOTION:
            assert np.array_equal(getattr(full, name), getattr(rec, name), equal_nan=True), name
    assert np.array_equal(full.com_radius, com_only.com_radius)
    assert np.all(np.isfinite(com_only.com_radius)) and np.all(np.isnan(com_only.energy))
    assert np.all(np.isnan(bare.com_radius))


def test_seated_effort_needs_no_com():
    """The seated rider's effort fitness (eq. 61 + work) is the same from a recording without COM or energy,
    so evolution skips those read-outs for it (``effort_needs_com``)."""
    assert get_rider("seated").effort_needs_com is False and get_rider("standing").effort_needs_com is True
    full, bare = _episodes("seated", 6.0, (True, None), (False, None))
    w = FitnessWeights()
    a, b = evaluate("effort", full, w), evaluate("effort", bare, w)
    assert a.total == b.total and a.terms == b.terms
    assert a.info["model_effort_J"] > 0 and a.info["metabolic_J"] > 0  # a real effort was compared


def test_posture_solved_once_and_not_shared():
    """A world caches its postures; a caller changing the returned dict does not change the cache."""
    with SwingWorld(load_params("standing")) as w:
        first = w.posture("squat")
        first["knee"] = 99.0
        again = w.posture("squat")
        assert again["knee"] != 99.0
        assert again == w.rider.posture(w, "squat")  # the same numbers as a fresh solve
