"""A genome's network as a graph: named nodes, connections, pruning, a table and JSON.

NEAT and the GA's fixed MLP become one :class:`Graph` with neat-python's key
convention: inputs -1..-n (named after the observation: theta, theta_dot,
knee_q, ...), outputs 0..m-1 (named after the actions: knee, hip, ...),
hidden nodes the other keys (MLP: numbered layer by layer from m).

A node is *used* when an enabled path leads from it to an output; pruning
drops the hidden nodes that are not used and every connection that is
disabled or touches a dropped node (what neat-python's feed-forward network
evaluates anyway).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

from ..evolution.network import MLPSpec
from .source import Genome


@dataclass(frozen=True)
class Node:
    key: int
    kind: str  # "input" | "hidden" | "output"
    name: str  # observation / action name, or "h<key>"
    activation: str
    aggregation: str
    bias: float
    response: float
    used: bool = True


@dataclass(frozen=True)
class Connection:
    src: int
    dst: int
    weight: float
    enabled: bool
    used: bool = True


@dataclass(frozen=True)
class Graph:
    kind: str  # feedforward | recurrent | mlp
    nodes: tuple[Node, ...]
    connections: tuple[Connection, ...]
    meta: dict[str, Any] = field(default_factory=dict)

    def node(self, key: int) -> Node:
        return next(n for n in self.nodes if n.key == key)

    def counts(self) -> dict[str, int]:
        """Node and connection counts: by kind, enabled/disabled, and the unused ones pruning drops."""
        by = {k: sum(1 for n in self.nodes if n.kind == k) for k in ("input", "hidden", "output")}
        return {
            "inputs": by["input"], "hidden": by["hidden"], "outputs": by["output"], "nodes": len(self.nodes),
            "connections": len(self.connections),
            "enabled": sum(1 for c in self.connections if c.enabled),
            "disabled": sum(1 for c in self.connections if not c.enabled),
            "unused_hidden": sum(1 for n in self.nodes if n.kind == "hidden" and not n.used),
            "unused_inputs": sum(1 for n in self.nodes if n.kind == "input" and not n.used),
            "unused_connections": sum(1 for c in self.connections if c.enabled and not c.used),
        }

    def pruned(self) -> "Graph":
        """Only used hidden nodes (inputs and outputs stay) and used enabled connections."""
        nodes = tuple(n for n in self.nodes if n.kind != "hidden" or n.used)
        keep = {n.key for n in nodes}
        conns = tuple(c for c in self.connections if c.enabled and c.used and c.src in keep and c.dst in keep)
        return Graph(self.kind, nodes, conns, dict(self.meta, pruned=True))


def _n(count: int, noun: str) -> str:
    """``count noun``, the noun plural unless the count is 1."""
    return f"{count} {noun}" + ("" if count == 1 else "s")


def _used_nodes(outputs: list[int], conns: list[tuple[int, int, bool]]) -> set[int]:
    """Nodes from which an enabled path leads to an output (outputs included)."""
    back: dict[int, list[int]] = {}
    for s, d, en in conns:
        if en:
            back.setdefault(d, []).append(s)
    seen = set(outputs)
    todo = list(outputs)
    while todo:
        k = todo.pop()
        for s in back.get(k, []):
            if s not in seen:
                seen.add(s)
                todo.append(s)
    return seen


def _finish(kind: str, raw_nodes: list[dict[str, Any]], raw_conns: list[tuple[int, int, float, bool]],
            outputs: list[int], meta: dict[str, Any]) -> Graph:
    used = _used_nodes(outputs, [(s, d, e) for s, d, _, e in raw_conns])
    nodes = tuple(Node(**n, used=n["key"] in used) for n in raw_nodes)
    conns = tuple(Connection(s, d, w, e, used=e and d in used and s in used) for s, d, w, e in raw_conns)
    return Graph(kind, nodes, conns, meta)


def graph_of(doc: dict[str, Any]) -> Graph:
    """The network of a best.json document as a :class:`Graph`."""
    in_names = list(doc["inputs"].get("network_names", doc["inputs"]["names"]))
    out_names = list(doc["outputs"].get("network_names", doc["outputs"]["names"]))
    net = doc["network"]
    meta = {"model": doc["model"], "algo": doc["algo"]}
    if net["kind"] == "mlp":
        return _mlp_graph(net, in_names, out_names, meta)
    in_keys, out_keys = list(net["input_keys"]), list(net["output_keys"])
    nodes: list[dict[str, Any]] = [dict(key=k, kind="input", name=in_names[i], activation="identity",
                                        aggregation="none", bias=0.0, response=1.0)
                                   for i, k in enumerate(in_keys)]
    out_pos = {k: i for i, k in enumerate(out_keys)}
    for n in net["nodes"]:
        k = n["key"]
        kind = "output" if k in out_pos else "hidden"
        nodes.append(dict(key=k, kind=kind, name=out_names[out_pos[k]] if kind == "output" else f"h{k}",
                          activation=n["activation"], aggregation=n["aggregation"], bias=float(n["bias"]),
                          response=float(n["response"])))
    conns = [(c["in"], c["out"], float(c["weight"]), bool(c["enabled"])) for c in net["connections"]]
    return _finish(net["kind"], nodes, conns, out_keys, meta)


def _mlp_graph(net: dict[str, Any], in_names: list[str], out_names: list[str], meta: dict[str, Any]) -> Graph:
    sizes = list(net["sizes"])
    keys = MLPSpec(tuple(sizes), net["hidden_activation"], net["output_activation"]).node_keys()
    nodes: list[dict[str, Any]] = [dict(key=k, kind="input", name=in_names[i], activation="identity",
                                        aggregation="none", bias=0.0, response=1.0) for i, k in enumerate(keys[0])]
    conns: list[tuple[int, int, float, bool]] = []
    last = len(sizes) - 2
    for li, layer in enumerate(net["layers"]):
        out = li == last
        act = net["output_activation"] if out else net["hidden_activation"]
        for j, k in enumerate(keys[li + 1]):
            nodes.append(dict(key=k, kind="output" if out else "hidden", name=out_names[j] if out else f"h{k}",
                              activation=act, aggregation="sum", bias=float(layer["biases"][j]), response=1.0))
            for i, s in enumerate(keys[li]):
                conns.append((s, k, float(layer["weights"][i][j]), True))
    return _finish("mlp", nodes, conns, keys[-1], meta)


def describe(genome: Genome, prune: bool = False) -> dict[str, Any]:
    """Everything ``inspect`` shows, as plain data (what ``--json`` prints)."""
    doc = genome.doc
    g = graph_of(doc)
    counts = g.counts()
    shown = g.pruned() if prune else g
    fit = doc.get("fitness", {})
    return {
        "source": {"path": str(genome.path), "kind": genome.kind,
                   "run_dir": str(genome.run_dir) if genome.run_dir else None},
        "model": doc["model"], "algo": doc["algo"], "network": g.kind,
        "generation": doc.get("generation"), "genome_key": doc.get("genome_key"), "seed": doc.get("seed"),
        "config_file": doc.get("config", {}).get("file"),
        "episode_s": doc.get("episode_s"), "theta0_deg": doc.get("theta0_deg"),
        "param_overrides": doc.get("param_overrides", {}),
        "fitness": {"preset": fit.get("preset"), "total": fit.get("total"), "terms": fit.get("terms", {}),
                    "info": fit.get("info", {})},
        "inputs": list(doc["inputs"]["names"]), "outputs": list(doc["outputs"]["names"]),
        "counts": counts,
        "activations": _tally(n.activation for n in g.nodes if n.kind != "input"),
        "pruned": prune,
        "nodes": [asdict(n) for n in shown.nodes],
        "connections": [asdict(c) for c in shown.connections],
    }


def _tally(items: Any) -> dict[str, int]:
    out: dict[str, int] = {}
    for x in items:
        out[x] = out.get(x, 0) + 1
    return dict(sorted(out.items()))


def _width(header: str, cells: list[str], least: int) -> int:
    """A column's width: its longest cell or header, at least ``least`` characters."""
    return max([least, len(header)] + [len(c) for c in cells])


