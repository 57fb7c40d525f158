"""Where a genome comes from: ``best.json``, a run directory, or (trusted) a pickle.

Every loader returns a :class:`Genome`: the best.json document (the format of
:mod:`swingbullet.evolution.genome_io`), where it came from, and the run
directory when there is one (for ``stats.csv``). Pickles run code when they are
loaded, so they are read only with ``trust_pickle=True``; otherwise the user is
told so and pointed to best.json.
"""

from __future__ import annotations

import json
import zipfile
import pickle
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import UserError
from ..evolution import checkpoint as ckpt
from ..evolution.best_doc import BEST_FORMAT, BestDocument, validate_best
from ..evolution.documents import MAX_CHECKPOINT_BYTES, MAX_DOC_BYTES
from ..evolution.genome_io import read_best

_PICKLE_SUFFIXES = (".pkl", ".pickle")
_NEAT_KEYS = ("kind", "input_keys", "output_keys", "nodes", "connections")
_MLP_KEYS = ("kind", "sizes", "hidden_activation", "output_activation", "layers")


@dataclass(frozen=True)
class Genome:
    """One genome and its context.

    Attributes:
        doc: the best.json document as plain data (:meth:`~swingbullet.evolution.best_doc.BestDocument.to_dict`).
        path: the file the genome was read from.
        kind: "best.json" | "run directory" | "checkpoint" | "pickle".
        run_dir: the run directory (holding stats.csv), or None.
    """
    doc: dict[str, Any]
    path: Path
    kind: str
    run_dir: Path | None
    policy: Any = None  # a trained SB3 model (kind "rl run"), None for genomes

    @property
    def label(self) -> str:
        """Short name for tables and legends: the run directory's name (a sweep's run: cell/seed-N), else the file's."""
        d = self.doc
        where = self.run_dir.name if self.run_dir is not None else self.path.stem
        if self.run_dir is not None and self.run_dir.parent.parent.name == "runs" and \
                (self.run_dir.parent.parent.parent / "sweep.json").is_file():
            where = f"{self.run_dir.parent.name}/{where}"  # the cell names the run; seed-N alone does not
        return f"{where} ({d['algo']} {d['model']})"

    @property
    def stats_csv(self) -> Path | None:
        if self.run_dir is None:
            return None
        p = self.run_dir / "stats.csv"
        return p if p.is_file() else None


_FIX = "give a best.json, a run directory or (with --trust-pickle) a checkpoint"
_API_TRUST = "swingbullet.inspection.source.load_genome(path, trust_pickle=True)"  # the API's way to a pickle
_API_FIX = f"give a best.json or a run directory (a checkpoint: {_API_TRUST})"


def _pickle_refused(path: Path) -> UserError:
    beside = path.parent / "best.json"
    hint = f"use {beside} instead" if beside.is_file() else "use the run's best.json instead"
    what = f"{path} is a pickle, and loading a pickle runs code from it:"
    return UserError(f"{what} pass --trust-pickle if you trust where it came from, or {hint}",
                     api=f"{what} load it with {_API_TRUST} if you trust where it came from, or {hint}")


def _is_pickle(path: Path) -> bool:
    if path.suffix.lower() in _PICKLE_SUFFIXES:
        return True
    try:
        with open(path, "rb") as fh:
            return fh.read(1) == b"\x80"  # pickle protocol 2+ opcode PROTO
    except OSError:
        return False


def check_input_file(path: Path, limit: int = MAX_DOC_BYTES) -> None:
    """Refuse, before reading it, a PATH that is not a regular file (a device, FIFO, socket) or is larger
    than ``limit`` bytes (best.json: :data:`~swingbullet.evolution.documents.MAX_DOC_BYTES`; a
    checkpoint or best.pkl: ``MAX_CHECKPOINT_BYTES``); UserError with one line."""
    if not path.is_file():
        what = f"{path} is not a regular file (a device, pipe or socket)"
        raise UserError(f"{what}: {_FIX}", api=f"{what}: {_API_FIX}")
    size = path.stat().st_size
    if size > limit:
        what = (f"{path} is {size / 2**20:.0f} MiB, larger than any genome file (limit {limit >> 20} MiB; a "
                f"best.json is a few KiB)")
        raise UserError(f"{what}: {_FIX}", api=f"{what}: {_API_FIX}")


