"""Typed documents of a run directory: ``run.json`` and the checkpoints.

Each is a dataclass with a versioned ``to_dict`` / ``from_dict``; ``from_dict``
validates every field (type, finiteness, sizes) and raises a one-line
:class:`UserError` naming the file, so nothing read from disk is trusted.

A checkpoint says which run it belongs to (algorithm, seed and the hash of the
run's configuration); ``run.json`` keeps the SHA-256 of every checkpoint it
accepted, and a checkpoint whose bytes do not match is never unpickled.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from ..errors import UserError
from .run_config import ALGOS, RunConfig, parse_run_config

RUN_FORMAT = "swingbullet-run-2"
CHECKPOINT_FORMAT = "swingbullet-evolve-checkpoint-2"
MAX_DOC_BYTES = 64 << 20  # run.json / best.json larger than this are refused before parsing
MAX_CHECKPOINT_BYTES = 512 << 20


def config_hash(rc: RunConfig) -> str:
    """SHA-256 of everything that decides a run except its length (``generations`` may change on resume)."""
    d = asdict(rc)
    for k in ("generations", "path", "text"):
        d.pop(k, None)
    if d.get("neat_representation") is None:  # a run from before NEAT had [Representation] keeps its hash
        d.pop("neat_representation", None)
    return hashlib.sha256(json.dumps(d, sort_keys=True, default=str).encode()).hexdigest()


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def read_json_doc(path: Path, what: str) -> dict[str, Any]:
    """A JSON object from ``path``, size-checked first; UserError with one line otherwise."""
    try:
        size = path.stat().st_size
        if size > MAX_DOC_BYTES:
            raise UserError(f"{path} is {size / 2**20:.0f} MiB, too large for a {what} "
                            f"(limit {MAX_DOC_BYTES >> 20} MiB)")
        data = json.loads(path.read_bytes().decode("utf-8"), parse_constant=_no_constant)
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise UserError(f"cannot read {path} as a {what} ({' '.join(str(exc).split())})") from None
    if not isinstance(data, dict):
        raise UserError(f"{path} is not a {what} (not a JSON object)")
    return data


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a number in strict JSON")


def _need(d: dict[str, Any], key: str, types: type | tuple[type, ...], where: str) -> Any:
    if key not in d:
        raise UserError(f"{where}: missing field {key!r}")
    v = d[key]
    if isinstance(v, bool) and bool not in (types if isinstance(types, tuple) else (types,)):
        raise UserError(f"{where}: field {key!r} has the wrong type (bool)")
    if not isinstance(v, types):
        raise UserError(f"{where}: field {key!r} has the wrong type ({type(v).__name__})")
    if isinstance(v, float) and not math.isfinite(v):
        raise UserError(f"{where}: field {key!r} is not finite")
    return v


@dataclass
class RunDocument:
    """``run.json``: how a run was started, enough to restart it from scratch, and its checkpoints' hashes."""
    seed: int
    algo: str
    model: str
    generations: int
    config_file: str
    config_text: str
    overrides: dict[str, Any]  # fitness, episode_s, network, param_overrides given; population (sb.evolve's)
    config_hash: str
    command: list[str] = field(default_factory=list)
    started: str = ""
    checkpoints: dict[str, str] = field(default_factory=dict)  # file name -> sha256
    resumed: list[dict[str, Any]] = field(default_factory=list)
    info: dict[str, Any] = field(default_factory=dict)  # versions, evaluator, params, io: for people, not read back

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        info = d.pop("info")
        return {"format": RUN_FORMAT, **d, **info}

    @classmethod
    def from_dict(cls, d: dict[str, Any], where: str) -> "RunDocument":
        if d.get("format") != RUN_FORMAT:
            raise UserError(f"{where} is not a swingbullet run document of this version "
                            f"(format {d.get('format')!r}, expected {RUN_FORMAT!r})")
        seed = _need(d, "seed", int, where)
        algo = _need(d, "algo", str, where)
        if algo not in ALGOS:
            raise UserError(f"{where}: unknown algo {algo!r}")
        gens = _need(d, "generations", int, where)
        if gens < 1:
            raise UserError(f"{where}: generations must be at least 1")
        ov = _need(d, "overrides", dict, where)
        unknown = set(ov) - {"fitness", "episode_s", "network", "param_overrides", "population"}
        if unknown:
            raise UserError(f"{where}: unknown override(s) {', '.join(sorted(unknown))}")
        pop = ov.get("population")  # sb.evolve's population= (config_text already holds it as pop_size)
        if pop is not None and (isinstance(pop, bool) or not isinstance(pop, int) or pop < 2):
            raise UserError(f"{where}: override 'population' must be a whole number of at least 2, got {pop!r}")
        cps = _need(d, "checkpoints", dict, where)
        for name, h in cps.items():
            if not (isinstance(name, str) and isinstance(h, str) and len(h) == 64):
                raise UserError(f"{where}: bad checkpoint hash entry {name!r}")
        resumed = d.get("resumed", [])
        if not isinstance(resumed, list):
            raise UserError(f"{where}: field 'resumed' must be a list")
        known = {f for f in cls.__dataclass_fields__} | {"format"}
        return cls(seed=seed, algo=algo, model=_need(d, "model", str, where), generations=gens,
                   config_file=_need(d, "config_file", str, where), config_text=_need(d, "config_text", str, where),
                   overrides=ov, config_hash=_need(d, "config_hash", str, where),
                   command=list(d.get("command", [])), started=str(d.get("started", "")), checkpoints=dict(cps),
                   resumed=resumed, info={k: v for k, v in d.items() if k not in known})

    def run_config(self, where: str) -> RunConfig:
        """The run's configuration, rebuilt from the config text and the overrides, checked against the hash."""
        ov = dict(self.overrides)
        rc = parse_run_config(self.config_text, self.config_file).with_overrides(
            fitness=ov.get("fitness"), episode_s=ov.get("episode_s"), network=ov.get("network"),
            param_overrides=ov.get("param_overrides"), generations=self.generations)
        if config_hash(rc) != self.config_hash or rc.algo != self.algo or rc.model != self.model:
            said = f"{where}: the configuration does not match its recorded hash (edited by hand?): start a new run"
            raise UserError(f"{said} in another --out directory", api=f"{said} with another out=")
        return rc