def _node_rows(nodes: list[dict[str, Any]]) -> list[str]:
    """The node table, its text columns as wide as their longest entry."""
    wn = _width("name", [n["name"] for n in nodes], 12)
    wa = _width("activation", [n["activation"] for n in nodes], 10)
    wg = _width("agg", [n["aggregation"] for n in nodes], 6)
    rows = [f"{'key':>5}  {'kind':<6}  {'name':<{wn}}  {'activation':<{wa}}  {'agg':<{wg}}  {'bias':>9}  "
            f"{'response':>8}  used"]
    for n in nodes:
        rows.append(f"{n['key']:>5}  {n['kind']:<6}  {n['name']:<{wn}}  {n['activation']:<{wa}}  "
                    f"{n['aggregation']:<{wg}}  {n['bias']:>9.4f}  {n['response']:>8.4f}  {'yes' if n['used'] else 'no'}")
    return rows


def _connection_rows(nodes: list[dict[str, Any]], connections: list[dict[str, Any]]) -> list[str]:
    """The connection table: from and to as ``name (key)``, as wide as the longest."""
    names = {n["key"]: n["name"] for n in nodes}
    ends = [(f"{names.get(cn['src'], '?')} ({cn['src']})", f"{names.get(cn['dst'], '?')} ({cn['dst']})")
            for cn in connections]
    ws = _width("from", [s for s, _ in ends], 16)
    wd = _width("to", [d for _, d in ends], 16)
    rows = [f"{'from':<{ws}}  {'to':<{wd}}  {'weight':>9}  enabled  used"]
    for (src, dst), cn in zip(ends, connections):
        rows.append(f"{src:<{ws}}  {dst:<{wd}}  {cn['weight']:>9.4f}  {'yes' if cn['enabled'] else 'no ':<7}  "
                    f"{'yes' if cn['used'] else 'no'}")
    return rows


