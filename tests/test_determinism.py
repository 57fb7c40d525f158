"""One seed, one run: bit-identical stats.csv serially, with workers, on Dask, and killed + resumed."""

from __future__ import annotations

import pickle
import random

import pytest

from swingbullet.evolution import runner
from swingbullet.evolution.neat_run import NeatAlgorithm, _peek, load_neat_config
from swingbullet.evolution.run_config import load_run_config

from evolution_helpers import evolve, stats, tiny_config


@pytest.fixture(scope="module")
def neat_cfg(tmp_path_factory):
    return tiny_config(tmp_path_factory.mktemp("cfg"), generations=4)


@pytest.fixture(scope="module")
def serial_neat(neat_cfg, tmp_path_factory):
    out = tmp_path_factory.mktemp("serial") / "run"
    assert evolve("--config", str(neat_cfg), "--workers", "1", "--seed", "7", "--out", str(out)) == 0
    return stats(out)


def test_same_seed_same_run_and_other_seed_differs(neat_cfg, serial_neat, tmp_path):
    assert evolve("--config", str(neat_cfg), "--workers", "1", "--seed", "7", "--out", str(tmp_path / "a")) == 0
    assert stats(tmp_path / "a") == serial_neat
    assert evolve("--config", str(neat_cfg), "--workers", "1", "--seed", "8", "--out", str(tmp_path / "b")) == 0
    assert stats(tmp_path / "b") != serial_neat


def test_workers_match_serial(neat_cfg, serial_neat, tmp_path):
    assert evolve("--config", str(neat_cfg), "--workers", "2", "--seed", "7", "--out", str(tmp_path / "p")) == 0
    assert stats(tmp_path / "p") == serial_neat


def test_dask_local_cluster_matches_serial(neat_cfg, serial_neat, tmp_path):
    assert evolve("--config", str(neat_cfg), "--cluster", "local:2", "--seed", "7",
                  "--out", str(tmp_path / "d")) == 0
    assert stats(tmp_path / "d") == serial_neat


def test_resume_after_finishing_early_matches(neat_cfg, serial_neat, tmp_path):
    out = tmp_path / "r"
    assert evolve("--config", str(neat_cfg), "--workers", "1", "--seed", "7", "--generations", "2",
                  "--out", str(out)) == 0
    assert evolve("--workers", "1", "--generations", "4", "--resume", "--out", str(out)) == 0
    assert stats(out) == serial_neat


def test_killed_mid_generation_and_resumed_matches(neat_cfg, serial_neat, tmp_path, monkeypatch):
    """A kill in the middle of generation 2's evaluations (after checkpoints 1 and 2 exist)."""
    out = tmp_path / "k"
    seen = {"n": 0}
    real = runner.Callbacks

    def killing_callbacks(**kw):
        cb = real(**kw)
        inner = cb.evaluation

        def evaluation(n):
            inner(n)
            seen["n"] += n
            if 2 * 8 < seen["n"] < 3 * 8:  # into generation 2 (population 8; progress comes a job at a time)
                raise KeyboardInterrupt
        cb.evaluation = evaluation
        return cb

    monkeypatch.setattr("swingbullet.evolution.runner.Callbacks", killing_callbacks)
    assert evolve("--config", str(neat_cfg), "--workers", "1", "--seed", "7", "--out", str(out)) == 130
    monkeypatch.undo()
    assert len(stats(out).splitlines()) == 1 + 2  # header + generations 0, 1
    assert evolve("--workers", "1", "--resume", "--out", str(out)) == 0
    assert stats(out) == serial_neat


def test_global_random_use_does_not_change_the_run(neat_cfg, serial_neat, tmp_path, monkeypatch):
    """Other code drawing from the global random module (a Dask thread, a library) changes nothing."""
    real = runner.Callbacks

    def noisy(**kw):
        cb = real(**kw)
        inner = cb.evaluation

        def evaluation(n):
            random.random()
            inner(n)
        cb.evaluation = evaluation
        return cb

    monkeypatch.setattr("swingbullet.evolution.runner.Callbacks", noisy)
    random.seed(12345)
    assert evolve("--config", str(neat_cfg), "--workers", "1", "--seed", "7", "--out", str(tmp_path / "n")) == 0
    assert stats(tmp_path / "n") == serial_neat


def test_snapshot_does_not_advance_neat_counters(neat_cfg):
    """neat-python's __getstate__ advances ID counters; our state() must not."""
    rc = load_run_config(neat_cfg)
    config = load_neat_config(rc.neat_text)
    alg = NeatAlgorithm(config, seed=3)
    alg.tell({k: float(k % 3) for k in alg.population})
    alg.reproduce()
    before = (_peek(alg.species.indexer), _peek(alg.reproduction.genome_indexer),
              _peek(config.genome_config.node_indexer))
    for _ in range(3):
        pickle.dumps(alg.state())
    after = (_peek(alg.species.indexer), _peek(alg.reproduction.genome_indexer),
             _peek(config.genome_config.node_indexer))
    assert before == after
    clone = NeatAlgorithm.from_state(load_neat_config(rc.neat_text), pickle.loads(pickle.dumps(alg.state())))
    fit = {k: float(k % 5) for k in alg.population}
    alg.tell(fit)
    clone.tell(fit)
    alg.reproduce()
    clone.reproduce()
    assert sorted(alg.population) == sorted(clone.population)
    assert [str(alg.population[k]) for k in sorted(alg.population)] == \
        [str(clone.population[k]) for k in sorted(clone.population)]


@pytest.mark.parametrize("rep", [{}, {"inputs": "full", "output": "continuous"}], ids=["shipped", "full"])
def test_ga_workers_and_resume_match_serial(tmp_path, rep):
    cfg = tiny_config(tmp_path, "ga_pendulum.ini", generations=3, **rep)
    assert evolve("--config", str(cfg), "--workers", "1", "--seed", "3", "--out", str(tmp_path / "s")) == 0
    assert evolve("--config", str(cfg), "--workers", "2", "--seed", "3", "--out", str(tmp_path / "p")) == 0
    assert stats(tmp_path / "s") == stats(tmp_path / "p")
    out = tmp_path / "r"
    assert evolve("--config", str(cfg), "--workers", "1", "--seed", "3", "--generations", "1",
                  "--out", str(out)) == 0
    assert evolve("--resume", "--workers", "1", "--generations", "3", "--out", str(out)) == 0
    assert stats(out) == stats(tmp_path / "s")
