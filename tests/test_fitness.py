"""Fitness presets: totals are the sum of their terms, and shaking never beats pumping."""

import math

import numpy as np
import pytest

from swingbullet.controllers import BangBangController, HoldController
from swingbullet.riders.standing import StandingHeuristic
from swingbullet.episode import run_episode
from swingbullet.errors import UserError
from swingbullet.evolution.fitness import PRESETS, FitnessWeights, evaluate, get_preset, smoothed_angle
from swingbullet.params import load_params
from swingbullet.world import SwingWorld

EPISODE_S = 15.0  # s: long enough for a bang-bang pumper to gain tens of degrees


class Jitter:
    """Shakes every joint between its limits, switching every ``period`` control steps."""

    def __init__(self, n: int, period: int) -> None:
        self.n, self.period = n, period

    def reset(self) -> None:
        self.k = 0

    def act(self, obs: np.ndarray) -> np.ndarray:
        self.k += 1
        return np.full(self.n, 1.0 if (self.k // self.period) % 2 else -1.0)


def _episodes(model: str, pumper):
    world = SwingWorld(load_params(model))
    world.save()
    out = {}
    n = len(world.action_names)
    for name, ctl in [("pump", pumper(world)), ("hold", HoldController(world)),
                      ("jitter2", Jitter(n, 2)), ("jitter5", Jitter(n, 5))]:
        world.restore()
        out[name] = run_episode(world, ctl, EPISODE_S, energy=True)
    world.close()
    return out


@pytest.fixture(scope="module")
def pendulum():
    return _episodes("pendulum", BangBangController)


@pytest.fixture(scope="module")
def standing():
    return _episodes("standing", StandingHeuristic)


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_total_is_sum_of_terms(preset, pendulum, standing):
    for recs in (pendulum, standing):
        for rec in recs.values():
            r = evaluate(preset, rec)
            assert r.terms, "every preset reports named terms"
            assert r.total == sum(r.terms.values())
            assert math.isfinite(r.total)


@pytest.mark.parametrize("preset", sorted(PRESETS))
@pytest.mark.parametrize("model", ["pendulum", "standing"])
def test_shaking_never_beats_a_real_pumper(preset, model, pendulum, standing):
    recs = pendulum if model == "pendulum" else standing
    pump = evaluate(preset, recs["pump"]).total
    for shaker in ("jitter2", "jitter5"):
        assert evaluate(preset, recs[shaker]).total < pump, (preset, model, shaker)
    assert pump > evaluate(preset, recs["hold"]).total, (preset, model)


def test_amplitude_ignores_jitter():
    t = np.arange(0, 20, 1 / 60)
    swing = math.radians(20) * np.cos(2 * math.pi * t / 3.0)
    jitter = math.radians(5) * np.where(np.arange(t.size) % 2, 1.0, -1.0)
    sm = smoothed_angle(swing + jitter, 1 / 60, 0.1)
    assert np.max(np.abs(sm)) == pytest.approx(math.radians(20), abs=math.radians(0.3))


def test_eq71_matches_the_seed_formula(pendulum):
    r = evaluate("eq71", pendulum["pump"])
    gain = r.info["theta_max_deg"] - r.info["theta_init_deg"]
    assert r.total == pytest.approx(gain ** 2 / math.sqrt(r.info["pumps"]))
    assert r.info["theta_max_deg"] <= 90.0
    assert evaluate("eq71", pendulum["hold"]).total == 0.0  # n = 0 -> 0, no division by zero


def test_unknown_preset_and_weight_are_refused():
    with pytest.raises(UserError, match="unknown fitness preset 'eq99'"):
        get_preset("eq99")
    with pytest.raises(UserError, match="unknown fitness weight"):
        FitnessWeights.from_mapping({"Z": "1"})
    assert FitnessWeights.from_mapping({"a": "2"}).A == 2.0  # INI keys arrive lower-cased
