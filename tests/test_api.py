"""The Python API: objects back, the same numbers as the command line, and the example script runs."""

from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import swingbullet as sb
from swingbullet.cli import main
from swingbullet.errors import UserError

ROOT = Path(__file__).resolve().parents[1]


def test_simulate_returns_the_cli_recording(tmp_path):
    rec = sb.simulate(model="pendulum", controller="bangbang", duration=3.0, params={"pendulum.mass": 70})
    assert isinstance(rec, sb.Recording) and rec.ok and rec.meta["controller"] == "bangbang"
    assert main(["simulate", "--model", "pendulum", "--controller", "bangbang", "--duration", "3",
                 "--param", "pendulum.mass=70", "--out", str(tmp_path / "cli")]) == 0
    with open(tmp_path / "cli" / "trajectory.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    cols = rec.columns()
    assert list(cols) == list(rows[0])
    for name in ("t_s", "theta_rad", "energy_J", "length_work_J"):
        np.testing.assert_allclose(cols[name], [float(r[name]) for r in rows], rtol=1e-8, atol=1e-12)
    assert rec.summary()["max_amplitude_deg"] > 10.0
    fig = rec.plot()
    assert len(fig.axes) >= 3


def test_to_dataframe_or_a_clear_message():
    rec = sb.simulate(model="seated", controller="none", duration=0.5)
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pip install pandas"):
            rec.to_dataframe()
    else:
        df = rec.to_dataframe()
        assert list(df.columns) == list(rec.columns()) and len(df) == len(rec.t)


def test_bad_arguments_are_user_errors(tmp_path):
    with pytest.raises(UserError, match="unknown"):
        sb.simulate(model="pendulum", params={"pendulum.nonsense": 1})
    with pytest.raises(UserError):
        sb.load_run(tmp_path)


def test_example_script_runs(tmp_path):
    """examples/api_tour.py: simulate, evolve, load_run, best_controller, replay, plots (what the README shows)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    res = subprocess.run([sys.executable, str(ROOT / "examples" / "api_tour.py"), "--out", str(tmp_path)],
                         capture_output=True, text=True, env=env, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    assert "Recording('standing', heuristic" in res.stdout and "Run(" in res.stdout
    for name in ("standing.png", "fitness.png", "replay.png", "run/best.json", "run/stats.csv"):
        assert (tmp_path / name).stat().st_size > (1000 if name.endswith(".png") else 100), name
    run = sb.load_run(tmp_path / "run")
    assert len(run.stats) == 2 and run.model == "pendulum"
    rec = sb.replay(run)  # the genome's own evolution episode by default
    assert rec.t[-1] == pytest.approx(run.best["episode_s"])
    assert rec.t[-1] != pytest.approx(8.0)
