"""Sizes a hostile or careless user can type: worker counts, sweep sizes, empty paths, a closed pipe.

Each is refused in one line with exit 2 before anything is written (or, for a reader that closes
the pipe, ends quietly), instead of forking thousands of processes or writing into the working
directory.
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from swingbullet.cli import main
from swingbullet.commands.sweep import MAX_RUNS
from swingbullet.sweep.grid import MAX_CELLS
from swingbullet.workers import check_workers, max_local_workers

from evolution_helpers import tiny_config
from hardening_helpers import ROOT, one_line_failure

TOO_MANY = max_local_workers() + 1
SWEEP = ["sweep", "--algo", "ga", "--grid", "GA.crossover_method=uniform,average", "--generations", "1"]


def test_check_workers_bounds():
    assert check_workers(None) is None
    assert check_workers(1) == 1
    assert check_workers(max_local_workers()) == max_local_workers()
    for bad in (0, -3, TOO_MANY, 10**9):
        with pytest.raises(Exception, match="--workers"):
            check_workers(bad)


@pytest.mark.parametrize("argv", [
    ["evolve", "--workers", str(TOO_MANY)],
    ["evolve", "--cluster", f"local:{TOO_MANY}"],
    SWEEP + ["--seeds", "1", "--workers", str(TOO_MANY)],
], ids=["evolve", "local-cluster", "sweep"])
def test_too_many_workers_refused(argv, tmp_path, capsys):
    out = tmp_path / "new"
    line = one_line_failure(capsys, argv + ["--out", str(out)], match=f"give 1 to {max_local_workers()}")
    assert str(TOO_MANY) in line
    assert not out.exists()


def test_pareto_too_many_workers_refused(tmp_path, capsys):
    out = tmp_path / "new"
    one_line_failure(capsys, ["pareto", "--config", str(tiny_config(tmp_path, "neat_standing_effort.ini")),
                              "--values", "0,1", "--workers", str(TOO_MANY), "--out", str(out)],
                     match=f"give 1 to {max_local_workers()}")
    assert not out.exists()


def test_sweep_size_refused(tmp_path, capsys):
    out = tmp_path / "new"
    one_line_failure(capsys, SWEEP + ["--seeds", str(MAX_RUNS + 1), "--out", str(out)], match="fewer seeds")
    one_line_failure(capsys, SWEEP + ["--seeds", str(MAX_RUNS // 2 + 1), "--out", str(out)],
                     match="2 cells x")
    values = ",".join(str(10 + i) for i in range(MAX_CELLS + 1))
    one_line_failure(capsys, ["sweep", "--algo", "ga", "--grid", f"GA.population_size={values}", "--seeds", "1",
                              "--out", str(out)], match="more than 1000")
    assert not out.exists()


@pytest.mark.parametrize("argv", [
    ["simulate", "--model", "pendulum", "--duration", "0.5", "--out", ""],
    ["urdf", "--out", " "],
    ["validate", "--only", "period_10", "--json", ""],
], ids=["simulate-out", "urdf-out", "validate-json"])
def test_empty_path_refused(argv, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "the path is empty" in err, err
    assert list(tmp_path.iterdir()) == []


def test_closed_pipe_ends_quietly():
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    # `true` exits without reading, long before the interpreter has started, so every write hits a closed pipe
    cmd = f"{sys.executable} -m swingbullet params --model standing | true; echo rc=${{PIPESTATUS[0]}} >&2"
    p = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, env=env, timeout=120)
    assert p.stderr.strip() == "rc=141", p.stderr


def test_validate_json_checked_before_the_checks_run(tmp_path, capsys):
    f = tmp_path / "rows.json"
    f.write_text("keep me")
    one_line_failure(capsys, ["validate", "--only", "period_10", "--json", str(f)], match="--overwrite")
    assert f.read_text() == "keep me"
    one_line_failure(capsys, ["validate", "--only", "period_10", "--json", "/proc/rows.json"], match="not writable")
    assert capsys.readouterr().out == ""  # refused before any check printed a row
