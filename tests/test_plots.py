"""Every plot renders from a short run, is a real PNG with content, and says what it should."""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image

from swingbullet.controllers import make_controller
from swingbullet.episode import run_episode
from swingbullet.evolution.reporting import _species_colours, generation_row, plot_fitness, plot_species
from swingbullet.inspection.action_map import episode_ranges, plot_action_map, policy_grid
from swingbullet.inspection.phase import MIN_FIT_EVENTS, analyse, channels_for, gaussian_fit, plot_phase, pump_events
from swingbullet.params import load_params
from swingbullet.plots import energy_budget, plot_angle, plot_energy
from swingbullet.world import SwingWorld


def assert_png(path) -> None:
    """Written, a PNG, and not blank (many distinct colours)."""
    assert path.is_file() and path.stat().st_size > 5000
    with Image.open(path) as im:
        assert im.format == "PNG" and im.width >= 500 and im.height >= 300
        colours = im.convert("RGB").getcolors(maxcolors=1 << 20)
        assert colours is not None and len(colours) > 50


@pytest.fixture(scope="module")
def episodes():
    """(recording, events, policy) for the pendulum (bang-bang, 8 s) and the standing rider (2 s)."""
    out = {}
    for model, ctrl, dur in (("pendulum", "bangbang", 8.0), ("standing", "heuristic", 2.0)):
        params = load_params(model)
        with SwingWorld(params) as world:
            world.reset(math.radians(10.0))
            c = make_controller(ctrl, world)
            rec = run_episode(world, c, dur)
            rec.meta["controller"] = ctrl
            events = pump_events(rec, channels_for(world))
            template = world.reset(math.radians(10.0))
            policy = policy_grid(c, template, *episode_ranges(rec), n=9)
        out[model] = (rec, events, policy)
    return out


@pytest.mark.parametrize("model", ["pendulum", "standing"])
def test_episode_plots(episodes, model, tmp_path):
    rec, events, policy = episodes[model]
    plot_angle(rec, tmp_path / "angle.png", events)
    plot_angle(rec, tmp_path / "angle_noevents.png")
    plot_energy(rec, tmp_path / "energy.png")
    plot_phase(events, analyse(events), tmp_path / "pump_phase.png", title="t")
    plot_phase([], {}, tmp_path / "pump_phase_empty.png")
    plot_action_map(rec, tmp_path / "action_map.png", policy)
    for name in ("angle", "angle_noevents", "energy", "pump_phase", "pump_phase_empty", "action_map"):
        assert_png(tmp_path / f"{name}.png")
    with Image.open(tmp_path / "action_map.png") as im:  # one row per joint, three views side by side
        assert im.width > im.height or len(rec.joint_names) > 1


def test_energy_budget_closes_and_takes_extra_terms(episodes):
    rec = episodes["pendulum"][0]
    saved, rec.stop_work = rec.stop_work, np.zeros(0)  # the episode's own stop loss; this test supplies one
    terms = energy_budget(rec)
    assert {"gained", "muscle", "residual"} <= set(terms)
    parts = sum(v[0] for k, v in terms.items() if k != "gained")
    np.testing.assert_allclose(parts, terms["gained"][0], atol=1e-9)
    # a term the recording provides (per step, per joint) joins the budget and shrinks the residual
    rec.stop_work = np.zeros_like(rec.work)
    rec.stop_work[:, 0] = -np.clip(rec.work[:, 0], 0, None)
    try:
        with_stops = energy_budget(rec)
    finally:
        rec.stop_work = saved
    assert "stop_work" in with_stops
    np.testing.assert_allclose(with_stops["residual"][0] + with_stops["stop_work"][0], terms["residual"][0],
                               atol=1e-9)
    assert "integrator" in with_stops["residual"][1] and "stops" not in with_stops["residual"][1]


def test_gaussian_only_with_enough_events():
    rng = np.random.default_rng(1)
    assert gaussian_fit(rng.normal(2.0, 1.0, MIN_FIT_EVENTS - 1)) is None
    fit = gaussian_fit(rng.normal(2.0, 1.0, 400))
    assert fit["mu"] == pytest.approx(2.0, abs=0.3) and fit["sigma"] == pytest.approx(1.0, abs=0.3)


def _rows(generations: int, species: int):
    rng = np.random.default_rng(0)
    rows = []
    for g in range(generations):
        fit = {k: float(max(0.0, rng.normal(g, 3.0))) for k in range(40)}
        sp = {1 + (g + s) % species: 40 // species for s in range(species)}
        rows.append(generation_row(g, 40 * (g + 1), fit, {k: _Ok() for k in fit}, sp))
    return rows


class _Ok:
    ok, terms, info = True, {}, {}


def test_fitness_bands_respect_bounds_and_species_colours(tmp_path):
    rows = _rows(12, 25)
    for r in rows:  # percentiles lie within the population's range: a band cannot dip below 0
        assert 0.0 <= r["min_fitness"] <= r["p10_fitness"] <= r["median_fitness"] <= r["p90_fitness"] <= r["best_fitness"]
    plot_fitness(tmp_path / "fitness.png", rows, "NEAT pendulum", "eq71")
    plot_species(tmp_path / "species.png", rows)
    assert_png(tmp_path / "fitness.png")
    assert_png(tmp_path / "species.png")
    colours = _species_colours(40)
    assert len({tuple(round(x, 3) for x in c[:3]) for c in colours}) == 40
