#!/usr/bin/env python3
"""Benchmark: simulated seconds per wall second for every model, in one run.

For each model it times, on the same world:
  raw      bare stepSimulation() calls (no control, no read-outs): the ceiling;
  world    SwingWorld.step with a fixed action (PD muscles, work logging);
  episode  run_episode with the model's heuristic controller, no energy read-out
           (what evolution does);
  record   run_episode with energy and COM recorded every control step (what simulate does).
Ratios against raw in the same run matter more than absolute numbers on a shared machine.

    python tools/bench.py [--seconds 20]
"""

from __future__ import annotations

import argparse
import math
import time

from swingbullet.controllers import make_controller
from swingbullet.episode import run_episode
from swingbullet.params import load_params
from swingbullet.world import SwingWorld

CASES = [
    ("pendulum", {}),
    ("standing", {}),
    ("standing", {"swing.kind": "rod"}),
    ("seated", {}),
    ("seated", {"seated.arms": "true"}),
]


def _label(model: str, over: dict) -> str:
    return model + "".join(f" {k.split('.')[-1]}={v}" for k, v in over.items())


def bench(model: str, over: dict, seconds: float) -> dict[str, float]:
    params = load_params(model, overrides=over)
    world = SwingWorld(params)
    out = {"physics_hz": params.sim.physics_hz}
    n_phys = int(seconds * params.sim.physics_hz)
    c = world.client
    world.reset(math.radians(10))
    t0 = time.perf_counter()
    for _ in range(n_phys):
        c.stepSimulation()
    out["raw"] = seconds / (time.perf_counter() - t0)
    world.reset(math.radians(10))
    a = world.start_action
    n_ctrl = int(seconds / world.control_dt)
    t0 = time.perf_counter()
    for _ in range(n_ctrl):
        world.step(a)
    out["world"] = seconds / (time.perf_counter() - t0)
    ctrl = make_controller("heuristic", world)
    for key, energy in (("episode", False), ("record", True)):
        world.reset(math.radians(10))
        t0 = time.perf_counter()
        run_episode(world, ctrl, seconds, energy=energy)
        out[key] = seconds / (time.perf_counter() - t0)
    world.close()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0, help="simulated seconds per measurement")
    args = ap.parse_args()
    print(f"simulated s per wall s ({args.seconds:g} s each)")
    print(f"{'model':<24} {'Hz':>5} {'raw':>8} {'world':>8} {'episode':>8} {'record':>8} "
          f"{'world/raw':>9} {'episode/raw':>11}")
    for model, over in CASES:
        r = bench(model, over, args.seconds)
        print(f"{_label(model, over):<24} {r['physics_hz']:>5.0f} {r['raw']:>8.1f} {r['world']:>8.1f} "
              f"{r['episode']:>8.1f} {r['record']:>8.1f} {r['world'] / r['raw']:>9.2f} "
              f"{r['episode'] / r['raw']:>11.2f}")


if __name__ == "__main__":
    main()
