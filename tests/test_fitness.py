"""Fitness presets: totals are the sum of their terms, and shaking never beats pumping."""

import math

import numpy as np
import pytest

from swingbullet.controllers import BangBangController, HoldController
from swingbullet.riders.seated import SeatedHeuristic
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


class PostureChatter:
    """Switches between the model's two pumping postures every control step (the evolved riders' habit)."""

    def __init__(self, world: SwingWorld) -> None:
        names = ("stand", "squat") if world.model != "seated" else ("upright", "lean")
        self.a = [world.action_for(world.posture(n)) for n in names]

    def reset(self) -> None:
        self.k = 0

    def act(self, obs: np.ndarray) -> np.ndarray:
        self.k += 1
        return self.a[self.k % 2]


def _episodes(model: str, pumper, **overrides: str):
    world = SwingWorld(load_params(model, overrides=overrides))
    world.save()
    out = {}
    n = len(world.action_names)
    for name, ctl in [("pump", pumper(world)), ("hold", HoldController(world)), ("jitter1", Jitter(n, 1)),
                      ("jitter2", Jitter(n, 2)), ("jitter5", Jitter(n, 5)), ("chatter", PostureChatter(world))]:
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


@pytest.fixture(scope="module")
def seated():
    return _episodes("seated", SeatedHeuristic, **{"sim.theta0_deg": "0"})  # from rest, as people start


# Weights that make every effort term count (the effort preset's defaults leave eq. 72 at 0), with a
# small E_half: effort-heavy.
ALL_TERMS = FitnessWeights(W_model=1.0, W_work=1.0, W_switch=500.0, W_step=1.0, muscle_efficiency=0.25,
                           E_half=20_000.0)


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_total_is_sum_of_terms(preset, pendulum, standing, seated):
    for recs in (pendulum, standing, seated):
        for rec in recs.values():
            r = evaluate(preset, rec)
            assert r.terms, "every preset reports named terms"
            assert r.total == sum(r.terms.values())
            assert math.isfinite(r.total)


# eq70/71 count length changes, so they apply only to riders with a length joint (the report's
# pendulum presets): the seated rider is not paired with them.
SHAKE_CASES = [(model, preset) for model in ("pendulum", "standing", "seated") for preset in sorted(PRESETS)
               if not (model == "seated" and preset in ("eq70", "eq71"))]


@pytest.mark.parametrize("weights", [None, ALL_TERMS], ids=["default", "all-terms"])
@pytest.mark.parametrize(("model", "preset"), SHAKE_CASES)
def test_shaking_never_beats_a_real_pumper(preset, model, weights, pendulum, standing, seated):
    """Chatter cannot pay: switching every control step (full range, or between the two pumping
    postures) scores below the heuristic / bang-bang pumper, which switches twice per half cycle."""
    recs = {"pendulum": pendulum, "standing": standing, "seated": seated}[model]
    pump = evaluate(preset, recs["pump"], weights).total
    hold = evaluate(preset, recs["hold"], weights).total
    # measured: in 15 s from rest the seated heuristic's eq. 72 effort outweighs its amplitude; there the
    # best honest choice is to hold still, and chatter must not beat that either (with the implicit muscles,
    # whose reference cannot follow a target that flips every step, a chatterer barely moves)
    best = max(pump, hold) if model == "seated" and (preset in ("eq73", "eq74") or weights is not None) else pump
    for shaker in ("jitter1", "jitter2", "jitter5", "chatter"):
        assert evaluate(preset, recs[shaker], weights).total < best, (preset, model, shaker)
    if best == pump:
        assert pump > hold, (preset, model)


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


@pytest.mark.parametrize("key,value,message", [
    ("W_switch", "-1", "must be finite and >= 0"), ("W_work", "abc", "must be a number"),
    ("W_jerk", "1", "unknown fitness weight 'W_jerk'"), ("muscle_efficiency", "1.5", "must be in \\(0, 1\\]"),
    ("muscle_efficiency", "0", "must be in \\(0, 1\\]")])
def test_bad_effort_weights_are_refused(key, value, message):
    with pytest.raises(UserError, match=message):
        FitnessWeights.from_mapping({key: value})


