"""GA pendulum episodes several to one PyBullet client (swingbullet.evolution.pendulum_batch): as alone, bit for bit."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from swingbullet.errors import SimulationBlowup
from swingbullet.evolution import pendulum_batch
from swingbullet.evolution.context import _Context
from swingbullet.evolution.evaluate import Evaluator, PoolEvaluator, chunks, job_size
from swingbullet.evolution.ga import GeneticAlgorithm
from swingbullet.evolution.network import MLPSpec
from swingbullet.evolution.run_config import default_config_path, load_run_config
from swingbullet.evolution.runner import spec_for
from swingbullet.params import load_params
from swingbullet.world import SwingWorld

EPISODE_S = 6.0  # s: past the earliest early ends (~2.5-3 s)
COMPARED = ("t", "theta", "theta_dot", "q", "qd", "action")  # what the shared client records


def _spec(episode: float = EPISODE_S, **rep: str):
    rc = load_run_config(default_config_path("ga", "pendulum")).with_overrides(episode_s=episode)
    rc = dataclasses.replace(rc, ga=dataclasses.replace(rc.ga, **rep))
    n_out = 2 if (rc.ga.output == "binary" and rc.ga.binary_read == "argmax") else 1
    mlp = rc.ga.mlp(4, n_out)
    return rc, mlp, spec_for(rc, mlp.as_dict())


def pumper(spec: MLPSpec, ratio: float = 0.7, gain: float = 40.0) -> np.ndarray:
    """Weights of a seed-input sign-output network that stands while |theta| < ratio x max|theta| (unit scale):
    the exact map's rule (stand at the bottom, squat at the extremes), one neuron per layer, the rest zero."""
    w = np.zeros(spec.n_weights)
    k = 0
    for layer, (a, b) in enumerate(zip(spec.sizes[:-1], spec.sizes[1:])):
        m = w[k:k + a * b].reshape(a, b)  # a view
        if layer == 0:
            m[0, 0], m[3, 0] = -gain, gain * ratio  # |theta|, running max
        else:  # pass neuron 0 on, centred: sigmoid(0.5) offsets cancelled by the bias
            m[0, 0] = gain
            w[k + a * b] = -0.5 * gain
        k += a * b + b
    return w


def rising_pumper(spec: MLPSpec, gain: float = 40.0) -> np.ndarray:
    """Weights of a rising-input sign-output network that is bang-bang: stands while rising (input 0 = +1),
    one neuron per layer, the rest zero."""
    w = np.zeros(spec.n_weights)
    k = 0
    for layer, (a, b) in enumerate(zip(spec.sizes[:-1], spec.sizes[1:])):
        m = w[k:k + a * b].reshape(a, b)
        m[0, 0] = gain
        if layer:
            w[k + a * b] = -0.5 * gain
        k += a * b + b
    return w


def _genomes(mlp, n, seed):
    ga = GeneticAlgorithm(dataclasses.replace(_spec()[0].ga, population_size=n), mlp, seed)
    return list(ga.population.values())


def _same(a, b) -> bool:
    return (repr(a.fitness), a.terms, a.info, a.status, a.shortcut) == (repr(b.fitness), b.terms, b.info, b.status,
                                                                        b.shortcut)


REPS = [dict(), dict(binary_read="argmax"), dict(seed_scale="radians"), dict(inputs="rising")]


@pytest.mark.parametrize("rep", REPS, ids=lambda r: "-".join(r.values()) or "shipped")
def test_shared_client_gives_each_genome_its_own_episode(rep):
    """Recordings (angles, joint states, actions, status) and fitness, any slot count, slots refilled."""
    rc, mlp, spec = _spec(**rep)
    genomes = _genomes(mlp, 10, seed=5)
    if not rep:
        genomes[3] = pumper(mlp)  # one that pumps the whole episode
    ctx = _Context(spec)
    if rep.get("inputs") == "rising":
        genomes[3] = rising_pumper(mlp)
    assert ctx.shares_client and ctx.early_stop
    alone = [ctx.run(g, early_stop=True) for g in genomes]
    scores = [ctx.score(r) for r in alone]
    assert sum(r.status != "ok" for r in alone) >= 3  # some end early (.shortcut), in slots refilled later
    if rep.get("inputs") == "rising":
        assert scores[3].info["pumps"] >= 4 and scores[3].info["theta_max_deg"] > 20.0
    if not rep:
        assert scores[3].info["pumps"] >= 6 and scores[3].info["theta_max_deg"] > 20.0
    for slots in (1, 3, 8):
        ctx_s = _Context(dataclasses.replace(spec, batch=slots))
        recs = ctx_s.run_shared(genomes, early_stop=True)
        for i, (rec, ref) in enumerate(zip(recs, alone)):
            assert rec.status == ref.status, (slots, i)
            for name in COMPARED:
                a, b = np.asarray(getattr(rec, name)), np.asarray(getattr(ref, name))
                assert a.shape == b.shape and a.tobytes() == b.tobytes(), (slots, i, name)
        assert all(_same(ctx_s.score(r), s) for r, s in zip(recs, scores))
        ctx_s.close()
    ctx.close()


