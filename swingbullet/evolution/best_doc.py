"""The best-genome document (``best.json``): :class:`BestDocument`, and its validation.

:class:`BestDocument` is the typed document with a versioned ``to_dict`` /
``from_dict`` (the ``format`` tag :data:`BEST_FORMAT`; the fields are listed in
:mod:`.genome_io`). A best.json comes from disk, so it is not trusted:
``from_dict`` runs :func:`validate_best`, which refuses a wrong type, a NaN or
infinite number, an unknown algorithm, model or network kind, a cycle in a
feedforward network, or a network too
large to be one swingbullet evolved (:data:`MAX_NODES`, :data:`MAX_CONNECTIONS`,
:data:`MAX_WEIGHTS`), with one line naming the file and the field, before
anything is built from it. ``params`` goes through the parameter loader of the command line
(:func:`swingbullet.params.load_params`). A NEAT document's ``config.text`` must parse as INI and hold
the NEAT sections.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

from ..errors import UserError
from ..riders import rider_names
from .network import ACTIVATIONS

BEST_FORMAT = "swingbullet-best-1"  # the version tag of best.json; a file of another format is refused
ALGOS = ("neat", "ga")
NEAT_KINDS = ("feedforward", "recurrent")
MAX_NODES = 10_000  # hidden + output nodes of one NEAT genome
MAX_CONNECTIONS = 200_000
MAX_WEIGHTS = 10_000_000  # weights + biases of one MLP
MAX_LAYERS = 64  # layer sizes of one MLP, input and output included
MAX_IO = 1_000  # observation / action names
MAX_TEXT = 1 << 20  # characters of the config text


@dataclass
class BestDocument:
    """``best.json``: a run's best genome with enough context to rebuild, replay and export it without the pickle.

    ``fitness``, ``inputs``, ``outputs``, ``network`` and ``config`` are JSON objects whose
    shape depends on the algorithm and representation (see :mod:`.genome_io`); each is
    validated field by field by :func:`validate_best`. ``generation``, ``genome_key``,
    ``seed`` and ``episode_s`` may be absent (None) in documents not written by evolve.
    """
    algo: str
    model: str
    fitness: dict[str, Any]
    inputs: dict[str, Any]
    outputs: dict[str, Any]
    network: dict[str, Any]
    generation: int | None = None
    genome_key: int | None = None
    seed: int | None = None
    episode_s: float | None = None  # s
    theta0_deg: float | None = None  # deg (None: the rider's sim.theta0_deg)
    param_overrides: dict[str, Any] = field(default_factory=dict)
    params: dict[str, Any] = field(default_factory=dict)  # every world parameter, for people
    config: dict[str, Any] = field(default_factory=dict)  # file and text of the run's INI (NEAT: needed)
    extra: dict[str, Any] = field(default_factory=dict)  # fields of other writers, kept as they are

    # the order fields are written in (the order evolve always wrote them)
    _ORDER = ("algo", "model", "generation", "genome_key", "seed", "fitness", "episode_s", "theta0_deg",
              "param_overrides", "params", "inputs", "outputs", "network", "config")
    _OMIT_NONE = ("generation", "genome_key", "seed", "episode_s")

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of best.json, ``format`` first."""
        d: dict[str, Any] = {"format": BEST_FORMAT}
        for name in self._ORDER:
            value = getattr(self, name)
            if value is None and name in self._OMIT_NONE:
                continue
            d[name] = value
        return {**d, **self.extra}

    @classmethod
    def from_dict(cls, d: Any, where: str) -> "BestDocument":
        """The document ``d`` read from ``where``, validated; UserError with one line otherwise."""
        fmt = d.get("format") if isinstance(d, dict) else None
        if fmt != BEST_FORMAT:
            raise UserError(f"{where} is not a swingbullet best.json of this version "
                            f"(format {fmt!r}, expected {BEST_FORMAT!r})")
        validate_best(d, where)
        names = {fd.name for fd in fields(cls)} - {"extra"}
        return cls(**{k: v for k, v in d.items() if k in names},
                   extra={k: v for k, v in d.items() if k not in names and k != "format"})

    @classmethod
    def from_checkpoint(cls, d: Any, where: str) -> "BestDocument":
        """The best genome kept in a checkpoint (``best["doc"]``; the checkpoint's format tag covers it)."""
        return cls.from_dict({**(d if isinstance(d, dict) else {}), "format": BEST_FORMAT}, where)


