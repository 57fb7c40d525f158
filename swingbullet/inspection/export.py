"""A portable network file: neat-python's ``export_network_json`` layout (format_version 1.0).

NEAT genomes are exported by neat-python itself; the GA's MLP is written in the
same layout as a feed-forward network whose nodes use neat-python's
activation functions (its ``sigmoid`` is 1/(1+exp(-5 z)) and its ``tanh`` is
tanh(2.5 z), so the MLP's biases and responses are divided by 5 / 2.5 to give
exactly the MLP's outputs). A ``swingbullet`` block in ``metadata`` says how
to drive the network: input names, and input = (observation - centre) * scale;
output names, and actions = outputs clipped to [-1, 1].

:func:`activate` is a dependency-free reference evaluator of the file (what a
user outside this project would write); the tests check it against the
project's own network.
"""

from __future__ import annotations

import json
import math
from typing import Any, Sequence

from ..errors import UserError
from ..evolution.network import MLPSpec
from .source import Genome

FORMATS = ("json",)
# neat-python's activations z -> y, for the reference evaluator (neat/activations.py, 2.0.0)
_ACT = {
    "sigmoid": lambda z: 1.0 / (1.0 + math.exp(-max(-60.0, min(60.0, 5.0 * z)))),
    "tanh": lambda z: math.tanh(max(-60.0, min(60.0, 2.5 * z))),
    "sin": lambda z: math.sin(max(-60.0, min(60.0, 5.0 * z))),
    "gauss": lambda z: math.exp(-5.0 * max(-3.4, min(3.4, z)) ** 2),
    "relu": lambda z: z if z > 0.0 else 0.0,
    "identity": lambda z: z,
    "clamped": lambda z: max(-1.0, min(1.0, z)),
    "abs": abs,
    "square": lambda z: z * z,
    "cube": lambda z: z ** 3,
}
_AGG = {"sum": sum, "product": math.prod, "max": lambda x: max(x) if x else 0.0,
        "min": lambda x: min(x) if x else 0.0, "mean": lambda x: sum(x) / len(x) if x else 0.0,
        "maxabs": lambda x: max(x, key=abs) if x else 0.0}
_MLP_GAIN = {"sigmoid": 5.0, "tanh": 2.5, "relu": 1.0, "identity": 1.0}  # neat-python's internal z gain


_INPUT_RULES = {"full": "input = (observation - centre) * scale",
                "seed": "input = (|theta|, |theta - theta_prev|, |theta_prev|, max |theta| so far) from theta = "
                        "observation[0] in rad, times (2/pi, 1/(pi control_dt), 2/pi, 2/pi) if seed_scale = unit",
                "rising": "input = (+1 if theta * theta_dot > 0 else -1, |theta| 2/pi, |theta_dot| / pi, "
                          "max |theta| so far 2/pi) from theta, theta_dot = observation[0], observation[1] (rad, rad/s)",
                "phase": "input = (theta / max |theta| so far, theta_dot / max |theta_dot| so far, max |theta| so "
                         "far 2/pi), the maxima at least 0.5 deg and 3 deg/s, from theta, theta_dot = observation[0], "
                         "observation[1] (rad, rad/s)"}
_OUTPUT_RULES = {"continuous": "action = clip(output, -1, 1)",
                 "binary_sign": "action = postures.actions[0] if output[0] > 0 else postures.actions[1]",
                 "binary_argmax": "action = postures.actions[0] if output[0] >= output[1] else postures.actions[1]"}


def _metadata(doc: dict[str, Any]) -> dict[str, Any]:
    fit = doc.get("fitness", {})
    return {"fitness": fit.get("total"), "generation": doc.get("generation"), "genome_id": doc.get("genome_key"),
            "swingbullet": {"model": doc["model"], "algo": doc["algo"], "fitness_preset": fit.get("preset"),
                            "inputs": {**doc["inputs"], "rule": _INPUT_RULES[doc["inputs"].get("encoding", "full")]},
                            "outputs": {**doc["outputs"],
                                        "rule": _OUTPUT_RULES[doc["outputs"].get("decoding", "continuous")]},
                            "params": doc.get("params")}}


