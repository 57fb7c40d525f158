"""Shared helpers for the tests."""

from __future__ import annotations

import math

import pytest

from swingbullet.controllers import make_controller
from swingbullet.episode import run_episode
from swingbullet.params import load_params
from swingbullet.world import SwingWorld

# Every model variant the world must handle: (model, overrides).
VARIANTS = [
    ("pendulum", {}),
    ("pendulum", {"pendulum.flywheel": "true"}),
    ("standing", {}),
    ("standing", {"swing.kind": "chain"}),
    ("standing", {"swing.kind": "chain", "swing.links": "3", "swing.length": "2.5"}),
    ("seated", {}),
    ("seated", {"swing.kind": "rod"}),
    ("seated", {"seated.arms": "true"}),
]


def variant_id(v: tuple[str, dict]) -> str:
    return v[0] + "".join(f"-{k.split('.')[-1]}={val}" for k, val in v[1].items())


def episode(model: str, controller: str, duration: float, **overrides: str):
    """Run one episode and return (world, recording); the world is closed."""
    params = load_params(model, overrides=overrides)
    world = SwingWorld(params)
    try:
        world.reset(math.radians(params.sim.theta0_deg))
        rec = run_episode(world, make_controller(controller, world), duration)
    finally:
        world.close()
    return world, rec


@pytest.fixture
def tmp_out(tmp_path):
    return tmp_path / "out"
