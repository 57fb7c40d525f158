"""The shared-client lockstep's plain-float shortcuts give the numbers of the general path, bit for bit."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from swingbullet.evolution.batch import BatchController, BatchNetworks
from swingbullet.evolution.context import _Context
from swingbullet.evolution.representation import controller_from_blocks
from swingbullet.evolution.network import MLP
from swingbullet.evolution.shortcut import _equal
from swingbullet.params import load_params
from swingbullet.servo_profile import trapezoid
from swingbullet.world import SwingWorld
from test_pendulum_batch import COMPARED, _genomes, _spec, pumper

NAN = math.nan


@pytest.mark.parametrize("a, b", [([1.0], [1.0]), ([1.0], [-1.0]), ([NAN], [NAN]), ([0.0], [-0.0]),
                                  ([0.5, NAN], [0.5, NAN]), ([0.5, 1.0], [0.5, 1.0]), ([1.0], [1.0, 1.0]),
                                  ([], [])])
def test_action_equality_is_numpys(a, b):
    """IdleStop's comparison of actions (lists or arrays) is np.array_equal's, NaN included (a NaN list
    compared with itself is unequal, where Python's list == would say equal)."""
    want = bool(np.array_equal(np.array(a), np.array(b)))
    for x, y in ((a, b), (np.array(a), b), (a, np.array(b)), (np.array(a), np.array(b))):
        assert _equal(x, y) is want
    assert _equal(a, a) is bool(np.array_equal(np.array(a), np.array(a)))


@pytest.mark.parametrize("read", ["sign", "argmax"])
def test_a_network_that_outputs_nan_takes_the_posture_it_takes_alone(read):
    """binary_sign skips the NaN -> 0 replacement in the batch (NaN > 0 is False, as 0 > 0): the decision
    of a row whose outputs are NaN is the genome-alone controller's, as is every other row's."""
    rc, mlp, spec = _spec(binary_read=read)
    ctx = _Context(spec)
    rng = np.random.default_rng(3)
    weights = [rng.normal(size=mlp.n_weights) for _ in range(4)]
    weights[1] = np.full(mlp.n_weights, NAN)
    weights[2][-1] = NAN  # one output's bias
    batch = BatchController(BatchNetworks(mlp, weights), ctx.inputs, ctx.outputs, len(weights))
    alone = [controller_from_blocks(MLP(mlp, w), ctx.inputs, ctx.outputs) for w in weights]
    for c in alone:
        c.reset()
    for k in range(5):
        obs = np.array([[0.1 * (k + 1) * (-1) ** i, 0.3, 3.4, 0.0] for i in range(len(weights))])
        acts = batch.act(obs)
        for i, c in enumerate(alone):
            assert acts[i].tobytes() == np.asarray(c.act(obs[i]), dtype=float).tobytes(), (k, i)
    ctx.close()


def test_finish_step_returns_the_observation():
    """SwingWorld.finish_step's list is observation()'s numbers; a list action is a float array's."""
    p = load_params("pendulum", overrides={"sim.theta0_deg": "30"})
    with SwingWorld(p) as w, SwingWorld(p) as v:
        for k in range(40):
            a = [1.0 if (k // 7) % 2 else -1.0]
            w.send_action(a)
            v.send_action(np.array(a))
            for _ in range(w.substeps):
                w.client.stepSimulation()
                v.client.stepSimulation()
            got = w.finish_step()
            assert isinstance(got, list) and np.array(got).tobytes() == w.observation().tobytes()
            assert np.array(v.finish_step()).tobytes() == np.array(got).tobytes()


def test_trapezoid_ends_at_the_target_at_rest():
    """The reference profile: at most vmax, speed changes of at most a T until the step that lands exactly on
    the target, where it stops."""
    T, a, vmax = 1.0 / 60.0, 40.0, 2.0
    for e0 in (0.3, -0.3, 1e-6, 0.0):
        pos, v = 0.0, 0.0
        for _ in range(200):
            dr, v1 = trapezoid(e0 - pos, v, a, vmax, T)
            assert abs(v1) <= vmax
            assert (dr == e0 - pos and v1 == 0.0) or abs(v1 - v) <= a * T * (1 + 1e-12)
            pos, v = pos + dr, v1
        assert pos == e0 and v == 0.0


def test_a_shared_client_used_again_gives_the_same_episodes():
    """Jobs after jobs on one shared client (as an evaluator's): every recording as the first time, bit for bit
    (bodies a job left idle take the next job's genomes from their reset, as alone)."""
    rc, mlp, spec = _spec()
    genomes = [pumper(mlp, 0.6)] + _genomes(mlp, 4, seed=2) + [pumper(mlp, 0.7), pumper(mlp, 0.8)]
    ctx = _Context(dataclasses.replace(spec, batch=3))
    first = ctx.run_shared(genomes, early_stop=True)
    for _ in range(2):
        again = ctx.run_shared(genomes[::-1], early_stop=True)[::-1]
        for a, b in zip(first, again):
            assert a.status == b.status
            assert all(np.asarray(getattr(a, n)).tobytes() == np.asarray(getattr(b, n)).tobytes() for n in COMPARED)
    ctx.close()