def test_bodies_that_share_a_broadphase_pair_are_not_alone():
    """Why the shared client's bodies get no broadphase pairs: with the default filter they drift apart
    from the body alone (their solver islands merge); with it every step is the body's own."""
    p = load_params("pendulum", overrides={"sim.theta0_deg": "30"})
    results = {}
    for filtered in (True, False):
        sh = pendulum_batch.SharedClient(p, 3)
        if not filtered:
            for w in sh.worlds:
                for j in (-1, 0, 1):
                    sh.client.setCollisionFilterGroupMask(w.body, j, 1, -1)
        for w in sh.worlds:
            w.reset(sh.theta0)
        for k in range(240):
            for i, w in enumerate(sh.worlds):  # three different switching rhythms
                w.send_action(np.array([1.0 if (k // (9 + 4 * i)) % 2 else -1.0]))
            for _ in range(sh.worlds[0].substeps):
                sh.client.stepSimulation()
            for w in sh.worlds:
                w.finish_step()
        results[filtered] = [w.observation() for w in sh.worlds]
        sh.close()
    alone = []
    for i in range(3):
        with SwingWorld(p) as w:
            for k in range(240):
                w.step(np.array([1.0 if (k // (9 + 4 * i)) % 2 else -1.0]))
            alone.append(w.observation())
    assert all(a.tobytes() == b.tobytes() for a, b in zip(results[True], alone))
    assert any(a.tobytes() != b.tobytes() for a, b in zip(results[False], alone))


def test_a_blowup_in_one_slot_costs_only_that_genome(monkeypatch):
    rc, mlp, spec = _spec()
    genomes = [pumper(mlp), pumper(mlp, ratio=0.6), pumper(mlp, ratio=0.8)]
    ctx = _Context(dataclasses.replace(spec, batch=2))
    alone = [ctx.score(ctx.run(g)) for g in genomes]
    ctx.run_shared(genomes[:2])  # the shared client built, two slots
    victim = ctx._shared.worlds[1]
    real = victim.finish_step
    calls = {"n": 0}

    def finish_step():
        calls["n"] += 1
        o = real()
        if calls["n"] == 50:
            raise SimulationBlowup("joint rates not finite (test)")
        return o
    monkeypatch.setattr(victim, "finish_step", finish_step)
    res = ctx.evaluate_batch(genomes)
    assert res[1].status.startswith("blowup") and math.isnan(res[1].fitness)
    assert _same(res[0], alone[0]) and _same(res[2], alone[2])  # genome 2 ran in the slot genome 1 left
    ctx.close()


def test_evaluators_agree_with_the_old_lockstep():
    """Serial and pool evaluators (jobs of several genomes per client) score as the one-world lockstep."""
    rc, mlp, spec = _spec(episode=4.0)
    genomes = _genomes(mlp, 12, seed=3) + [pumper(mlp)]
    tasks = list(enumerate(genomes))
    ctx = _Context(spec)
    ref = {k: ctx.score(r) for k, r in zip(range(len(genomes)), ctx.run_batch(genomes, early_stop=True))}
    ctx.close()
    for ev in (Evaluator(spec), PoolEvaluator(spec, 2)):
        with ev:
            got = ev.evaluate(tasks)
        assert all(_same(got[k], ref[k]) for k in ref)


def test_jobs_deal_the_generation_round_robin_and_any_split_scores_the_same():
    """Jobs mix the generation (elites, children, newcomers) instead of cutting it in order, and every
    split into jobs gives each genome the same result, bit for bit."""
    tasks = list(range(10))
    assert chunks(tasks, 4) == [[0, 3, 6, 9], [1, 4, 7], [2, 5, 8]]
    assert chunks(tasks, 10) == [tasks] and chunks(tasks, 1) == [[k] for k in tasks] and chunks([], 3) == []
    assert sorted(k for c in chunks(list(range(200)), 50) for k in c) == list(range(200))
    rc, mlp, spec = _spec(episode=4.0)
    genomes = _genomes(mlp, 9, seed=5) + [pumper(mlp)]
    ctx = _Context(spec)
    ref = dict(enumerate(ctx.evaluate_batch(genomes)))
    for size in (3, 4, 7):
        for job in chunks(list(range(len(genomes))), size):
            assert all(_same(r, ref[k]) for k, r in zip(job, ctx.evaluate_batch([genomes[k] for k in job])))
    ctx.close()


def test_job_sizes():
    rc, mlp, spec = _spec()
    assert job_size(spec, 200, 1) == 100 and job_size(spec, 200, 2) == 50 and job_size(spec, 5, 2) == spec.batch
    assert job_size(dataclasses.replace(spec, fitness="eq73"), 200, 2) == spec.batch
    # (NEAT genomes share the slots as well where the fitness and world allow it: tests/test_neat_slots.py)


def test_only_where_the_muscles_can_be_stepped_from_outside():
    for over, ok in [({}, True), ({"sim.work_rule": "control"}, False), ({"pendulum.flywheel": "true"}, False),
                     ({"pendulum.pivot_viscous": "0.5"}, False), ({"sim.muscles": "python"}, False)]:
        with SwingWorld(load_params("pendulum", overrides=over)) as w:
            assert w.lockstep_ready is ok, over
    with SwingWorld(load_params("seated")) as w:
        assert not w.lockstep_ready  # its braking muscles read the states between control steps
