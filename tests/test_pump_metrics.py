"""Pumping metrics: the ideal bang-bang pump against its closed form, and a real rider's numbers."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from swingbullet.cli import main
from swingbullet.constants import G
from swingbullet.pump_metrics import ideal_bangbang_work

from conftest import episode


def test_ideal_bangbang_gains_the_exact_map_energy():
    """W+ + W- over one half cycle = m g l_s (cos a - cos b), b from the exact map."""
    m, ls, lt = 70.0, 3.5, 2.5
    for a_deg in (5.0, 20.0, 45.0):
        a = math.radians(a_deg)
        w = ideal_bangbang_work([a], lt, ls, m)
        cos_b = 1.0 - (ls / lt) ** 3 * (1.0 - math.cos(a))
        assert w["gained_J"] == pytest.approx(m * G * ls * (math.cos(a) - cos_b), rel=1e-12)
        assert 0.0 < w["efficiency"] < 1.0
    # at small amplitude almost all of the positive work lifts the body and is given back at the squat
    assert ideal_bangbang_work([math.radians(1)], lt, ls, m)["efficiency"] < \
        ideal_bangbang_work([math.radians(40)], lt, ls, m)["efficiency"]


def test_heuristic_standing_rider_metrics():
    _, rec = episode("standing", "heuristic", 10.0)
    from swingbullet.pump_metrics import pumping_metrics
    m = pumping_metrics(rec)
    assert m["switches_per_half_cycle_median"] == 2.0  # stand at the bottom, squat near the turning point
    assert abs(m["pump_angle"]["mean_deg"]) < 5.0 and m["pump_angle"]["count"] >= 5
    assert 0 < m["mechanical_efficiency"] < m["ideal_bangbang_efficiency"] < 1
    assert m["mean_metabolic_power_W"] > m["mean_mechanical_power_W"] > 0
    assert m["effort_per_joule_gained"] == pytest.approx(m["metabolic_J"] / m["swing_energy_gained_J"])


def test_simulate_writes_the_energy_budget(tmp_path):
    out = tmp_path / "run"
    assert main(["simulate", "--model", "seated", "--duration", "4", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    b = s["energy_budget"]
    parts = ("muscle_positive_work_J", "muscle_negative_work_J", "friction_work_J", "lost_in_stops_J",
             "integrator_residual_J")
    assert sum(b[k] for k in parts) == pytest.approx(b["swing_energy_gained_J"], abs=1e-6)
    assert b["pd_spring_work_J"] + b["pd_damping_work_J"] == pytest.approx(
        b["muscle_positive_work_J"] + b["muscle_negative_work_J"], abs=1e-6)
    assert b["pd_damping_work_J"] < 0
    assert s["pumping"]["posture_switches"] > 0
    assert np.isfinite(s["pumping"]["mean_metabolic_power_W"])