def check_document(doc: dict[str, Any], path: Path) -> None:
    """Refuse a best.json whose network or io description is incomplete or inconsistent."""
    try:
        net = doc["network"]
        n_in = len(doc["inputs"].get("network_names", doc["inputs"]["names"]))
        n_out = len(doc["outputs"].get("network_names", doc["outputs"]["names"]))
        _ = doc["model"], doc["algo"], doc["inputs"]["centre"], doc["inputs"]["scale"]
        if net["kind"] == "mlp":
            missing = [k for k in _MLP_KEYS if k not in net]
            sizes = list(net["sizes"])
            ok = not missing and sizes[0] == n_in and sizes[-1] == n_out and len(net["layers"]) == len(sizes) - 1
        else:
            missing = [k for k in _NEAT_KEYS if k not in net]
            keys = {n["key"] for n in net["nodes"]} | set(net["input_keys"])
            ok = (not missing and len(net["input_keys"]) == n_in and len(net["output_keys"]) == n_out
                  and all(c["in"] in keys and c["out"] in keys for c in net["connections"])
                  and set(net["output_keys"]) <= keys)
    except (KeyError, TypeError, IndexError) as exc:
        raise UserError(f"{path} is corrupt: best.json field {exc} is missing or malformed") from None
    if not ok:
        raise UserError(f"{path} is corrupt: its network does not match its {n_in} inputs and {n_out} outputs "
                        f"(or a connection names a node that does not exist)")


def _from_best_json(path: Path, kind: str, run_dir: Path | None) -> Genome:
    check_input_file(path)
    try:
        text = path.read_text()
        head = json.loads(text)
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise UserError(f"{path} is not readable JSON ({type(exc).__name__}: {exc}); a run's best.json or "
                        f"run directory is expected") from None
    if isinstance(head, dict) and head.get("format_version") and head.get("network_type"):
        raise UserError(f"{path} is an exported network (swingbullet export); inspect, replay and compare "
                        f"need the run's best.json")
    if not isinstance(head, dict) or head.get("format") != BEST_FORMAT:
        raise UserError(f"{path} is not a swingbullet best.json (format {BEST_FORMAT!r} expected)")
    doc = read_best(path).to_dict()
    check_document(doc, path)
    return Genome(doc, path, kind, run_dir)


def _from_pickle(path: Path) -> Genome:
    check_input_file(path, MAX_CHECKPOINT_BYTES)
    try:
        with open(path, "rb") as fh:
            data = pickle.load(fh)
    except Exception as exc:  # truncated, garbage, or classes that no longer exist
        raise UserError(f"{path} is a corrupt pickle ({type(exc).__name__}: {exc})") from None
    if isinstance(data, dict) and data.get("format") == ckpt.FORMAT:
        best = data.get("best")
        if not best:
            raise UserError(f"checkpoint {path} holds no best genome yet")
        doc = BestDocument.from_checkpoint(best["doc"], str(path)).to_dict()
        check_document(doc, path)
        run_dir = path.parent.parent if path.parent.name == "checkpoints" else None
        return Genome(doc, path, "checkpoint", run_dir)
    # best.pkl: the genome itself (NEAT) or {weights, mlp} (GA); the rest comes from best.json beside it
    genome_like = (isinstance(data, dict) and "weights" in data and "mlp" in data) or (
        hasattr(data, "nodes") and hasattr(data, "connections"))
    if not genome_like:
        raise UserError(f"{path} is a pickle of {type(data).__name__}, not a swingbullet genome or checkpoint: "
                        f"give the run's best.json or a checkpoint")
    beside = path.parent / "best.json"
    if not beside.is_file():
        raise UserError(f"{path} holds a bare genome; its model, inputs and outputs are in the run's best.json, "
                        f"which is not beside it")
    g = _from_best_json(beside, "pickle", path.parent)
    doc = dict(g.doc)
    if isinstance(data, dict) and "weights" in data and "mlp" in data:
        from ..evolution.genome_io import mlp_network_dict
        from ..evolution.network import MLPSpec
        m = data["mlp"]
        doc["network"] = mlp_network_dict(MLPSpec(tuple(m["sizes"]), m["hidden_activation"],
                                                  m["output_activation"]), data["weights"])
    else:
        doc["network"] = _neat_network_from_genome(data, doc)
    validate_best(doc, str(path))
    check_document(doc, path)
    return Genome(doc, path, "pickle", path.parent)