def _check_params(c: "_Check", model: str, params: dict[str, Any]) -> None:
    """``params`` ({section: {name: value}}) through the command line's loader (swingbullet.params.load_params):
    a known section and name, the right type and range for every value, the rider's cross-field rules."""
    from ..params import load_params
    from ..riders import get_rider
    flat: dict[str, Any] = {}
    for section, table in params.items():
        if section not in get_rider(model).sections:
            raise c.fail(f"params.{section}", f"is not a section of the {model} model (sections: "
                                              f"{', '.join(get_rider(model).sections)})")
        for key, value in c.obj(table, f"params.{section}").items():
            flat[f"{section}.{key}"] = value
    try:
        load_params(model, overrides=flat)
    except UserError as exc:
        raise c.fail("params", f"is not a valid parameter set of the {model} model ({exc}); regenerate the file "
                               f"with `swingbullet evolve`") from None


class _Check:
    def __init__(self, where: str) -> None:
        self.where = where

    def fail(self, field: str, what: str) -> UserError:
        return UserError(f"{self.where} is not a valid best.json: {field} {what}")

    def obj(self, d: Any, field: str) -> dict[str, Any]:
        if not isinstance(d, dict):
            raise self.fail(field, "must be an object")
        return d

    def get(self, d: dict[str, Any], key: str, field: str) -> Any:
        if key not in d:
            raise self.fail(f"{field}.{key}" if field else key, "is missing")
        return d[key]

    def num(self, v: Any, field: str) -> float:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.fail(field, f"must be a number, not {type(v).__name__}")
        if not math.isfinite(v):
            raise self.fail(field, "must be finite")
        return float(v)

    def int_(self, v: Any, field: str, lo: int | None = None, hi: int | None = None) -> int:
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.fail(field, f"must be a whole number, not {type(v).__name__}")
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            raise self.fail(field, f"must be in [{lo}, {hi}], got {v}")
        return v

    def str_(self, v: Any, field: str, choices: tuple[str, ...] | None = None, limit: int = 1000) -> str:
        if not isinstance(v, str):
            raise self.fail(field, f"must be text, not {type(v).__name__}")
        if len(v) > limit:
            raise self.fail(field, f"is longer than {limit} characters")
        if choices is not None and v not in choices:
            raise self.fail(field, f"must be one of {', '.join(choices)}, got {v!r}")
        return v

    def list_(self, v: Any, field: str, limit: int) -> list[Any]:
        if not isinstance(v, list):
            raise self.fail(field, "must be a list")
        if len(v) > limit:
            raise self.fail(field, f"has {len(v)} entries, more than {limit}")
        return v

    def numbers(self, v: Any, field: str, n: int | None = None, limit: int = MAX_WEIGHTS) -> list[float]:
        items = self.list_(v, field, limit)
        if n is not None and len(items) != n:
            raise self.fail(field, f"must have {n} entries, has {len(items)}")
        return [self.num(x, f"{field}[{i}]") for i, x in enumerate(items)]


def validate_best(doc: Any, where: str) -> dict[str, Any]:
    """Return ``doc`` if it is a well-formed best.json; UserError naming the bad field otherwise."""
    c = _Check(where)
    doc = c.obj(doc, "the document")
    algo = c.str_(c.get(doc, "algo", ""), "algo", ALGOS)
    c.str_(c.get(doc, "model", ""), "model", rider_names())
    for key in ("generation", "genome_key", "seed"):
        if key in doc:
            c.int_(doc[key], key, lo=0 if key == "generation" else None)
    if "episode_s" in doc:
        c.num(doc["episode_s"], "episode_s")
    if doc.get("theta0_deg") is not None:
        c.num(doc["theta0_deg"], "theta0_deg")
    fit = c.obj(c.get(doc, "fitness", ""), "fitness")
    if "total" in fit:
        c.num(fit["total"], "fitness.total")
    for group in ("terms", "info", "weights"):
        for k, v in c.obj(fit.get(group, {}), f"fitness.{group}").items():
            c.num(v, f"fitness.{group}.{k}")
    po = c.obj(doc.get("param_overrides", {}), "param_overrides")
    for k, v in po.items():
        c.str_(v if isinstance(v, str) else str(v), f"param_overrides.{k}")
    _check_params(c, doc["model"], c.obj(doc.get("params", {}), "params"))
    inputs = c.obj(c.get(doc, "inputs", ""), "inputs")
    names = c.list_(c.get(inputs, "names", "inputs"), "inputs.names", MAX_IO)
    for i, nm in enumerate(names):
        c.str_(nm, f"inputs.names[{i}]")
    c.numbers(c.get(inputs, "centre", "inputs"), "inputs.centre", len(names))
    c.numbers(c.get(inputs, "scale", "inputs"), "inputs.scale", len(names))
    outputs = c.obj(c.get(doc, "outputs", ""), "outputs")
    out_names = c.list_(c.get(outputs, "names", "outputs"), "outputs.names", MAX_IO)
    for i, nm in enumerate(out_names):
        c.str_(nm, f"outputs.names[{i}]")
    n_in, n_out = _check_representation(c, inputs, outputs, len(names), len(out_names))
    net = c.obj(c.get(doc, "network", ""), "network")
    if algo == "ga":
        _check_mlp(c, net, n_in, n_out)
    else:
        _check_neat(c, net, n_in, n_out)
        cfg = c.obj(c.get(doc, "config", ""), "config")
        _check_config_text(c, c.str_(c.get(cfg, "text", "config"), "config.text", limit=MAX_TEXT))
    return doc


