#!/usr/bin/env python3
"""Benchmark: simulated seconds per CPU second for every model and both muscle models, in one run.

For each model and each ``sim.muscles`` setting it times, on the same world:
  raw      bare stepSimulation calls at the world's physics rate (no control, no read-outs), made as both
           muscle models make them (``pybullet.stepSimulation(client_id)``, positional);
           each run starts from the same saved state, 10 deg out (``restore``, as evolution starts an
           evaluation; raw does not time it);
  reads    raw plus the joint-state reads the exact work rule makes after every physics step, and nothing
           else (``sim.muscles = bullet`` with servo joints only, the defaults): reads / raw (``ceiling``) is
           the most episode / raw can be with that rule;
  raw_client  the same calls through pybullet_utils' BulletClient (``client.stepSimulation()``, a
           partial built per call: ~1.2 us more per call), how PyBullet's examples step and how this
           column was measured before stop 18 (its ratio is episode / raw_client);
  world    SwingWorld.step with a fixed action (muscles, work logging);
  episode  run_episode with the model's heuristic controller, no energy read-out (what evolution does);
  record   run_episode with energy and COM recorded every control step (what simulate does).
``sim.muscles = python`` runs the humanoids at 960 Hz (the rate its explicit PD needs), ``bullet`` at
the defaults (pendulum 240 Hz, standing rider on the rod 600 Hz with 25 solver iterations, seated rider
960 Hz); both at the model's default solver iterations. Ratios in the same
run matter more than absolute numbers on a shared machine: a model's measurements (every run, both
muscle settings) are interleaved, ``--repeat`` rounds of each, and the fastest of each counts.

    python tools/bench.py [--seconds 20] [--repeat 3] [--rules physics,hold] [--json FILE]
    python tools/bench.py --chains [--seconds 20] [--repeat 3]
    python tools/bench.py --work-error [--seconds 20]

``--chains`` prints the cost of long chains instead: the seated heuristic, hands on the chain
(``seated.arms = true``: without them the rider tips over the lowest hinge from 9 links), on 2-64 links,
each at the least physics rate the chain check allows (swingbullet.chain_modes), in simulated s per CPU
s and in CPU us per link and physics step.

``--rules`` times the bullet muscles once per ``sim.work_rule`` listed (default: physics), in the
same run, each with its own speed-up over python (the JSON's top-level numbers are the first rule's).

``--work-error`` prints how far ``sim.work_rule = control`` and ``hold`` log the muscles' work from the
exact per-physics-step sum (``physics``) on the heuristic's episode, per joint (swingbullet.work_rules).

Not imported by the package.
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import pybullet as pb

from swingbullet.controllers import make_controller
from swingbullet.episode import run_episode
from swingbullet.params import load_params
from swingbullet.world import SwingWorld

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:  # tools/toolargs.py, also when a test imports this file
    sys.path.insert(0, _HERE)
from toolargs import ToolParser, check_output, names, number, returns_code, whole, write_output  # noqa: E402

CASES = [
    ("pendulum", {}),
    ("standing", {}),
    ("standing", {"swing.kind": "chain"}),
    ("seated", {}),
    ("seated", {"seated.arms": "true"}),
]
MUSCLES = {"bullet": {}, "python": {"sim.muscles": "python"}}
RULES = {"physics": {}, "hold": {"sim.work_rule": "hold"}, "control": {"sim.work_rule": "control"}}  # --rules
PYTHON_HUMANOID_HZ = "960"  # Hz: the rate sim.muscles = python needs for the humanoids (params)


def _label(model: str, over: dict) -> str:
    return model + "".join(f" {k.split('.')[-1]}={v}" for k, v in over.items())


def _best(run, repeat: int) -> float:
    """The least CPU time of ``repeat`` calls of ``run()`` (the one least disturbed by other work), s."""
    out = []
    for _ in range(repeat):
        t0 = time.process_time()
        run()
        out.append(time.process_time() - t0)
    return min(out)


def _best_interleaved(runs: dict, repeat: int) -> dict[str, float]:
    """The least CPU time of each of ``runs`` over ``repeat`` rounds, each round calling every run once, s.

    Each run returns the CPU time it measured itself (so that set-up can be left out). Interleaved, so
    that a change in the machine's load falls on every measurement of a model alike and the ratios
    between them (episode / raw) stay meaningful on a shared machine."""
    best = {k: math.inf for k in runs}
    for _ in range(repeat):
        for key, run in runs.items():
            best[key] = min(best[key], run())
    return best


def _runs(model: str, over: dict, muscles: str, seconds: float, rule: str = "physics") -> tuple[SwingWorld, dict]:
    """A world of one model and muscle setting (``rule``: its sim.work_rule, bullet only), and its timed runs
    (raw, raw_client, reads where it applies, world, episode, record), each from the state 10 deg out, returned
    to with ``restore`` as evolution does (swingbullet.evolution)."""
    o = {**over, **MUSCLES[muscles], **(RULES[rule] if muscles == "bullet" else {})}
    if muscles == "python" and model != "pendulum":
        o["sim.physics_hz"] = PYTHON_HUMANOID_HZ
    params = load_params(model, overrides=o)
    world = SwingWorld(params)
    world.reset(math.radians(10))
    world.save()
    c = world.client
    per_call = world.control_dt if muscles == "bullet" and params.sim.work_rule == "control" else world.dt
    n_raw = int(round(seconds / per_call))
    a = world.start_action
    n_ctrl = int(seconds / world.control_dt)
    ctrl = make_controller("heuristic", world)

    def raw() -> float:  # bare stepSimulation calls as the world's muscles make them (the restore not timed)
        world.restore()
        step, cid = pb.stepSimulation, c._client
        t0 = time.process_time()
        for _ in range(n_raw):
            step(cid)
        return time.process_time() - t0

    def raw_client() -> float:  # the same through the BulletClient wrapper (the raw of earlier sessions)
        world.restore()
        t0 = time.process_time()
        for _ in range(n_raw):
            c.stepSimulation()
        return time.process_time() - t0

    def reads() -> float:  # raw plus the joint-state reads the exact work rule makes (bullet muscles only)
        im = world._muscles._m
        world.restore()
        step, get, cid, body, sub = pb.stepSimulation, pb.getJointStates, c._client, im._body, im._sub
        work_read, read = im._work_read, im._read
        t0 = time.process_time()
        for _ in range(n_ctrl):
            [step(cid) or get(body, work_read, cid) for _ in range(sub - 1)]
            step(cid)
            get(body, read, cid)
        return time.process_time() - t0

    def hold() -> float:
        t0 = time.process_time()
        world.restore()
        for _ in range(n_ctrl):
            world.step(a)
        return time.process_time() - t0

    def episode(energy: bool = False, duration: float = seconds) -> float:
        t0 = time.process_time()
        world.restore()
        run_episode(world, ctrl, duration, energy=energy)
        return time.process_time() - t0
    episode(True, world.control_dt)  # once untimed: first-call costs (imports, caches) are not the episode's
    runs = {"raw": raw, "raw_client": raw_client, "world": hold, "episode": episode, "record": lambda: episode(True)}
    if muscles == "bullet" and params.sim.work_rule == "physics" and world._muscles._m._exact_servos:
        runs["reads"] = reads  # (the reads of ImplicitMuscles._step_exact_servos: tests/test_bench_reads.py)
    return world, runs


def _setting(m: str, rule: str) -> str:
    """Row name of a muscle setting: ``bullet`` (default work rule), ``bullet/hold``, ..., ``python``."""
    return m if m == "python" or rule == "physics" else f"{m}/{rule}"


def bench_model(model: str, over: dict, seconds: float, repeat: int = 3,
                rules: tuple[str, ...] = ("physics",)) -> dict[str, dict[str, float]]:
    """One model, both muscle settings (bullet once per work rule in ``rules``), every run interleaved:
    per setting raw, raw_client, reads (bullet), world, episode, record (simulated s per CPU s), episode / raw,
    episode / raw_client, ceiling (bullet) and 10 s evaluations per CPU s."""
    worlds, runs = {}, {}
    for m in MUSCLES:
        for rule in (rules if m == "bullet" else ("physics",)):
            key = _setting(m, rule)
            worlds[key], r = _runs(model, over, m, seconds, rule)
            runs.update({(key, k): f for k, f in r.items()})
    cpu = _best_interleaved(runs, repeat)
    out = {}
    for m, world in worlds.items():
        row = {"physics_hz": world.params.sim.physics_hz}
        row.update({k: seconds / v for (mm, k), v in cpu.items() if mm == m})
        row["episode_over_raw"] = row["episode"] / row["raw"]
        row["episode_over_raw_client"] = row["episode"] / row["raw_client"]
        if "reads" in row:  # the most episode / raw can be with the exact work's reads and no Python at all
            row["ceiling"] = row["reads"] / row["raw"]
        row["evaluations_per_s_10s"] = row["episode"] / 10.0  # 10 s episodes per CPU second, one core
        out[m] = row
        world.close()
    return out


CHAIN_LINKS = (2, 4, 8, 16, 32, 64)


def chains(seconds: float, repeat: int) -> dict[str, dict[str, float]]:
    """Seated heuristic, hands on the chain, per chain length at the least rate its chain allows: speed and
    cost per link-step."""
    from swingbullet.chain_modes import needed_rate
    print(f"{'links':>5} {'Hz':>6} {'mode Hz':>8} {'sim s/CPU s':>12} {'us/step':>8} {'us/link-step':>13}")
    out = {}
    for links in CHAIN_LINKS:
        chain = {"swing.links": str(links), "seated.arms": "true"}
        probe = SwingWorld(load_params("seated", overrides={**chain, "sim.physics_hz": "12000"}))
        omega = probe.chain_omega
        probe.close()
        hz = max(240.0, needed_rate(omega, 60.0))
        world = SwingWorld(load_params("seated", overrides={**chain, "sim.physics_hz": f"{hz:g}"}))
        ctrl = make_controller("heuristic", world)

        def episode():
            world.reset(math.radians(10))
            run_episode(world, ctrl, seconds, energy=False)
        speed = seconds / _best(episode, repeat)
        world.close()
        us = 1e6 / (speed * hz)
        out[str(links)] = {"physics_hz": hz, "fastest_mode_hz": omega / (2 * math.pi), "episode": speed,
                           "us_per_step": us, "us_per_link_step": us / links}
        print(f"{links:>5} {hz:>6.0f} {omega / (2 * math.pi):>8.1f} {speed:>12.1f} {us:>8.1f} {us / links:>13.2f}",
              flush=True)
    return out


WORK_CASES = [("standing", {}), ("seated", {}), ("seated", {"seated.arms": "true"})]


def work_error(seconds: float) -> dict[str, dict]:
    """The inexact work rules (``sim.work_rule`` = control, hold) against the exact per-physics-step sum
    (physics), on the heuristic's episode from 10 deg: per joint the net, positive and negative work (J) and
    the integral of tau^2 (N^2 m^2 s), the largest |cumulative work difference| (J), the share of control
    steps run as one call (hold), and the largest swing-angle difference (deg; the same motion: 0 at
    power-of-two substeps, to rounding otherwise)."""
    out = {}
    rules = ("physics", "control", "hold")
    for model, over in WORK_CASES:
        recs, held = {}, {}
        for rule in rules:
            world = SwingWorld(load_params(model, overrides={**over, "sim.work_rule": rule}))
            world.reset(math.radians(10))
            recs[rule] = run_episode(world, make_controller("heuristic", world), seconds, energy=False)
            held[rule] = world._muscles._m.held_steps / max(1, len(recs[rule].t) - 1)
            world.close()
        label = _label(model, over)
        ex = recs["physics"]
        row = {"hz": ex.meta["parameters"]["sim"]["physics_hz"], "rules": {}}
        print(f"{label} ({row['hz']:g} Hz): {seconds:g} s heuristic, work per joint (J) net / positive / negative, "
              f"integral of tau^2 (N^2 m^2 s)")
        for rule, rec in recs.items():
            dtheta = float(np.degrees(np.max(np.abs(ex.theta - rec.theta))))
            cum = float(np.max(np.abs(np.cumsum((rec.work - ex.work).sum(axis=1)))))
            joints = {}
            for k, name in enumerate(ex.joint_names):
                w = rec.work[:, k]
                joints[name] = {"net": float(w.sum()), "positive": float(w[w > 0].sum()),
                                "negative": float(w[w < 0].sum()), "tau_sq": float(rec.tau_sq[:, k].sum())}
            row["rules"][rule] = {"max_theta_difference_deg": dtheta, "max_cumulative_work_difference_J": cum,
                                  "held_share": held[rule], "joints": joints}
            print(f"  {rule:<8} held {held[rule]:5.1%}  |sum W - exact| <= {cum:9.4f} J  theta differs "
                  f"<= {dtheta:.2g} deg")
            for name, j in joints.items():
                print(f"    {name:<9} {j['net']:>10.3f} {j['positive']:>10.3f} {j['negative']:>10.3f} "
                      f"{j['tau_sq']:>13.1f}", flush=True)
        out[label] = row
    return out


@returns_code
def main(argv: list[str] | None = None) -> int:
    from swingbullet.cli import report_error
    from swingbullet.errors import UserError
    ap = ToolParser("bench", __doc__)
    ap.add_argument("--seconds", type=number(0.0, 3600.0, low_open=True, unit="seconds"), default=20.0,
                    help="simulated seconds per measurement, in (0, 3600] (default 20)")
    ap.add_argument("--repeat", type=whole(1, 1000), default=3,
                    help="runs per measurement, at least 1; the fastest counts (default 3)")
    ap.add_argument("--json", metavar="FILE", help="also write the numbers as JSON to FILE (checked before the "
                    "benchmark starts; an existing file is replaced)")
    ap.add_argument("--chains", action="store_true", help="long chains instead: cost per link at the rate each needs")
    ap.add_argument("--work-error", action="store_true",
                    help="instead: the work sim.work_rule = control / hold log against the exact per-physics-step sum")
    ap.add_argument("--rules", type=names(tuple(RULES)), default=("physics",), metavar="RULE[,RULE]",
                    help="sim.work_rule settings of the bullet muscles to time, each in the same run (physics, hold, "
                         "control; default physics); speed-up = each over python")
    args = ap.parse_args(argv)
    rules = args.rules
    try:
        check_output(args.json, "--json")
    except UserError as exc:
        return report_error("bench", exc)
    if args.work_error:
        doc = work_error(args.seconds)
        if args.json:
            write_output(args.json, json.dumps({"seconds": args.seconds, "work_error": doc}, indent=2))
        return 0
    if args.chains:
        doc = chains(args.seconds, args.repeat)
        if args.json:
            write_output(args.json, json.dumps({"seconds": args.seconds, "chains": doc}, indent=2))
        return 0
    print(f"simulated s per CPU s ({args.seconds:g} s each, fastest of {args.repeat}; "
          f"10 s evaluations/s = episode / 10; speed-up = episode bullet / python)")
    print(f"{'model':<24} {'muscles':<14} {'Hz':>5} {'raw':>8} {'raw_cl':>8} {'reads':>8} {'world':>8} "
          f"{'episode':>8} {'record':>8} {'ep/raw':>6} {'ep/raw_cl':>9} {'ceiling':>7} {'ev/s':>6} {'speed-up':>8}")
    doc: dict[str, dict] = {}
    for model, over in CASES:
        label = _label(model, over)
        rows = bench_model(model, over, args.seconds, args.repeat, rules)
        first = _setting("bullet", rules[0])
        gain = rows[first]["episode"] / rows["python"]["episode"]
        for m, r in rows.items():
            r["speed_up"] = r["episode"] / rows["python"]["episode"]
            reads, ceiling = (f"{r['reads']:>8.1f}", f"{r['ceiling']:>7.2f}") if "reads" in r else (" " * 8, " " * 7)
            print(f"{label:<24} {m:<14} {r['physics_hz']:>5.0f} {r['raw']:>8.1f} {r['raw_client']:>8.1f} {reads} "
                  f"{r['world']:>8.1f} {r['episode']:>8.1f} {r['record']:>8.1f} {r['episode_over_raw']:>6.2f} "
                  f"{r['episode_over_raw_client']:>9.2f} {ceiling} {r['evaluations_per_s_10s']:>6.2f} "
                  f"{r['speed_up']:>8.2f}", flush=True)
        doc[label] = {"raw": rows[first]["raw"], "raw_client": rows[first]["raw_client"],
                      "episode": rows[first]["episode"], "episode_over_raw": rows[first]["episode_over_raw"],
                      "episode_over_raw_client": rows[first]["episode_over_raw_client"],
                      "ceiling": rows[first].get("ceiling"),
                      "muscles": rows, "bullet_over_python_episode": gain}
    if args.json:
        write_output(args.json, json.dumps({"seconds": args.seconds, "models": doc}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
