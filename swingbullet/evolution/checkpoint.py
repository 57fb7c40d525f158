"""The run's checkpoints (``DIR/checkpoints/gen-NNNN.pkl``), safe to load.

A checkpoint is a pickle of a :class:`~.documents.Checkpoint` dict (format
tag, generation, the algorithm's state, the stats rows so far, the best
genome) written atomically (temporary file, fsync, rename). Loading is safe:

1. the file's SHA-256 must be the one ``run.json`` recorded when it was
   written (a file dropped in from elsewhere, or edited, is refused unread);
2. it is unpickled with an allow-list of classes (neat-python's genes,
   genomes and species, numpy arrays, builtin containers): a crafted pickle
   cannot call anything else;
3. its algorithm, seed and configuration hash must be the run's.

The last few are kept.
"""

from __future__ import annotations

import builtins
import io
import logging
import pickle
import re
from pathlib import Path
from typing import Any

from ..errors import UserError
from ..rundir import write_atomic
from .documents import CHECKPOINT_FORMAT, MAX_CHECKPOINT_BYTES, Checkpoint, RunDocument, sha256

FORMAT = CHECKPOINT_FORMAT  # the format tag inside a checkpoint (inspection recognises checkpoints by it)

log = logging.getLogger(__name__)

KEEP = 3  # checkpoints kept in DIR/checkpoints (older ones are deleted)
_NAME = re.compile(r"gen-(\d{4,})\.pkl")
_SAFE_BUILTINS = {"set", "frozenset", "dict", "list", "tuple", "int", "float", "complex", "bytes", "bytearray",
                  "str", "bool", "slice", "range"}
_SAFE_NUMPY = {"_reconstruct", "ndarray", "dtype", "scalar", "_frombuffer"}


class _SafeUnpickler(pickle.Unpickler):
    """Unpickler that builds only data: builtin containers, numpy arrays and neat-python classes."""

    def find_class(self, module: str, name: str) -> Any:
        if module == "builtins" and name in _SAFE_BUILTINS:
            return getattr(builtins, name)
        if module == "collections" and name in ("OrderedDict", "defaultdict"):
            return super().find_class(module, name)
        if module == "copyreg" and name == "_reconstructor":
            return super().find_class(module, name)
        if module.split(".")[0] == "numpy" and name in _SAFE_NUMPY:
            return super().find_class(module, name)
        if module.split(".")[0] == "neat":
            obj = super().find_class(module, name)
            if isinstance(obj, type) and obj.__module__.split(".")[0] == "neat":
                return obj
        raise pickle.UnpicklingError(f"refusing to load {module}.{name}")


def safe_loads(data: bytes) -> Any:
    """Unpickle plain data only (see :class:`_SafeUnpickler`)."""
    return _SafeUnpickler(io.BytesIO(data)).load()


def checkpoint_dir(out: Path) -> Path:
    return Path(out) / "checkpoints"


def checkpoint_name(generation: int) -> str:
    return f"gen-{generation:04d}.pkl"


def save_checkpoint(out: Path, cp: Checkpoint) -> tuple[str, str]:
    """Write the checkpoint of ``cp.generation`` (the next generation to evaluate); returns (name, sha256)."""
    d = checkpoint_dir(out)
    d.mkdir(parents=True, exist_ok=True)
    name = checkpoint_name(cp.generation)
    raw = pickle.dumps(cp.to_dict(), protocol=pickle.HIGHEST_PROTOCOL)
    write_atomic(d / name, raw)
    return name, sha256(raw)


def prune(out: Path, run: RunDocument) -> None:
    """Keep the newest KEEP checkpoints (on disk and in ``run.checkpoints``); call after run.json is written."""
    for old in list_checkpoints(out)[:-KEEP]:
        old.unlink(missing_ok=True)
    keep = {p.name for p in list_checkpoints(out)}
    for name in list(run.checkpoints):
        if name not in keep:
            del run.checkpoints[name]


def list_checkpoints(out: Path) -> list[Path]:
    d = checkpoint_dir(out)
    if not d.is_dir():
        return []
    found = [(int(m.group(1)), p) for p in d.iterdir() if (m := _NAME.fullmatch(p.name))]
    return [p for _, p in sorted(found)]


def load_checkpoint(path: Path, run: RunDocument) -> Checkpoint:
    """Read one checkpoint of ``run``: hash, then safe unpickling, then fields and ownership checked."""
    try:
        size = path.stat().st_size
        if size > MAX_CHECKPOINT_BYTES:
            raise UserError(f"checkpoint {path} is {size >> 20} MiB, larger than any run writes")
        raw = path.read_bytes()
    except OSError as exc:
        raise UserError(f"cannot read checkpoint {path} ({exc.strerror or exc})") from None
    want = run.checkpoints.get(path.name)
    if want is None:
        raise UserError(f"checkpoint {path} is not recorded in run.json (not written by this run): remove it "
                        f"to resume from the one before")
    if sha256(raw) != want:
        raise UserError(f"checkpoint {path} does not match the hash run.json recorded for it (changed or "
                        f"replaced): remove it to resume from the one before")
    try:
        data = safe_loads(raw)
    except Exception as exc:  # noqa: BLE001 - truncated, garbage, or classes outside the allow-list
        raise UserError(f"checkpoint {path} cannot be loaded safely ({type(exc).__name__}: "
                        f"{' '.join(str(exc).split())})") from None
    cp = Checkpoint.from_dict(data, str(path))
    cp.check_belongs(run, str(path))
    return cp


def latest_checkpoint(out: Path, run: RunDocument) -> Checkpoint | None:
    """The newest checkpoint of ``run`` in ``out`` (None: resume from the start).

    A newest file that run.json does not list yet (killed between writing the
    checkpoint and recording its hash) is passed over for the one before.
    """
    for p in reversed(list_checkpoints(out)):
        if p.name not in run.checkpoints:
            log.info("checkpoint %s was written but not recorded in run.json (interrupted): using the one before",
                     p.name)
            continue
        return load_checkpoint(p, run)
    return None


__all__ = ["KEEP", "checkpoint_dir", "latest_checkpoint", "list_checkpoints", "load_checkpoint", "prune",
           "safe_loads", "save_checkpoint"]