def _check_config_text(c: _Check, text: str) -> None:
    """The run's INI text (a NEAT best.json rebuilds its network from it): parseable, with the NEAT sections."""
    import configparser
    from .neat_run import NEAT_SECTIONS
    parser = configparser.ConfigParser(interpolation=None)
    try:
        parser.read_string(text)
    except configparser.Error as exc:
        first = " ".join(str(exc).split())[:200]
        raise c.fail("config.text", f"is not INI text of a NEAT run ({first}); "
                                    "use the best.json evolve wrote, or put the run's config file back in it")
    missing = [s for s in NEAT_SECTIONS if not parser.has_section(s)]
    if missing:
        raise c.fail("config.text", f"lacks the section(s) {', '.join('[' + s + ']' for s in missing)} "
                                    "a NEAT network is rebuilt from; use the best.json evolve wrote")


def _check_representation(c: _Check, inputs: dict[str, Any], outputs: dict[str, Any], n_obs: int,
                          n_act: int) -> tuple[int, int]:
    """The GA representation fields (evolution/representation.py); returns the network's input / output counts."""
    from .representation import INPUTS, PHASE_INPUT_NAMES, RISING_INPUT_NAMES, SEED_INPUT_NAMES, SEED_SCALES
    enc = c.str_(inputs.get("encoding", "full"), "inputs.encoding", INPUTS)
    dec = c.str_(outputs.get("decoding", "continuous"), "outputs.decoding",
                 ("continuous", "binary_sign", "binary_argmax"))
    n_in, n_out = n_obs, n_act
    if enc == "seed":
        c.str_(c.get(inputs, "seed_scale", "inputs"), "inputs.seed_scale", SEED_SCALES)
        if not c.num(c.get(inputs, "control_dt", "inputs"), "inputs.control_dt") > 0:
            raise c.fail("inputs.control_dt", "must be positive")
        n_in = len(SEED_INPUT_NAMES)
    elif enc == "rising":
        n_in = len(RISING_INPUT_NAMES)
    elif enc == "phase":
        n_in = len(PHASE_INPUT_NAMES)
    if dec != "continuous":
        postures = c.obj(c.get(outputs, "postures", "outputs"), "outputs.postures")
        acts = c.list_(c.get(postures, "actions", "outputs.postures"), "outputs.postures.actions", 2)
        if len(acts) != 2:
            raise c.fail("outputs.postures.actions", "must hold two posture actions")
        for i, a in enumerate(acts):
            c.numbers(a, f"outputs.postures.actions[{i}]", n_act)
        n_out = 1 if dec == "binary_sign" else 2
    for block, field_, n in ((inputs, "inputs", n_in), (outputs, "outputs", n_out)):
        if "network_names" in block:
            nn = c.list_(block["network_names"], f"{field_}.network_names", MAX_IO)
            if len(nn) != n:
                raise c.fail(f"{field_}.network_names", f"must name the network's {n} {field_}, has {len(nn)}")
    return n_in, n_out


