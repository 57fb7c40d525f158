"""tools/bench.py's ``reads`` run makes exactly the PyBullet calls the exact work rule's control step makes.

``reads`` is the ceiling of episode / raw (stepping plus the joint-state reads, nothing else); it copies
``ImplicitMuscles._step_exact_servos``'s calls, so a change there must show here. Both are recorded by
wrapping ``pybullet.stepSimulation`` and ``pybullet.getJointStates`` (looked up at call time by both).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pybullet
import pytest

TOOLS = Path(__file__).resolve().parents[1] / "tools"


def _bench():
    sys.path.insert(0, str(TOOLS))
    spec = importlib.util.spec_from_file_location("bench_tool", TOOLS / "bench.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("model, over", [("pendulum", {}), ("standing", {}), ("standing", {"swing.kind": "chain"}),
                                         ("seated", {}), ("seated", {"seated.arms": "true"})])
def test_reads_makes_the_control_steps_calls(model, over, monkeypatch):
    bench = _bench()
    world, runs = bench._runs(model, over, "bullet", 3.0 / 60.0)  # three control steps (60 Hz control)
    assert "reads" in runs
    calls: list[tuple] = []
    step, get = pybullet.stepSimulation, pybullet.getJointStates

    def rec_step(*a, **k):
        calls.append(("step", a, tuple(sorted(k.items()))))
        return step(*a, **k)

    def rec_get(*a, **k):
        calls.append(("get", tuple(tuple(x) if isinstance(x, list) else x for x in a), tuple(sorted(k.items()))))
        return get(*a, **k)

    monkeypatch.setattr(pybullet, "stepSimulation", rec_step)
    monkeypatch.setattr(pybullet, "getJointStates", rec_get)
    runs["reads"]()
    by_bench = list(calls)
    world.restore()
    calls.clear()
    for _ in range(3):
        world.step(world.start_action)
    by_world = list(calls)
    monkeypatch.undo()
    world.close()
    assert len(by_bench) == 3 * 2 * world.substeps  # a step and a read per physics step
    assert by_bench == by_world
