"""NEAT species arithmetic never ends a run: exact spawn counts, a bounded species count, over many seeds."""

from __future__ import annotations

import pickle
import random
import re

import neat
import numpy as np
import pytest

from swingbullet.errors import UserError
from swingbullet.evolution.neat_run import NeatAlgorithm, load_neat_config
from swingbullet.evolution.run_config import default_config_path, load_run_config
from swingbullet.evolution.species_control import SpeciesControl, adjust_spawn_exact

from evolution_helpers import evolve, stats, tiny_config


def test_neat_python_own_adjustment_fails_where_ours_does_not():
    """The vector that ends neat-python 2.0.0 runs: 24 too many, only two species able to give."""
    with pytest.raises(RuntimeError, match="could not match pop_size"):
        neat.DefaultReproduction._adjust_spawn_exact(None, [60, 60, 2, 2], 100, 2)
    assert adjust_spawn_exact([60, 60, 2, 2], 100, 2) == [48, 48, 2, 2]


def test_adjust_spawn_exact_on_random_vectors():
    rng = np.random.default_rng(0)
    for _ in range(2000):
        n = int(rng.integers(1, 30))
        least = int(rng.integers(1, 4))
        pop = int(rng.integers(n * least, 300))
        spawn = [int(x) for x in rng.integers(least, 120, n)]
        out = adjust_spawn_exact(list(spawn), pop, least)
        assert sum(out) == pop and min(out) >= least
    with pytest.raises(RuntimeError):
        adjust_spawn_exact([2] * 6, 10, 2)


def test_threshold_moves_toward_the_target():
    sc = SpeciesControl(target_species=5, threshold_step=0.5, threshold_min=1.0, threshold_max=4.0)
    assert sc.adapt(3.0, 9) == 3.5 and sc.adapt(3.0, 2) == 2.5 and sc.adapt(3.0, 5) == 3.0
    assert sc.adapt(3.9, 9) == 4.0 and sc.adapt(1.2, 1) == 1.0
    assert SpeciesControl().adapt(3.0, 50) == 3.0  # target 0: fixed threshold


def _stress(seed: int, generations: int, text: str, control: SpeciesControl) -> NeatAlgorithm:
    """NEAT with made-up fitness (most genomes 0, as in a real pumping run): only species arithmetic runs."""
    alg = NeatAlgorithm(load_neat_config(text), seed, control)
    r = random.Random(1000 + seed)
    for _ in range(generations):
        alg.tell({k: (0.0 if r.random() < 0.6 else r.random() * 2000.0) for k in alg.population})
        alg.reproduce()
        assert len(alg.population) == alg.config.pop_size
    return alg


@pytest.mark.parametrize("seed", range(12))
def test_shipped_config_survives_many_seeds(seed):
    rc = load_run_config(default_config_path("neat", "pendulum"))
    assert rc.species_control.target_species > 0
    sc = rc.species_control
    alg = _stress(seed, 15, rc.neat_text, sc)
    least = max(alg.config.reproduction_config.min_species_size, alg.config.reproduction_config.elitism)
    assert 1 <= len(alg.species.species) and len(alg.species.species) * least <= alg.config.pop_size
    assert sc.threshold_min <= alg.threshold <= sc.threshold_max


def test_species_never_outgrow_the_population():
    """A tiny threshold (a new species per genome) and a small population: re-speciation keeps the minimum."""
    rc = load_run_config(default_config_path("neat", "pendulum"))
    text = re.sub(r"(?m)^compatibility_threshold\s*=.*$", "compatibility_threshold = 0.05", rc.neat_text)
    text = re.sub(r"(?m)^pop_size\s*=.*$", "pop_size = 20", text)
    for seed in range(4):
        alg = _stress(seed, 6, text, SpeciesControl(target_species=4, threshold_step=0.5, threshold_min=0.05))
        least = max(alg.config.reproduction_config.min_species_size, alg.config.reproduction_config.elitism)
        assert len(alg.species.species) * least <= 20


def test_threshold_is_in_the_checkpoint():
    rc = load_run_config(default_config_path("neat", "pendulum"))
    alg = _stress(3, 4, rc.neat_text, rc.species_control)
    clone = NeatAlgorithm.from_state(load_neat_config(rc.neat_text), pickle.loads(pickle.dumps(alg.state())),
                                     rc.species_control)
    assert alg.threshold != 3.0  # the shipped start value has moved
    assert clone.threshold == alg.threshold


def test_species_control_section_is_checked(tmp_path):
    cfg = tiny_config(tmp_path)
    bad = tmp_path / "bad.ini"
    bad.write_text(cfg.read_text().replace("target_species  =", "target_specie ="))
    with pytest.raises(UserError, match="unknown key 'target_specie'"):
        load_run_config(bad)
    bad.write_text(re.sub(r"(?m)^target_species\s*=.*$", "target_species = many", cfg.read_text()))
    with pytest.raises(UserError, match="not a number"):
        load_run_config(bad)


def test_controlled_run_is_deterministic_and_resumes(tmp_path):
    """The adapting threshold keeps one seed, one run: stopped and resumed = uninterrupted (the threshold is
    state of the algorithm, not of an evaluator, so workers cannot change it)."""
    cfg = tiny_config(tmp_path, generations=4, compatibility_threshold="1.0", target_species="2",
                      threshold_step="0.5")
    assert "target_species = 2" in cfg.read_text()
    assert evolve("--config", str(cfg), "--workers", "1", "--seed", "5", "--out", str(tmp_path / "s")) == 0
    out = tmp_path / "r"
    assert evolve("--config", str(cfg), "--workers", "1", "--seed", "5", "--generations", "2",
                  "--out", str(out)) == 0
    assert evolve("--resume", "--workers", "1", "--generations", "4", "--out", str(out)) == 0
    assert stats(out) == stats(tmp_path / "s")
