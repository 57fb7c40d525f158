"""The one check every file a user names goes through before it is read: exists, a regular file, not too big."""

from __future__ import annotations

from pathlib import Path

from .errors import UserError


def check_input_file(path: Path, what: str, fix: str, max_bytes: int | None = None, empty_ok: bool = True) -> None:
    """Refuse ``path`` when missing, a directory, not a regular file (a device, pipe or socket), empty (unless
    ``empty_ok``) or larger than ``max_bytes``; UserError with one line: "<what> <path> <reason>: <fix>"."""
    if not path.exists():
        raise UserError(f"{what} {path} not found: {fix}")
    if path.is_dir():
        raise UserError(f"{what} {path} is a directory, not a file: {fix}")
    if not path.is_file():
        raise UserError(f"{what} {path} is not a regular file (a device, pipe or socket): {fix}")
    size = path.stat().st_size
    if not empty_ok and size == 0:
        raise UserError(f"{what} {path} is empty: {fix}")
    if max_bytes is not None and size > max_bytes:
        raise UserError(f"{what} {path} is larger than {max_bytes >> 10} KiB: {fix}")


__all__ = ["check_input_file"]
