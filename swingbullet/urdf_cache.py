"""URDF files on disk for built models: the shipped file when it matches, else a cached build.

PyBullet loads URDF from a file. The default parameters' files are shipped in
``urdf/`` (``swingbullet urdf`` writes them); any other parameters get a file
named by the hash of its text in the cache directory (``$SWINGBULLET_CACHE``,
default the system temporary directory), written atomically so parallel
workers can share it.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

from .resources import data_dir

_DIGEST_CHARS = 16  # hex characters of the text's SHA-1 in a cached file's name


def shipped_dir() -> Path:
    """The shipped default-parameter URDFs (``urdf/``, package data of an installed wheel)."""
    return data_dir("urdf")


def cache_dir() -> Path:
    return Path(os.environ.get("SWINGBULLET_CACHE", Path(tempfile.gettempdir()) / "swingbullet-urdf"))


def urdf_file(text: str, name: str) -> Path:
    """A file holding URDF ``text``: a shipped one with the same text, else ``<cache>/<name>-<hash>.urdf``."""
    shipped = shipped_dir()
    if shipped.is_dir():
        for f in sorted(shipped.glob("*.urdf")):
            if f.read_text() == text:
                return f
    digest = hashlib.sha1(text.encode()).hexdigest()[:_DIGEST_CHARS]
    cache = cache_dir()
    cache.mkdir(parents=True, exist_ok=True)
    path = cache / f"{name}-{digest}.urdf"
    if not path.exists():
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)
    return path
