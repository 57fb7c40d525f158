"""The best genome: ``best.json`` (safe, human-readable) and ``best.pkl`` (for neat-python users).

best.json is a :class:`~.best_doc.BestDocument` (``to_dict`` / ``from_dict``). Its fields:

- ``format``: "swingbullet-best-1"; ``algo``: "neat" | "ga"; ``model``;
  ``generation`` and ``genome_key`` where it was found; ``seed``;
- ``fitness``: ``preset``, ``total``, ``terms`` (sum to total), ``info``, ``weights``;
- ``episode_s``, ``theta0_deg``, ``param_overrides``, ``params`` (every world parameter);
- ``inputs``: ``names`` (the observation the controller reads), ``centre``, ``scale``,
  ``encoding`` ("full": network input = (obs - centre) * scale; "seed": the report's four
  sign-free inputs, with ``seed_scale`` and ``control_dt``; "rising": whether |theta| grows,
  |theta|, |theta_dot| and the max |theta| so far, see :mod:`.representation`),
  ``network_names`` (the network's inputs);
  ``outputs``: ``names`` (actions), ``decoding`` ("continuous": outputs clipped to [-1, 1];
  "binary_sign" / "binary_argmax": ``postures`` names and actions chosen by the outputs),
  ``network_names``. Files without ``encoding`` / ``decoding`` are full / continuous;
- ``network``: NEAT: ``kind`` (feedforward | recurrent), ``input_keys``,
  ``output_keys``, ``nodes`` (key, activation, aggregation, bias, response),
  ``connections`` (in, out, weight, enabled), both in the genome's own order: neat-python
  sums a node's inputs in that order, and a chaotic rider diverges on the last bit; GA: ``kind`` "mlp", ``sizes``,
  activations and ``layers`` (weights [n_in][n_out], biases);
- ``config``: ``file`` and ``text`` (the full INI the run used: what a
  neat-python user needs to rebuild the genome).

best.pkl: NEAT: the ``neat.DefaultGenome`` itself; GA: a dict with the weight
vector and the MLP spec.
"""

from __future__ import annotations

import pickle
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..errors import UserError
from ..rundir import write_atomic, write_json_atomic
from .best_doc import BEST_FORMAT, BestDocument
from .network import MLP, MLPSpec
from .representation import RepresentedController, controller_from_blocks

FORMAT = BEST_FORMAT


def neat_network_dict(genome: Any, config: Any, kind: str) -> dict[str, Any]:
    gc = config.genome_config
    return {
        "kind": kind,
        "input_keys": list(gc.input_keys), "output_keys": list(gc.output_keys),
        "nodes": [{"key": k, "activation": n.activation, "aggregation": n.aggregation,
                   "bias": n.bias, "response": n.response} for k, n in genome.nodes.items()],
        "connections": [{"in": k[0], "out": k[1], "weight": c.weight, "enabled": bool(c.enabled)}
                        for k, c in genome.connections.items()],
    }


def mlp_network_dict(spec: MLPSpec, weights: np.ndarray) -> dict[str, Any]:
    net = MLP(spec, weights)
    return {"kind": "mlp", **spec.as_dict(),
            "layers": [{"weights": w.tolist(), "biases": b.tolist()} for w, b in net.layers]}


def write_best(out: Path, doc: BestDocument, pickled: Any) -> None:
    """Write best.json and best.pkl atomically."""
    write_json_atomic(Path(out) / "best.json", doc.to_dict())
    write_atomic(Path(out) / "best.pkl", pickle.dumps(pickled, protocol=pickle.HIGHEST_PROTOCOL))


def read_best(path: str | Path) -> BestDocument:
    """best.json, size-checked, parsed as strict JSON and validated field by field (UserError otherwise)."""
    from .documents import read_json_doc
    path = Path(path)
    return BestDocument.from_dict(read_json_doc(path, "best.json"), str(path))


def _plain(doc: BestDocument | Mapping[str, Any]) -> Mapping[str, Any]:
    return doc.to_dict() if isinstance(doc, BestDocument) else doc


def network_from_best(doc: BestDocument | Mapping[str, Any]) -> Any:
    """A network (``activate``, maybe ``reset``) rebuilt from best.json alone (no pickle)."""
    doc = _plain(doc)
    net = doc["network"]
    if net["kind"] == "mlp":
        spec = MLPSpec(tuple(net["sizes"]), net["hidden_activation"], net["output_activation"])
        flat = np.concatenate([np.concatenate([np.ravel(layer["weights"]), layer["biases"]])
                               for layer in net["layers"]])
        return MLP(spec, flat)
    import neat
    from .neat_run import load_neat_config, make_network, split_neat_text
    import configparser
    parser = configparser.ConfigParser(interpolation=None)
    parser.read_string(doc["config"]["text"])
    config = load_neat_config(split_neat_text(parser), where="best.json config")
    genome = neat.DefaultGenome(doc.get("genome_key", 0))
    gc = config.genome_config
    for n in net["nodes"]:
        if n["activation"] not in gc.activation_defs.functions:
            raise UserError(f"best.json: node {n['key']} has unknown activation {n['activation']!r}")
        if n["aggregation"] not in gc.aggregation_function_defs.functions:
            raise UserError(f"best.json: node {n['key']} has unknown aggregation {n['aggregation']!r}")
        node = gc.node_gene_type(n["key"])
        node.activation, node.aggregation = n["activation"], n["aggregation"]
        node.bias, node.response = n["bias"], n["response"]
        genome.nodes[n["key"]] = node
    for c in net["connections"]:
        key = (c["in"], c["out"])
        conn = gc.connection_gene_type(key, innovation=0)
        conn.weight, conn.enabled = c["weight"], c["enabled"]
        genome.connections[key] = conn
    return make_network(genome, config, net["kind"])


def controller_from_best(doc: BestDocument | Mapping[str, Any], checked: bool = False) -> RepresentedController:
    """The rider of best.json as a controller for a world of its model (inputs / outputs as it was evolved);
    ``checked``: ``act`` refuses a wrong-length or non-finite observation (the Python API's)."""
    doc = _plain(doc)
    net = network_from_best(doc)
    return controller_from_blocks(net, doc["inputs"], doc["outputs"], list_input=not isinstance(net, MLP),
                                  checked=checked)
