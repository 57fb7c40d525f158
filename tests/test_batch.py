"""GA genomes in lockstep (swingbullet.evolution.batch): every number as a genome alone gets it, any batch size."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from swingbullet.episode import run_episode
from swingbullet.evolution.batch import BatchNetworks
from swingbullet.evolution.evaluate import Evaluator, PoolEvaluator, _context, evaluate_chunk, evaluate_task
from swingbullet.evolution.ga import GeneticAlgorithm
from swingbullet.evolution.network import MLP, MLPSpec
from swingbullet.evolution.run_config import default_config_path, load_run_config
from swingbullet.evolution.runner import spec_for

EPISODE_S = 6.0  # s
RECORDING_ARRAYS = ("t", "theta", "theta_dot", "energy", "com_radius", "q", "qd", "target", "tau", "work",
                    "tau_sq", "friction_work", "action", "hand_gap", "pd_damping_work")


@pytest.mark.parametrize("sizes", [(4, 25, 25, 1), (4, 25, 25, 2), (4, 6, 3), (6, 10, 2)])
def test_stacked_networks_give_each_genomes_own_outputs(sizes):
    rng = np.random.default_rng(sum(sizes))
    spec = MLPSpec(sizes, "sigmoid", "tanh")
    for k in (1, 2, 5, 16):
        w = rng.normal(scale=2.0, size=(k, spec.n_weights))
        x = rng.normal(size=(k, sizes[0]))
        y = BatchNetworks(spec, list(w)).forward(x)
        alone = np.array([MLP(spec, w[i]).activate(x[i]) for i in range(k)])
        assert y.tobytes() == alone.tobytes()


def _config(episode: float = EPISODE_S, **rep: str):
    rc = load_run_config(default_config_path("ga", "pendulum")).with_overrides(episode_s=episode)
    return dataclasses.replace(rc, ga=dataclasses.replace(rc.ga, **rep))


REPS = [dict(), dict(binary_read="argmax"), dict(seed_scale="radians"), dict(inputs="full", output="continuous"),
        dict(inputs="full", output="binary"), dict(inputs="rising")]


@pytest.mark.parametrize("rep", REPS, ids=lambda r: "-".join(r.values()) or "shipped")
def test_lockstep_recordings_are_bit_identical(rep):
    """Every array of every genome's recording, batch vs alone (run_episode), batch sizes 1, 3 and 7."""
    rc = _config(**rep)
    spec = spec_for(rc, rc.ga.mlp(*_io(rc)).as_dict())
    ga = GeneticAlgorithm(dataclasses.replace(rc.ga, population_size=7), rc.ga.mlp(*_io(rc)), seed=2)
    genomes = list(ga.population.values())
    ctx = _context(spec)
    alone = []
    for w in genomes:
        ctx.world.restore()
        alone.append(run_episode(ctx.world, ctx.controller(w), spec.episode_s, energy=False))
    for k in (1, 3, 7):
        for start in range(0, len(genomes), k):
            recs = ctx.run_batch(genomes[start:start + k])
            for i, rec in enumerate(recs):
                ref = alone[start + i]
                assert rec.status == ref.status
                for name in RECORDING_ARRAYS:
                    a, b = np.asarray(getattr(rec, name)), np.asarray(getattr(ref, name))
                    assert a.shape == b.shape and a.tobytes() == b.tobytes(), (k, start + i, name)
                assert rec.meta == ref.meta


def _io(rc) -> tuple[int, int]:
    """(network inputs, outputs): the pendulum has 4 observations and 4 seed inputs; argmax reads 2 outputs."""
    return 4, 2 if (rc.ga.output == "binary" and rc.ga.binary_read == "argmax") else 1


def _genomes(rc, n, seed):
    mlp = rc.ga.mlp(*_io(rc))
    return spec_for(rc, mlp.as_dict()), list(GeneticAlgorithm(dataclasses.replace(rc.ga, population_size=n), mlp,
                                                              seed).population.items())


def test_batches_with_early_ends_score_as_alone():
    """Batches mixing idle genomes (early ends, .shortcut) and pumping ones: results as one at a time."""
    rc = _config(episode=10.0)
    spec, tasks = _genomes(rc, 24, seed=8)
    alone = dict(evaluate_task(spec, k, p) for k, p in tasks)
    assert sum(bool(r.shortcut) for r in alone.values()) >= 5
    for size in (4, 24):
        batched = dict(evaluate_chunk(dataclasses.replace(spec, batch=size), tasks[:size]))
        for k, r in batched.items():
            assert (repr(r.fitness), r.terms, r.info, r.status, r.shortcut) == \
                (repr(alone[k].fitness), alone[k].terms, alone[k].info, alone[k].status, alone[k].shortcut)


def test_evaluators_give_the_same_results_for_any_batch():
    rc = _config(episode=4.0)
    spec, tasks = _genomes(rc, 10, seed=3)
    results = []
    for size in (1, 4):
        s = dataclasses.replace(spec, batch=size)
        with Evaluator(s) as ev:
            results.append(ev.evaluate(tasks))
        with PoolEvaluator(s, 2) as ev:
            results.append(ev.evaluate(tasks))
    key = lambda res: {k: (repr(r.fitness), r.terms, r.info, r.status) for k, r in res.items()}  # noqa: E731
    assert all(key(r) == key(results[0]) for r in results[1:])
