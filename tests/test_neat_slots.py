"""NEAT genomes several to one PyBullet client (swingbullet.evolution.pendulum_batch.RowControllers): as alone.

Where the fitness reads only angles and actions (eq. 70 / 71) and the world's muscles can be stepped from
outside (the pendulum), NEAT genomes take a shared client's slots as the GA's do: their networks are
evaluated one by one, the stepping and the reads shared. Every fitness, term, info value and recorded
angle and action must be the one the genome gets alone (``run_episode``), for feed-forward and recurrent
networks, with slots refilled (more genomes than slots), and through the serial evaluator's jobs (which must
run on the slots, not fall back to one genome at a time).
"""

from __future__ import annotations

import dataclasses
import random

import numpy as np
import pytest

from swingbullet.evolution.context import _Context
from swingbullet.evolution.evaluate import Evaluator, evaluate_task, job_size
from swingbullet.evolution.neat_run import load_neat_config
from swingbullet.evolution.run_config import config_dir, default_config_path, load_run_config
from swingbullet.evolution.runner import spec_for

EPISODE_S = 8.0  # s
N_GENOMES = 11  # more than the 8 slots: slots are refilled
COMPARED = ("t", "theta", "theta_dot", "q", "qd", "action")


def _spec(config: str | None = None, fitness: str | None = None, episode: float = EPISODE_S):
    path = config_dir() / config if config else default_config_path("neat", "pendulum")
    rc = load_run_config(path).with_overrides(episode_s=episode)
    if fitness is not None:
        rc = dataclasses.replace(rc, fitness=fitness)
    return spec_for(rc, None)


def _genomes(spec, n: int = N_GENOMES, seed: int = 5) -> list:
    """``n`` genomes of a fresh NEAT population of ``spec``'s config, each mutated 30 times (varied topologies),
    then made pumpers of the seed inputs (|theta|, |dtheta|, |theta_prev|, max |theta|): the output stands
    while |theta| < r x max (the exact map's rule, r random per genome), the rest of the network a small
    random perturbation, so that the genomes pump, each differently."""
    import neat
    cfg = load_neat_config(spec.neat_text)
    random.seed(seed)
    pop = neat.Population(cfg)
    out = sorted(pop.population.values(), key=lambda g: g.key)[:n]
    for g in out:
        for _ in range(30):
            g.mutate(cfg.genome_config)
        for c in g.connections.values():
            c.weight = random.gauss(0.0, 0.3)
        for node in g.nodes.values():
            node.bias = random.gauss(0.0, 0.05)
        ratio, gain = random.uniform(0.4, 0.9), 40.0
        for (i, o), w in (((-1, 0), -gain), ((-4, 0), gain * ratio)):
            c = g.connections.get((i, o))
            if c is None:
                continue
            c.weight, c.enabled = w, True
        g.nodes[0].activation, g.nodes[0].response = "tanh", 1.0
    return out


@pytest.mark.parametrize("config", [None, "neat_pendulum_recurrent.ini"])
def test_neat_genomes_on_shared_slots_score_as_alone(config):
    spec = _spec(config)
    ctx = _Context(spec)
    try:
        assert ctx.shares_client and spec.algo == "neat" and spec.fitness in ("eq70", "eq71")
        genomes = _genomes(spec)
        alone = [ctx.evaluate(g) for g in genomes]
        shared = ctx.evaluate_batch(genomes)
        assert [r.fitness for r in shared] == [r.fitness for r in alone]
        assert [r.terms for r in shared] == [r.terms for r in alone]
        assert [r.info for r in shared] == [r.info for r in alone]
        assert [r.status for r in shared] == [r.status for r in alone]
        pumps = [r.info["pumps"] for r in alone]
        assert sum(p > 0 for p in pumps) >= 3 and len(set(r.fitness for r in alone)) >= 3, pumps  # varied genomes
        recs = ctx.run_shared(genomes)
        for g, rec in zip(genomes, recs):
            one = ctx.run(g)
            for name in COMPARED:
                assert np.array_equal(getattr(rec, name), getattr(one, name)), name
    finally:
        ctx.close()


def test_neat_jobs_share_a_client_only_for_the_lean_presets():
    lean = _spec()
    assert job_size(lean, 150, 2) == 38  # two jobs per worker: ceil(150 / 4)
    for spec in (_spec(fitness="eq73"),  # reads the work: one genome at a time, each on its own world
                 dataclasses.replace(lean, param_overrides=(("sim.muscles", "python"),))):  # not lockstep_ready
        assert job_size(spec, 150, 2) == 1, spec.param_overrides
        ctx = _Context(spec)
        try:
            assert not ctx.shares_client
        finally:
            ctx.close()
    standing = load_run_config(default_config_path("neat", "standing"))
    standing = spec_for(dataclasses.replace(standing, fitness="eq71"), None)
    assert job_size(standing, 150, 2) == 1  # the standing rider's world is not lockstep_ready


def test_the_serial_evaluator_runs_neat_jobs_on_the_slots(monkeypatch, caplog):
    from swingbullet.evolution import pendulum_batch
    spec = _spec(episode=4.0)
    genomes = _genomes(spec, n=10, seed=7)
    tasks = list(enumerate(genomes))
    calls = []
    real = pendulum_batch.run_slots

    def counted(*a, **k):
        calls.append(a[3])  # the job's genome count
        return real(*a, **k)
    monkeypatch.setattr(pendulum_batch, "run_slots", counted)
    with Evaluator(spec) as ev:
        got = ev.evaluate(tasks)
    assert sum(calls) == len(tasks) and len(calls) == 2  # two jobs of 5 (JOBS_PER_WORKER), both on the slots
    assert "evaluating them one at a time" not in caplog.text  # no job fell back to one genome at a time
    monkeypatch.undo()
    for k, g in tasks:
        _, one = evaluate_task(spec, k, g)
        assert (got[k].fitness, got[k].terms, got[k].info) == (one.fitness, one.terms, one.info)
