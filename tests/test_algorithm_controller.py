"""``Algorithm.make_controller`` builds the genome's controller exactly as the evaluator does.

For the GA with the study's binary sign-free representation and for NEAT, the controller the
algorithm interface makes must reproduce the evaluator's episode (the same actions at every control
step, the same swing trajectory and fitness) for every genome of a small first generation, and
the generation must hold genomes that act differently (so the comparison can fail).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from swingbullet.episode import run_episode
from swingbullet.evolution.evaluate import _context
from swingbullet.evolution.fitness import FitnessWeights, get_preset
from swingbullet.evolution.run_config import config_dir, load_run_config
from swingbullet.evolution.runner import _model_io, spec_for
from swingbullet.evolution.algorithms import make_algorithm


@pytest.mark.parametrize("config, overrides", [
    ("ga_pendulum.ini", {"population_size": 6}),
    ("neat_pendulum.ini", {}),
])
def test_interface_controller_matches_evaluator(config: str, overrides: dict) -> None:
    rc = load_run_config(config_dir() / config).with_overrides(episode_s=4.0)
    if rc.ga is not None:
        rc = replace(rc, ga=replace(rc.ga, **overrides))
        assert rc.ga.representation.output == "binary"  # the shipped GA config is the study's representation
    io = _model_io(rc)
    algo = make_algorithm(rc, io, seed=3)
    ctx = _context(spec_for(rc, algo.eval_network()))
    preset = get_preset(rc.fitness)
    weights = FitnessWeights(**vars(rc.weights))
    tasks = algo.tasks()[:6]
    actions = set()
    for key, payload in tasks:
        expected = ctx.run(payload)
        ctx.world.restore()
        got = run_episode(ctx.world, algo.make_controller(payload, io["blocks"]), rc.episode_s)
        np.testing.assert_array_equal(got.action, expected.action, err_msg=str(key))
        np.testing.assert_array_equal(got.theta, expected.theta, err_msg=str(key))
        assert preset(got, weights).total == ctx.evaluate(payload).fitness, key
        actions.add(expected.action.tobytes())
    assert len(actions) > 1, "every genome acted alike: the comparison proves nothing"
