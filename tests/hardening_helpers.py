"""Helpers of the hardening tests: directory snapshots, one-line failure checks, subprocess runs."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from swingbullet.cli import main

ROOT = Path(__file__).resolve().parents[1]


def snapshot(path: Path) -> dict[str, bytes] | None:
    """Every file (hidden ones too) and directory under ``path`` with its bytes; None when absent."""
    if not path.exists():
        return None
    if path.is_file():
        return {"": path.read_bytes()}
    out: dict[str, bytes] = {}
    for p in sorted(path.rglob("*")):
        rel = str(p.relative_to(path))
        out[rel] = p.read_bytes() if p.is_file() else b"<dir>"
    return out


def temporaries(path: Path) -> list[str]:
    """Leftover temporary files under ``path``."""
    if not path.exists():
        return []
    return [str(p) for p in path.rglob("*") if ".tmp" in p.name]


def one_line_failure(capsys, argv: list[str], code: int = 2, match: str = "") -> str:
    """Run the CLI in-process; assert exit ``code`` and exactly one stderr line, no traceback; return it."""
    rc = main(argv)
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert rc == code, (rc, err)
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert lines[0].startswith("swingbullet: error: "), lines[0]
    assert match in lines[0], lines[0]
    return lines[0]


def run_cli(args: list[str], env: dict[str, str] | None = None, timeout: float = 300,
            cwd: Path | None = None) -> subprocess.CompletedProcess:
    """``python -m swingbullet ARGS`` in a subprocess (stderr is a pipe, not a terminal)."""
    e = dict(os.environ)
    e["PYTHONPATH"] = str(ROOT) + os.pathsep + e.get("PYTHONPATH", "")
    e.update(env or {})
    return subprocess.run([sys.executable, "-m", "swingbullet", *args], capture_output=True, text=True,
                          env=e, timeout=timeout, cwd=cwd)


def run_python(code: str, timeout: float = 300) -> subprocess.CompletedProcess:
    """``python -c CODE`` with this checkout importable (for fault injection before calling the CLI)."""
    e = dict(os.environ)
    e["PYTHONPATH"] = str(ROOT) + os.pathsep + str(ROOT / "tests") + os.pathsep + e.get("PYTHONPATH", "")
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=e, timeout=timeout)