def test_switch_term_counts_posture_switches(standing):
    w = FitnessWeights(W_switch=2.0)
    for name in ("pump", "chatter"):
        r = evaluate("effort", standing[name], w)
        amp = r.terms["amplitude"]
        assert r.info["effort_J"] == pytest.approx(0.25 * r.info["model_effort_J"] + r.info["metabolic_J"]
                                                   + 2.0 * r.info["posture_switches"])
        assert r.terms["switches"] == pytest.approx(-amp * 2.0 * r.info["posture_switches"]
                                                    / (w.E_half + r.info["effort_J"]))
    # chatter switches every control step, the heuristic about twice per half cycle
    assert evaluate("effort", standing["chatter"], w).info["posture_switches"] > 20 * \
        evaluate("effort", standing["pump"], w).info["posture_switches"]


def test_discounted_amplitude_is_a_share_of_the_amplitude():
    from swingbullet.evolution.fitness import discounted_amplitude
    t = discounted_amplitude(3600.0, {"a": 30_000.0, "b": 10_000.0, "c": 0.0}, 40_000.0)
    assert t == {"amplitude": 3600.0, "a": pytest.approx(-1350.0), "b": pytest.approx(-450.0), "c": 0.0}
    assert sum(t.values()) == pytest.approx(1800.0)  # E = E_half halves the score
    assert discounted_amplitude(25.0, {"a": 0.0}, 1.0) == {"amplitude": 25.0, "a": 0.0}  # no effort, no discount
    assert sum(discounted_amplitude(-4.0, {"a": 9.0}, 1.0).values()) == -4.0  # a loss is not shrunk
    scores = [sum(discounted_amplitude(100.0, {"a": e}, 1e3).values()) for e in (0, 1e2, 1e3, 1e4, 1e6)]
    assert all(x > y > 0 for x, y in zip(scores, scores[1:]))  # more effort, less score, never below 0
    for bad in ({"a": -1.0}, {"a": math.nan}):
        with pytest.raises(ValueError, match="efforts must be >= 0"):
            discounted_amplitude(1.0, bad, 1.0)
    with pytest.raises(ValueError, match="e_half must be positive"):
        discounted_amplitude(1.0, {}, 0.0)
    with pytest.raises(UserError, match="E_half must be positive"):
        FitnessWeights.from_mapping({"e_half": "0"})


def _shipped_weights(name: str) -> FitnessWeights:
    from swingbullet.evolution.run_config import config_dir, parse_run_config
    return parse_run_config((config_dir() / name).read_text(), name).weights


def _evaluation_episodes(model: str, theta0_deg: str, pumpers: dict) -> dict:
    """60 s episodes of the pumpers, holding still and two chatterers, from ``theta0_deg``."""
    world = SwingWorld(load_params(model, overrides={"sim.theta0_deg": theta0_deg}))
    world.save()
    out = {}
    n = len(world.action_names)
    for name, ctl in [*((k, f(world)) for k, f in pumpers.items()), ("hold", HoldController(world)),
                      ("jitter1", Jitter(n, 1)), ("chatter", PostureChatter(world))]:
        world.restore()
        out[name] = run_episode(world, ctl, 60.0, energy=True)
    world.close()
    return out


@pytest.fixture(scope="module")
def evaluation_episodes():
    """The effort configs' evaluation episodes: standing 60 s from 5 deg (where the subtracted effort made
    the bang-bang pump score -1.9 against 5.7 for holding still), seated 60 s from rest."""
    return {"standing": _evaluation_episodes("standing", "5", {"bangbang": BangBangController,
                                                               "heuristic": StandingHeuristic}),
            "seated": _evaluation_episodes("seated", "0", {"heuristic": SeatedHeuristic})}


@pytest.mark.parametrize("weights", ["default", "all-terms", "config"])
@pytest.mark.parametrize(("model", "preset"), [c for c in SHAKE_CASES if c[0] != "pendulum"])
def test_pumping_pays_over_the_evaluation_episode(model, preset, weights, evaluation_episodes):
    """Under every preset and weighting, the pumpers beat holding still and both chatterers over the
    effort configs' 60 s episodes (config: neat_<model>_effort.ini's weights)."""
    w = {"default": FitnessWeights(), "all-terms": ALL_TERMS}.get(weights) or \
        _shipped_weights(f"neat_{model}_effort.ini")
    recs = evaluation_episodes[model]
    score = {name: evaluate(preset, rec, w).total for name, rec in recs.items()}
    for pumper in set(recs) - {"hold", "jitter1", "chatter"}:
        for other in ("hold", "jitter1", "chatter"):
            assert score[pumper] > score[other], (pumper, other, score)
    if preset == "effort":  # effort without amplitude: the chatterers score below holding still
        assert score["jitter1"] < score["hold"] and score["chatter"] < score["hold"], score
