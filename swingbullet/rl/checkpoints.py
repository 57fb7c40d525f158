"""Integrity of an RL run's checkpoints: every file is checked against the SHA-256 the run recorded.

A checkpoint ``checkpoints/step_N`` is three files: ``step_N.zip`` (the SB3 model),
``step_N.buffer.pkl`` (off-policy algorithms' replay buffer) and ``step_N.json`` (the
loop's state, written last, holding the SHA-256 of the other two). ``run.json``
records the SHA-256 of each kept ``step_N.json``. SB3 model zips and replay buffers
are pickles, and unpickling runs code, so ``--resume`` loads nothing whose hash
differs from the one recorded when the run wrote it: a changed, damaged or foreign
file is refused in one line naming it, before anything is unpickled (as ``evolve``
does with its checkpoints). The run directory itself (``run.json``) is trusted.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

from ..errors import UserError


def sha256(path: Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def payload_files(d: Path, stem: str, off_policy: bool) -> list[Path]:
    """The files a checkpoint's state file vouches for."""
    return [d / f"{stem}.zip"] + ([d / f"{stem}.buffer.pkl"] if off_policy else [])


def verified_state(d: Path, stem: str, recorded: dict[str, str], off_policy: bool,
                   earlier: str | None) -> dict[str, Any]:
    """The checkpoint's state, after checking its files' hashes; UserError naming the first bad file."""
    def refuse(path: Path, what: str) -> UserError:
        fix = (f"remove {d.name}/{stem}.* to resume from the checkpoint before it ({earlier})" if earlier
               else "start a new run with another --out")
        return UserError(f"{path} {what}: {fix}")

    state_path = d / f"{stem}.json"
    want = recorded.get(state_path.name)
    if want is None:
        raise refuse(state_path, "is not a checkpoint run.json recorded (no SHA-256 for it; written by another "
                                 "run or an older swingbullet)")
    if sha256(state_path) != want:
        raise refuse(state_path, "differs from what the run wrote (its SHA-256 is not the one run.json recorded)")
    state = json.loads(state_path.read_text())
    hashes = state.get("files", {})
    for path in payload_files(d, stem, off_policy):
        if not path.is_file():
            raise refuse(path, "is missing")
        if sha256(path) != hashes.get(path.name):
            raise refuse(path, "is damaged or was changed after the run wrote it (its SHA-256 differs from the "
                               "one recorded)")
    return state


__all__ = ["payload_files", "sha256", "verified_state"]