@dataclass
class Checkpoint:
    """The state at the start of ``generation``: everything the rest of the run depends on."""
    generation: int
    algo: str
    seed: int
    config_hash: str
    algo_state: dict[str, Any]
    rows: list[dict[str, Any]]
    timing: list[dict[str, Any]]
    best: dict[str, Any] | None
    evaluations: int

    def to_dict(self) -> dict[str, Any]:
        return {"format": CHECKPOINT_FORMAT, **{k: getattr(self, k) for k in self.__dataclass_fields__}}

    @classmethod
    def from_dict(cls, d: Any, where: str) -> "Checkpoint":
        if not isinstance(d, dict) or d.get("format") != CHECKPOINT_FORMAT:
            raise UserError(f"{where} is not a swingbullet evolve checkpoint of this version")
        gen = _need(d, "generation", int, where)
        ev = _need(d, "evaluations", int, where)
        if gen < 0 or ev < 0:
            raise UserError(f"{where}: negative generation or evaluation count")
        rows = _need(d, "rows", list, where)
        if len(rows) != gen or any(not isinstance(r, dict) or r.get("generation") != i for i, r in enumerate(rows)):
            raise UserError(f"{where}: its stats rows do not cover generations 0..{gen - 1}")
        best = d.get("best")
        if best is not None and not isinstance(best, dict):
            raise UserError(f"{where}: field 'best' has the wrong type")
        return cls(generation=gen, algo=_need(d, "algo", str, where), seed=_need(d, "seed", int, where),
                   config_hash=_need(d, "config_hash", str, where), algo_state=_need(d, "algo_state", dict, where),
                   rows=rows, timing=_need(d, "timing", list, where), best=best, evaluations=ev)

    def check_belongs(self, run: RunDocument, where: str) -> None:
        """UserError unless this checkpoint is one of ``run``'s (same algorithm, seed and configuration)."""
        diff = [name for name, mine, theirs in (("algorithm", self.algo, run.algo), ("seed", self.seed, run.seed),
                                                ("configuration", self.config_hash, run.config_hash))
                if mine != theirs]
        if diff:
            raise UserError(f"{where} belongs to another run (its {', '.join(diff)} differ from run.json): "
                            f"remove it, or resume the run it came from")


__all__ = ["CHECKPOINT_FORMAT", "RUN_FORMAT", "Checkpoint", "RunDocument", "config_hash", "read_json_doc",
           "sha256"]
