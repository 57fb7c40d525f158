"""Atomic file writes and the run's checkpoints (``DIR/checkpoints/gen-NNNN.pkl``).

A checkpoint is a pickle of a plain dict (format tag, generation, the
algorithm's state, the stats rows so far, the best genome) written to a
temporary file, flushed, fsynced and renamed, so a kill at any moment leaves
either the old or the new file, never half of one. The last few are kept.
"""

from __future__ import annotations

import json
import os
import pickle
import re
from pathlib import Path
from typing import Any

from ..errors import UserError

FORMAT = "swingbullet-evolve-checkpoint-1"
KEEP = 3  # checkpoints kept in DIR/checkpoints (older ones are deleted)
_NAME = re.compile(r"gen-(\d{4,})\.pkl")


def write_atomic(path: str | Path, data: bytes | str) -> None:
    """Write ``data`` to ``path`` through a temporary file + fsync + rename."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    raw = data.encode() if isinstance(data, str) else data
    with open(tmp, "wb") as fh:
        fh.write(raw)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def write_json_atomic(path: str | Path, obj: Any) -> None:
    write_atomic(path, json.dumps(obj, indent=2, sort_keys=False, default=_json_default) + "\n")


def _json_default(obj: Any) -> Any:
    import numpy as np
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (set, tuple)):
        return list(obj)
    return str(obj)


def checkpoint_dir(out: Path) -> Path:
    return Path(out) / "checkpoints"


def save_checkpoint(out: Path, generation: int, payload: dict[str, Any]) -> Path:
    """Write the checkpoint of ``generation`` (the next generation to evaluate) and prune old ones."""
    d = checkpoint_dir(out)
    d.mkdir(parents=True, exist_ok=True)
    path = d / f"gen-{generation:04d}.pkl"
    write_atomic(path, pickle.dumps({"format": FORMAT, "generation": generation, **payload},
                                    protocol=pickle.HIGHEST_PROTOCOL))
    for old in list_checkpoints(out)[:-KEEP]:
        old.unlink(missing_ok=True)
    return path


def list_checkpoints(out: Path) -> list[Path]:
    d = checkpoint_dir(out)
    if not d.is_dir():
        return []
    found = [(int(m.group(1)), p) for p in d.iterdir() if (m := _NAME.fullmatch(p.name))]
    return [p for _, p in sorted(found)]


def load_checkpoint(path: Path) -> dict[str, Any]:
    """Read one checkpoint; a corrupt or foreign file raises UserError (nothing is deleted)."""
    try:
        with open(path, "rb") as fh:
            data = pickle.load(fh)
    except Exception as exc:  # truncated, garbage, or classes that no longer exist
        raise UserError(f"checkpoint {path} is corrupt ({type(exc).__name__}: {exc}); remove it to resume "
                        f"from the one before, or start a new run in another --out directory") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise UserError(f"{path} is not a swingbullet evolve checkpoint")
    return data


def latest_checkpoint(out: Path) -> dict[str, Any] | None:
    """The newest checkpoint in ``out`` (None when there is none)."""
    cps = list_checkpoints(out)
    return load_checkpoint(cps[-1]) if cps else None