def _mlp_export(doc: dict[str, Any]) -> dict[str, Any]:
    from neat.export.json_format import FORMAT_VERSION
    net = doc["network"]
    sizes = list(net["sizes"])
    n_out = sizes[-1]
    keys = MLPSpec(tuple(sizes), net["hidden_activation"], net["output_activation"]).node_keys()
    nodes, conns = [], []
    last = len(net["layers"]) - 1
    for li, layer in enumerate(net["layers"]):
        act = net["output_activation"] if li == last else net["hidden_activation"]
        gain = _MLP_GAIN[act]
        for j, k in enumerate(keys[li + 1]):
            nodes.append({"id": k, "type": "output" if li == last else "hidden",
                          "activation": {"name": act, "custom": False}, "aggregation": {"name": "sum", "custom": False},
                          "bias": float(layer["biases"][j]) / gain, "response": 1.0 / gain})
            for i, s in enumerate(keys[li]):
                conns.append({"from": s, "to": k, "weight": float(layer["weights"][i][j]), "enabled": True})
    nodes += [{"id": k, "type": "input", "activation": {"name": "identity", "custom": False},
               "aggregation": {"name": "none", "custom": False}, "bias": 0.0, "response": 1.0} for k in keys[0]]
    return {"format_version": FORMAT_VERSION, "network_type": "feedforward", "metadata": {},
            "topology": {"num_inputs": sizes[0], "num_outputs": n_out, "input_keys": keys[0], "output_keys": keys[-1]},
            "nodes": nodes, "connections": conns}


def export_network(genome: Genome, fmt: str = "json") -> dict[str, Any]:
    """The genome's network in neat-python's JSON export layout, with swingbullet metadata."""
    if fmt not in FORMATS:
        raise UserError(f"unknown export format {fmt!r}: choose one of {', '.join(FORMATS)}")
    doc = genome.doc
    if genome.policy is not None:
        raise UserError(f"{genome.path} is a reinforcement-learning policy: export writes evolved networks "
                        f"(give an evolve run or its best.json); the policy itself is the SB3 zip, loadable with "
                        f"stable_baselines3's {doc.get('algo', 'ALGO').upper()}.load")
    if doc["network"]["kind"] == "mlp":
        data = _mlp_export(doc)
    else:
        from neat.export import export_network_json
        from ..evolution.genome_io import network_from_best
        data = json.loads(export_network_json(network_from_best(doc)))
    data["metadata"].update(_metadata(doc))
    from neat.export.json_format import validate_json
    validate_json(data)
    return data


def activate(data: dict[str, Any], x: Sequence[float], state: dict[int, float] | None = None) -> list[float]:
    """Evaluate an exported network once (reference implementation, standard library only).

    Feed-forward: nodes in file order (neat-python writes them in evaluation
    order). Recurrent: pass the same ``state`` dict every call (values of the
    previous step, 0 at the start), as neat-python's RecurrentNetwork does.
    """
    topo = data["topology"]
    values: dict[int, float] = dict(zip(topo["input_keys"], x))
    incoming: dict[int, list[tuple[int, float]]] = {}
    for c in data["connections"]:
        if c.get("enabled", True):
            incoming.setdefault(c["to"], []).append((c["from"], c["weight"]))
    evals = [n for n in data["nodes"] if n["type"] != "input"]
    recurrent = data["network_type"] == "recurrent"
    prev = dict(state or {})
    if recurrent:
        prev.update(values)
    new: dict[int, float] = {}
    for n in evals:
        src = prev if recurrent else values
        s = _AGG[n["aggregation"]["name"]]([src.get(i, 0.0) * w for i, w in incoming.get(n["id"], [])])
        y = _ACT[n["activation"]["name"]](n["bias"] + n["response"] * s)
        (new if recurrent else values)[n["id"]] = y
    if recurrent:
        values.update(new)
        if state is not None:
            state.clear()
            state.update(values)
    return [values.get(k, 0.0) for k in topo["output_keys"]]
