"""A built wheel works on its own, outside the checkout: its configs and URDFs are package data.

The wheel is built from this tree, unpacked into a fresh directory, and run with that directory
first on the path from a working directory outside the repository, so nothing of the checkout
(``neat_configs/``, ``urdf/``, the editable install) can stand in for what the wheel carries.
"""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """The wheel built from this tree, installed (without dependencies) into a directory of its own."""
    base = tmp_path_factory.mktemp("wheel")
    dist = base / "dist"
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "-v", "--no-deps", "-w", str(dist), str(ROOT)],
                           check=True, capture_output=True, text=True)
    # setuptools warns of data directories it would leave out of a later release ("package would be ignored")
    assert "would be ignored" not in build.stdout + build.stderr
    (wheel,) = dist.glob("swingbullet-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "swingbullet/data/neat_configs/neat_pendulum.ini" in names
    assert "swingbullet/data/urdf/standing_chain2.urdf" in names
    site = base / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target", str(site),
                    str(wheel)], check=True, capture_output=True)
    return site


def _run(site: Path, cwd: Path, *argv: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(site))
    return subprocess.run([sys.executable, "-m", "swingbullet", *argv], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600)


def test_installed_wheel_runs_from_elsewhere(installed, tmp_path):
    probe = subprocess.run([sys.executable, "-c", "import swingbullet; print(swingbullet.__file__)"],
                           cwd=tmp_path, env=dict(os.environ, PYTHONPATH=str(installed)),
                           capture_output=True, text=True, check=True)
    assert Path(probe.stdout.strip()).is_relative_to(installed), "the wheel's package is the one imported"
    probe = subprocess.run([sys.executable, "-c", "from swingbullet.urdf_cache import shipped_dir as d; "
                            "from swingbullet.evolution.run_config import config_dir as c; print(d()); print(c())"],
                           cwd=tmp_path, env=dict(os.environ, PYTHONPATH=str(installed)),
                           capture_output=True, text=True, check=True)
    urdfs, configs = map(Path, probe.stdout.split())
    assert urdfs.is_relative_to(installed) and any(urdfs.glob("*.urdf"))
    assert configs.is_relative_to(installed) and (configs / "neat_pendulum.ini").is_file()

    r = _run(installed, tmp_path, "evolve", "--generations", "1", "--episode", "4", "--out", "X")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "X" / "best.json").is_file() and (tmp_path / "X" / "stats.csv").is_file()

    r = _run(installed, tmp_path, "simulate", "--model", "standing", "--controller", "heuristic",
             "--duration", "2", "--out", "S")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "S" / "summary.json").is_file()

    r = _run(installed, tmp_path, "validate", "--quick", "--only", "period_10")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "PASS" in r.stdout