def _neat_network_from_genome(genome: Any, doc: dict[str, Any]) -> dict[str, Any]:
    net = doc["network"]
    return {"kind": net["kind"], "input_keys": list(net["input_keys"]), "output_keys": list(net["output_keys"]),
            "nodes": [{"key": k, "activation": n.activation, "aggregation": n.aggregation, "bias": n.bias,
                       "response": n.response} for k, n in sorted(genome.nodes.items())],
            "connections": [{"in": k[0], "out": k[1], "weight": c.weight, "enabled": bool(c.enabled)}
                            for k, c in sorted(genome.connections.items())]}


def rl_run_head(path: Path) -> dict[str, Any] | None:
    """The run.json of an RL run directory or of the run holding a best.zip / last.zip ``path``, else None
    (read without the rl extra: commands that refuse RL runs say so before asking for it)."""
    run_dir = path if path.is_dir() else path.parent
    if not (run_dir / "run.json").is_file() or (path.is_file() and path.suffix != ".zip"):
        return None
    try:
        head = json.loads((run_dir / "run.json").read_text())
    except (OSError, ValueError):
        return None
    return head if isinstance(head, dict) and head.get("kind") == "rl" else None


def _rl_source(path: Path) -> Genome | None:
    """An RL run directory (its best policy) or its best.zip / last.zip, else None.

    The policy's weights are read without unpickling (swingbullet.rl.rundir).
    """
    run_dir, which = (path, "best") if path.is_dir() else (path.parent, path.stem)
    if rl_run_head(path) is None:
        return None
    from ..rl import require
    require()
    from ..rl.policy import rl_document
    doc, model = rl_document(run_dir, which)
    return Genome(doc, run_dir / f"{which}.zip", "rl run", run_dir, policy=model)


def load_genome(path: str | Path, trust_pickle: bool = False) -> Genome:
    """Load a genome from a best.json, a run directory, a checkpoint or best.pkl (pickles need trust).

    Raises UserError (one line) for a missing, corrupt or foreign file.
    """
    path = Path(path)
    rl = _rl_source(path)
    if rl is not None:
        return rl
    if path.is_dir():
        best = path / "best.json"
        if best.is_file():
            return _from_best_json(best, "run directory", path)
        cps = ckpt.list_checkpoints(path)
        if cps and trust_pickle:
            return _from_pickle(cps[-1])
        extra = " (it has checkpoints: add --trust-pickle to read the newest)" if cps else ""
        api_extra = f" (it has checkpoints: {_API_TRUST} reads the newest)" if cps else ""
        sweep = path if (path / "sweep.json").is_file() else path.parent if path.name == "runs" and (
            path.parent / "sweep.json").is_file() else None
        if sweep is not None:
            cells = sorted(d.name for d in (sweep / "runs").iterdir() if d.is_dir()) if (sweep / "runs").is_dir() else []
            example = f"{sweep / 'runs' / (cells[0] if cells else '<cell>') / 'seed-1'}"
            extra = api_extra = f" (it is a sweep: give one of its runs, {sweep / 'runs'}/<cell>/seed-N, e.g. {example})"
        what = f"{path} is a directory without best.json: give a run directory of `swingbullet evolve`"
        raise UserError(what + extra, api=what + api_extra)
    if not path.exists():
        raise UserError(f"{path} not found: {_FIX}", api=f"{path} not found: {_API_FIX}")
    check_input_file(path, MAX_CHECKPOINT_BYTES)  # before the first byte is read: /dev/zero, a FIFO
    if _is_pickle(path):
        if not trust_pickle:
            raise _pickle_refused(path)
        return _from_pickle(path)
    if path.suffix == ".zip" and zipfile.is_zipfile(path):
        raise UserError(f"{path} is a zip, not a best.json: give an RL run directory, or its best.zip / last.zip "
                        f"inside the run directory (a policy needs its run's run.json)")
    run_dir = path.parent if (path.parent / "stats.csv").is_file() else None
    return _from_best_json(path, "best.json", run_dir)