def format_table(info: dict[str, Any]) -> str:
    """``describe`` output as the text ``inspect`` prints."""
    c = info["counts"]
    fit = info["fitness"]
    lines = [
        f"source      {info['source']['path']} ({info['source']['kind']})",
        f"model       {info['model']}   algorithm {info['algo']}   network {info['network']}",
        f"found       generation {info['generation']}, genome {info['genome_key']}, seed {info['seed']}",
        f"config      {info['config_file']}",
        f"episode     {info['episode_s']} s from {info['theta0_deg']} deg"
        + (f", params {info['param_overrides']}" if info["param_overrides"] else ""),
        f"fitness     {fit['total']!r} ({fit['preset']})",
    ]
    lines += [f"  term      {k} = {v:.6g}" for k, v in fit["terms"].items()]
    lines += [f"  info      {k} = {v:.6g}" if isinstance(v, (int, float)) else f"  info      {k} = {v}"
              for k, v in fit["info"].items()]
    if fit["preset"] in ("eq70", "eq71") and "pumps" in fit["info"]:
        lines.append("            (pumps: eq. 70/71's n, changes between control steps; the move from the "
                     "start posture is not in it)")
    lc = info.get("length_changes")
    if lc:
        reach = (f"{lc['to_target']:g} until {lc['target_deg']:g} deg" if lc["to_target"] == lc["to_target"]
                 else f"never {lc['target_deg']:g} deg")
        lines.append(f"length      {lc['in_episode']} changes in the replayed episode, {reach} (every move counted, "
                     f"the first from the start posture {'included' if lc['first_move'] else 'not needed'}: "
                     f"as the exact half-cycle map counts)")
    lines += [
        f"nodes       {c['nodes']}: {_n(c['inputs'], 'input')}, {c['hidden']} hidden ({c['unused_hidden']} unused), "
        f"{_n(c['outputs'], 'output')}; {_n(c['unused_inputs'], 'input')} reach no output",
        f"connections {c['connections']}: {c['enabled']} enabled, {c['disabled']} disabled, "
        f"{c['unused_connections']} enabled but unused",
        "activations " + ", ".join(f"{k} x{v}" for k, v in info["activations"].items()),
    ]
    lines += [""] + _node_rows(info["nodes"])
    lines += [""] + _connection_rows(info["nodes"], info["connections"])
    if info["pruned"]:
        lines.append(f"(pruned: {c['unused_hidden']} unused hidden nodes, disabled and unused connections not shown)")
    return "\n".join(lines) + "\n"