def _check_mlp(c: _Check, net: dict[str, Any], n_in: int, n_out: int) -> None:
    c.str_(c.get(net, "kind", "network"), "network.kind", ("mlp",))
    sizes = [c.int_(s, f"network.sizes[{i}]", 1, MAX_NODES)
             for i, s in enumerate(c.list_(c.get(net, "sizes", "network"), "network.sizes", MAX_LAYERS))]
    if len(sizes) < 2 or sizes[0] != n_in or sizes[-1] != n_out:
        raise c.fail("network.sizes", f"must run from the {n_in} inputs to the {n_out} outputs, got {sizes}")
    if sum(a * b + b for a, b in zip(sizes, sizes[1:])) > MAX_WEIGHTS:
        raise c.fail("network.sizes", f"give more than {MAX_WEIGHTS} weights")
    for key in ("hidden_activation", "output_activation"):
        c.str_(c.get(net, key, "network"), f"network.{key}", tuple(ACTIVATIONS))
    layers = c.list_(c.get(net, "layers", "network"), "network.layers", len(sizes) - 1)
    if len(layers) != len(sizes) - 1:
        raise c.fail("network.layers", f"must have {len(sizes) - 1} layers, has {len(layers)}")
    for i, (layer, a, b) in enumerate(zip(layers, sizes, sizes[1:])):
        layer = c.obj(layer, f"network.layers[{i}]")
        rows = c.list_(c.get(layer, "weights", f"network.layers[{i}]"), f"network.layers[{i}].weights", a)
        if len(rows) != a:
            raise c.fail(f"network.layers[{i}].weights", f"must have {a} rows, has {len(rows)}")
        for j, row in enumerate(rows):
            c.numbers(row, f"network.layers[{i}].weights[{j}]", b)
        c.numbers(c.get(layer, "biases", f"network.layers[{i}]"), f"network.layers[{i}].biases", b)


def _check_neat(c: _Check, net: dict[str, Any], n_in: int, n_out: int) -> None:
    kind = c.str_(c.get(net, "kind", "network"), "network.kind", NEAT_KINDS)
    ins = [c.int_(k, f"network.input_keys[{i}]")
           for i, k in enumerate(c.list_(c.get(net, "input_keys", "network"), "network.input_keys", MAX_IO))]
    outs = [c.int_(k, f"network.output_keys[{i}]")
            for i, k in enumerate(c.list_(c.get(net, "output_keys", "network"), "network.output_keys", MAX_IO))]
    if len(ins) != n_in or len(outs) != n_out:
        raise c.fail("network", f"must have {n_in} input and {n_out} output keys, has {len(ins)} and {len(outs)}")
    nodes = c.list_(c.get(net, "nodes", "network"), "network.nodes", MAX_NODES)
    keys = set(ins)
    for i, n in enumerate(nodes):
        f = f"network.nodes[{i}]"
        n = c.obj(n, f)
        keys.add(c.int_(c.get(n, "key", f), f"{f}.key"))
        c.str_(c.get(n, "activation", f), f"{f}.activation", limit=64)
        c.str_(c.get(n, "aggregation", f), f"{f}.aggregation", limit=64)
        c.num(c.get(n, "bias", f), f"{f}.bias")
        c.num(c.get(n, "response", f), f"{f}.response")
    if not set(outs) <= keys:
        raise c.fail("network.nodes", "lack an output node")
    conns = c.list_(c.get(net, "connections", "network"), "network.connections", MAX_CONNECTIONS)
    for i, cn in enumerate(conns):
        f = f"network.connections[{i}]"
        cn = c.obj(cn, f)
        for end in ("in", "out"):
            if c.int_(c.get(cn, end, f), f"{f}.{end}") not in keys:
                raise c.fail(f"{f}.{end}", "names a node that does not exist")
        c.num(c.get(cn, "weight", f), f"{f}.weight")
        if not isinstance(c.get(cn, "enabled", f), bool):
            raise c.fail(f"{f}.enabled", "must be true or false")
    if kind == "feedforward":
        cycle = _cycle([(cn["in"], cn["out"]) for cn in conns if cn["enabled"]])
        if cycle:
            raise c.fail("network.connections", f"hold a cycle ({' -> '.join(map(str, cycle))}) in a feedforward "
                                                "network (its nodes would be dropped silently): use the best.json "
                                                "evolve wrote, or kind recurrent for a network with loops")


def _cycle(edges: list[tuple[int, int]]) -> list[int]:
    """One directed cycle of ``edges`` as node keys, first key repeated at the end; [] when there is none."""
    succ: dict[int, list[int]] = {}
    for a, b in edges:
        succ.setdefault(a, []).append(b)
    state: dict[int, int] = {}  # 1: on the current path, 2: done
    for root in succ:
        if state.get(root):
            continue
        path, stack = [root], [iter(succ.get(root, ()))]
        state[root] = 1
        while stack:
            nxt = next(stack[-1], None)
            if nxt is None:
                state[path.pop()] = 2
                stack.pop()
            elif state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            elif not state.get(nxt):
                state[nxt] = 1
                path.append(nxt)
                stack.append(iter(succ.get(nxt, ())))
    return []


__all__ = ["BEST_FORMAT", "BestDocument", "MAX_CONNECTIONS", "MAX_NODES", "MAX_WEIGHTS", "validate_best"]
