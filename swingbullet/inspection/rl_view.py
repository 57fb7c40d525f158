"""What ``inspect`` shows for an RL run: algorithm, hyperparameters, network layers, results."""

from __future__ import annotations

import csv
from typing import Any

from .source import Genome


def _learning_summary(genome: Genome) -> dict[str, Any]:
    path = genome.run_dir / "learning.csv" if genome.run_dir else None
    if path is None or not path.is_file():
        return {}
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    if not rows:
        return {"episodes": 0}
    amp = [float(r["amplitude_deg"]) for r in rows]
    ret = [float(r["return"]) for r in rows]
    return {"episodes": len(rows), "steps": int(rows[-1]["steps"]), "best_training_return": max(ret),
            "best_training_amplitude_deg": max(amp), "last_training_return": ret[-1]}


def describe_rl(genome: Genome) -> dict[str, Any]:
    """Everything ``inspect`` shows for an RL policy, as plain data."""
    d = genome.doc
    return {"source": {"path": str(genome.path), "kind": genome.kind, "run_dir": str(genome.run_dir)},
            "model": d["model"], "algo": d["algo"], "network": d["network"]["kind"], "seed": d["seed"],
            "episode_s": d["episode_s"], "theta0_deg": d["theta0_deg"], "param_overrides": d["param_overrides"],
            "fitness": {"preset": d["fitness"]["preset"], "total": d["fitness"]["total"]},
            "inputs": d["inputs"]["names"], "actions": d["policy_actions"], "action_type": d["action_type"],
            "hyperparameters": d["hyperparameters"], "layers": d["network"]["layers"],
            "parameters": d["network"]["parameters"], "run": d["run"], "learning": _learning_summary(genome)}


def format_rl(info: dict[str, Any]) -> str:
    """``describe_rl`` output as text."""
    run = info["run"]
    lines = [f"source      {info['source']['path']} ({info['source']['kind']})",
             f"model       {info['model']}   algorithm {info['algo']}   policy {info['network']} "
             f"({info['action_type']} actions)   seed {info['seed']}",
             f"episode     {info['episode_s']} s from {info['theta0_deg']} deg"
             + (f", params {info['param_overrides']}" if info["param_overrides"] else ""),
             f"fitness     {info['fitness']['total']!r} ({info['fitness']['preset']}, deterministic evaluation)",
             f"inputs      {', '.join(info['inputs'])}",
             f"actions     {', '.join(info['actions'])}",
             f"trained     {run.get('steps_done')} steps, {run.get('episodes')} episodes, "
             f"{'complete' if run.get('complete') else 'incomplete'}, wall {run.get('wall_s', 0):.0f} s"]
    for key in ("best", "last"):
        r = run.get(key) or {}
        if r:
            lines.append(f"{key:<11} step {r.get('steps')}: return {r.get('return', float('nan')):.6g}, amplitude "
                         f"{r.get('amplitude_deg', float('nan')):.2f} deg")
    lines.append("hyper       " + ", ".join(f"{k}={v}" for k, v in info["hyperparameters"].items()))
    lines.append(f"network     {info['parameters']} parameters")
    lines += [f"  {layer['name']:<40} {'x'.join(map(str, layer['shape']))}" for layer in info["layers"]]
    return "\n".join(lines) + "\n"
