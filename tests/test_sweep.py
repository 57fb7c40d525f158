"""swingbullet sweep: grid x seeds as ordinary run directories, resumable, Table 4 / Figure 40, bad input."""

from __future__ import annotations

import csv
import math
import json

import numpy as np
import pytest

from swingbullet.cli import main
from swingbullet.evolution.runner import Callbacks  # noqa: F401  (the runner the sweep builds on)

from evolution_helpers import tiny_config

TINY = ["--set", "GA.population_size=6", "--set", "GA.hidden_layers=4", "--set", "swingbullet.episode=3",
        "--generations", "2", "--workers", "1"]
GRID = ["--grid", "GA.random_enabled=true,false", "--grid", "GA.elitist_enabled=true,false"]


def sweep(*argv: str) -> int:
    return main(["sweep", "--algo", "ga", "--model", "pendulum", *argv])


@pytest.fixture(scope="module")
def done(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "s"
    assert sweep(*GRID, "--seeds", "2", *TINY, "--out", str(out)) == 0
    return out


def test_every_cell_seed_is_a_run_and_the_summary_is_written(done):
    runs = sorted(p.relative_to(done / "runs").as_posix() for p in (done / "runs").glob("*/seed-*"))
    assert len(runs) == 8 and "random_enabled-true_elitist_enabled-false/seed-2" in runs
    rows = list(csv.DictReader(open(done / "sweep.csv")))
    assert len(rows) == 8 * 2 and {"cell", "seed", "generation", "best_fitness", "best_so_far",
                                   "best_theta_max_deg", "best_pumps", "seed_scale_fitness"} <= set(rows[0])
    table = (done / "table.md").read_text()
    for method in ("Base", "Elitist Selection", "Random Individuals", "Both"):
        assert f"| {method} |" in table
    assert (done / "sweep.png").stat().st_size > 1000
    doc = json.loads((done / "sweep.json").read_text())
    assert doc["seeds"] == [1, 2] and len(doc["cells"]) == 4
    run = done / "runs" / "random_enabled-false_elitist_enabled-true"
    cfg = (run / "seed-1" / "config.ini").read_text()
    assert "random_enabled = false" in cfg and "elitist_enabled = true" in cfg and "population_size = 6" in cfg
    assert main(["inspect", str(run / "seed-1")]) == 0


def test_resume_skips_finished_and_finishes_a_killed_run(done, tmp_path, monkeypatch):
    """Kill the sweep inside its third run; --resume gives the same sweep.csv as the uninterrupted sweep."""
    out = tmp_path / "k"
    import swingbullet.sweep.run as sr
    real = sr.evolve
    calls = {"n": 0}

    def killing(rc, opts, cb=None, generations=None):  # cb: the sweep's progress lines
        calls["n"] += 1
        if calls["n"] == 3:
            cb = Callbacks(generation_end=lambda row: (_ for _ in ()).throw(KeyboardInterrupt()))
            return real(rc, opts, cb=cb, generations=generations)
        return real(rc, opts, cb=cb, generations=generations)

    monkeypatch.setattr(sr, "evolve", killing)
    assert sweep(*GRID, "--seeds", "2", *TINY, "--out", str(out)) == 130
    monkeypatch.setattr(sr, "evolve", real)
    assert sweep(*GRID, "--seeds", "2", *TINY, "--out", str(out), "--resume") == 0
    assert (out / "sweep.csv").read_text() == (done / "sweep.csv").read_text()


def test_bad_input_one_line_exit_2_nothing_destroyed(done, tmp_path, capsys):
    before = sorted(p.name for p in done.iterdir())
    cases = [
        (["--grid", "GA.crossover_methd=uniform,average"], "unknown --grid key 'GA.crossover_methd'"),
        (["--grid", "GAA.crossover_method=uniform"], "no [GAA] section"),
        (["--grid", "GA.crossover_method=uniform,mean"], "crossover_method must be one of"),
        (["--grid", "GA.population_size=many"], "population_size"),
        ([], "the grid is empty"),
        (["--grid", "GA.crossover_method"], "expected SECTION.key=VALUE"),
    ]
    for extra, msg in cases:
        out = tmp_path / "new"
        assert sweep(*extra, "--seeds", "1", *TINY, "--out", str(out)) == 2, extra
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and msg in err[0], (extra, err)
        assert not out.exists()
    # a directory holding another sweep (same command without --resume, or another grid with --resume)
    assert sweep(*GRID, "--seeds", "2", *TINY, "--out", str(done)) == 2
    assert "add --resume" in capsys.readouterr().err
    assert sweep("--grid", "GA.crossover_method=uniform,average", "--seeds", "2", *TINY, "--out", str(done),
                 "--resume") == 2
    assert "holds another sweep" in capsys.readouterr().err
    run_dir = done / "runs" / "random_enabled-true_elitist_enabled-true" / "seed-1"
    assert sweep(*GRID, "--seeds", "1", *TINY, "--out", str(run_dir)) == 2
    assert "not empty" in capsys.readouterr().err
    assert sorted(p.name for p in done.iterdir()) == before


def test_unreachable_cluster(tmp_path, capsys):
    pytest.importorskip("distributed")
    out = tmp_path / "c"
    argv = [*GRID, "--seeds", "1", *TINY[:-2], "--cluster", "tcp://127.0.0.1:1", "--out", str(out)]
    assert sweep(*argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot reach the Dask scheduler" in err[0]
    assert not out.exists()


def test_neat_sweep(tmp_path):
    cfg = tiny_config(tmp_path, generations=2)
    out = tmp_path / "n"
    assert main(["sweep", "--config", str(cfg), "--grid", "NEAT.pop_size=6,8", "--seeds", "1", "--workers", "1",
                 "--out", str(out)]) == 0
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    assert {r["pop_size"] for r in rows} == {"6", "8"}
    assert "pop_size=8" in (out / "table.md").read_text()


def test_seed_angle_scale():
    """arctan(2x/y) reads 9.46 deg as 18.43 deg and 90 as 90: the report's eq. 71 ceiling is 5122/sqrt(n)."""
    from swingbullet.sweep.summary import seed_angle_deg, seed_scale_fitness
    assert seed_angle_deg(9.46) == pytest.approx(18.43, abs=0.01)
    assert seed_angle_deg(90.0) == 90.0 and seed_angle_deg(0.0) == 0.0
    assert seed_scale_fitness("eq71", 90.0, 9.46, 1) == pytest.approx(5122, rel=1e-3)
    assert seed_scale_fitness("eq71", 90.0, 9.46, 4) == pytest.approx(5122 / 2, rel=1e-3)
    assert seed_scale_fitness("eq71", 50.0, 10.0, 0) == 0.0
    assert math.isnan(seed_scale_fitness("effort", 50.0, 10.0, 3))


def test_the_table_between_runs_counts_every_finished_run_replayed_once(tmp_path, monkeypatch):
    """table.md written after each run has the reached-90-deg column of the runs so far (each replayed once)."""
    import swingbullet.sweep.summary as ss
    replayed, tables = [], []
    monkeypatch.setattr(ss, "pumps_to_target", lambda run_dir, *a: replayed.append(run_dir.name) or 7.0)
    real = ss.write_summary

    def spy(*a, **k):
        res = real(*a, **k)
        tables.append(res["table"])
        return res
    monkeypatch.setattr(ss, "write_summary", spy)
    assert sweep("--grid", "GA.random_enabled=true", "--seeds", "2", *TINY, "--out", str(tmp_path / "s")) == 0
    assert sorted(replayed) == ["seed-1", "seed-2"]  # once each, not again for the final table
    assert "| 1 | " in tables[0] and "| 1 of 1 | 7 |" in tables[0]
    assert "| 2 of 2 | 7 |" in tables[-1]


def test_a_running_sweep_is_named_in_use_first(done, capsys):
    """The same sweep started again while it runs: 'in use' straight away, not 'add --resume'."""
    from swingbullet.rundir import DirLock
    with DirLock(done):  # as the running sweep holds it
        assert sweep(*GRID, "--seeds", "2", *TINY, "--out", str(done)) == 2
        err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "in use by another swingbullet process" in err[0], err


def _swing(amplitude_deg: float, changes: int):
    """A Recording whose swing rises from 10 deg to ``amplitude_deg`` (held 1 s at each turning point) with
    ``changes`` length changes: what eq. 71 reads (the angle, the control step, the actions)."""
    from swingbullet.recording import Recording
    dt = 1 / 60
    peaks = np.linspace(10.0, amplitude_deg, 8)
    theta = np.concatenate([np.full(60, math.radians(p) * (-1) ** k) for k, p in enumerate(peaks)])
    n = len(theta)
    action = np.ones((n, 1))
    for k in range(changes):  # the sign flips ``changes`` times
        action[(k + 1) * n // (changes + 2):, 0] *= -1
    z1, zj = np.zeros(n), np.zeros((n, 1))
    return Recording(np.arange(n) * dt, theta, z1, z1, z1, ("length",), ("m",), zj, zj, zj, zj, zj, zj, z1, action)


def test_eq71_trades_amplitude_for_fewer_changes():
    """The report's eq. 71, (theta_max - theta_0)^2 / sqrt(n), kept as published: 87.3 deg in 12 changes
    scores above 90 deg in 14 (the study's seed 3), and the cap makes 90 deg in 11 the best a 20 s
    pendulum episode reaches from 10 deg here (the exact map needs 10 from 10 deg: 6400/sqrt(10))."""
    from swingbullet.evolution.fitness import FitnessWeights, eq71
    w = FitnessWeights()
    short = eq71(_swing(87.3, 12), w)
    full = eq71(_swing(90.5, 14), w)  # capped at 90
    assert short.info["pumps"] == 12 and full.info["pumps"] == 14
    assert abs(short.info["theta_max_deg"] - 87.3) < 1e-9 and full.info["theta_max_deg"] == 90.0
    assert short.total == pytest.approx(77.3 ** 2 / math.sqrt(12))
    assert full.total == pytest.approx(6400 / math.sqrt(14))
    assert short.total > full.total  # the quirk: fewer changes outweigh the last 2.7 deg
    assert eq71(_swing(95.0, 11), w).total == pytest.approx(6400 / math.sqrt(11))  # capped at 90 deg


def test_length_changes_replayed_count_the_first_move(done, capsys):
    """The table's and inspect's count: the replayed episode's length changes are eq. 71's n of best.json plus the
    move from the start posture when the first action left it (swingbullet.inspection.reach)."""
    from swingbullet.evolution.genome_io import read_best
    from swingbullet.inspection.reach import run_length_changes
    runs = sorted((done / "runs").glob("*/seed-*"))
    for rd in runs:
        got = run_length_changes(rd)
        pumps = read_best(rd / "best.json").to_dict()["fitness"]["info"]["pumps"]
        assert got.in_episode == pumps + (1 if got.first_move else 0)
    assert main(["inspect", str(runs[0])]) == 0
    out = capsys.readouterr().out
    assert "changes in the replayed episode" in out and "the move from the start posture is not in it" in out
    table = (done / "table.md").read_text()
    assert "| per seed |" in table and "first one from the start posture" in table


def test_cost_csv_records_each_run(done):
    """cost.csv: one row per run with its wall and CPU seconds (this process and its reaped workers)."""
    from swingbullet.sweep.run import COST_COLUMNS, cost_summary
    rows = list(csv.DictReader(open(done / "cost.csv")))
    assert tuple(rows[0]) == COST_COLUMNS and len(rows) == 8
    assert {(r["cell"], r["seed"]) for r in rows} == {(p.parent.name, p.name.split("-")[1])
                                                     for p in (done / "runs").glob("*/seed-*")}
    for r in rows:
        assert float(r["wall_s"]) > 0 and float(r["cpu_s"]) >= float(r["cpu_s_main"]) > 0
        assert r["resumed"] == "no" and r["where"] == "local"
    total = cost_summary(done / "cost.csv")
    assert total["runs"] == 8 and total["cpu_s"] == pytest.approx(sum(float(r["cpu_s"]) for r in rows), abs=0.5)
