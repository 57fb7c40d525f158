"""swingbullet pareto: a sweep of tiny evolutions, its front and knee, and every bad input."""

from __future__ import annotations

import csv
import math

import pytest

from swingbullet.cli import main
from swingbullet.evolution.pareto import ParetoPoint, knee_index, non_dominated

from evolution_helpers import tiny_config
from hardening_helpers import one_line_failure, snapshot


def point(w: float, amp: float, eff: float) -> ParetoPoint:
    return ParetoPoint(w, 1, "", 0.0, amp, eff, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0)


def test_front_and_knee():
    pts = [point(0, 90, 100), point(1, 85, 40), point(2, 50, 30), point(3, 60, 80), point(4, 20, 29)]
    assert non_dominated(pts) == [True, True, True, False, True]
    assert knee_index(pts) == 1  # 85 deg at 40 J/J: nearest the ideal corner after scaling
    assert knee_index([point(0, 10, math.inf), point(1, 5, math.inf)]) is None


def test_pareto_sweep_writes_csv_and_png(tmp_path):
    cfg = tiny_config(tmp_path, fitness="effort", generations=3, episode=6.0)
    out = tmp_path / "sweep"
    assert main(["pareto", "--config", str(cfg), "--weight", "W_model", "--values", "0,0.01", "--workers", "1",
                 "--out", str(out)]) == 0
    rows = list(csv.DictReader((out / "pareto.csv").open()))
    assert [float(r["weight"]) for r in rows] == [0.0, 0.01]
    gained = [math.isfinite(float(r["effort_per_joule"])) for r in rows]
    assert sum(int(r["knee"]) for r in rows) == (1 if any(gained) else 0)  # a knee needs a rider that gained
    assert all(float(r["max_amplitude_deg"]) > 0 for r in rows)
    common = min(float(r["amplitude_counted_deg"]) for r in rows)
    assert all(float(r["common_amplitude_deg"]) == pytest.approx(common) for r in rows)
    assert all(float(r["amplitude_counted_deg"]) <= float(r["max_amplitude_deg"]) for r in rows)
    assert (out / "pareto.png").stat().st_size > 0
    assert (out / "runs" / "W_model=0.01" / "best.json").is_file()
    assert "W_model = 0.01" in (out / "configs" / "W_model=0.01.ini").read_text()


def test_comparison_against_amplitude_only_uses_the_common_amplitude():
    from dataclasses import replace
    from swingbullet.commands.pareto import comparison_lines
    base = replace(point(0, 179.8, 57.6), amplitude_counted_deg=65.0, common_amplitude_deg=65.0,
                   effort_per_joule_to_common=70.0)
    eff = replace(point(1, 66.6, 73.2), amplitude_counted_deg=65.0, common_amplitude_deg=65.0,
                  effort_per_joule_to_common=49.0)
    (line,) = comparison_lines([eff, base], "effort_scale")
    assert "49.0 against 70.0 J/J (-30.0 %)" in line and "65.0 against 65.0 deg (+0.0 %): meets" in line
    low = replace(eff, amplitude_counted_deg=58.0)
    (line,) = comparison_lines([low, base], "effort_scale")
    assert "(-10.8 %): misses" in line  # 30 % cheaper, but 10.8 % less amplitude
    assert comparison_lines([eff], "effort_scale") == []  # no amplitude-only point: nothing to compare


def test_resume_only_continues_the_same_sweep(tmp_path, capsys):
    cfg = tiny_config(tmp_path, fitness="effort", generations=1, episode=3.0)
    out = tmp_path / "sweep"
    argv = ["pareto", "--config", str(cfg), "--weight", "W_model", "--values", "0,0.01", "--workers", "1",
            "--out", str(out)]
    assert main(argv) == 0
    capsys.readouterr()
    before = snapshot(out)
    for extra, message in ((["--seed", "7"], "--seed"), (["--weight", "W_work"], "--weight"),
                           (["--eval-duration", "2"], "--eval-duration")):
        changed = list(argv)
        if extra[0] in changed:
            i = changed.index(extra[0])
            changed[i + 1] = extra[1]
        else:
            changed += extra
        one_line_failure(capsys, [*changed, "--resume"], match=message)
    other = tmp_path / "other.ini"
    other.write_text(cfg.read_text().replace("generations = 1", "generations = 2"))
    one_line_failure(capsys, [*argv[:2], str(other), *argv[3:], "--resume"], match="--config")
    assert snapshot(out) == before  # refused: nothing changed
    assert main([*argv, "--resume"]) == 0  # the same command resumes (both runs finished: nothing evolves)
    capsys.readouterr()
    foreign = tmp_path / "evolve_run"
    foreign.mkdir()
    (foreign / "run.json").write_text("{}")
    one_line_failure(capsys, [*argv[:-1], str(foreign), "--resume"], match="not a pareto sweep")
    assert sorted(p.name for p in foreign.iterdir()) == ["run.json"]


@pytest.mark.parametrize("args,message", [
    (["--values", "0.01"], "at least 2 values"),
    (["--values", "0,-1"], ">= 0"),
    (["--values", "0,abc"], "comma-separated numbers"),
    (["--values", "0,1", "--weight", "W_jerk"], "unknown fitness weight"),
])
def test_bad_sweeps_write_nothing(tmp_path, capsys, args, message):
    cfg = tiny_config(tmp_path, fitness="effort", generations=1)
    out = tmp_path / "sweep"
    assert main(["pareto", "--config", str(cfg), "--out", str(out), *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]
    assert not out.exists()


def test_effort_scale_scales_every_effort_weight():
    from swingbullet.commands.pareto import EFFORT_WEIGHTS, config_with
    from swingbullet.evolution.run_config import config_dir, parse_run_config
    text = (config_dir() / "neat_standing_effort.ini").read_text()
    base = parse_run_config(text, "x").weights
    for scale in (0.0, 2.0):
        w = parse_run_config(config_with(text, "x", "effort_scale", scale), "x").weights
        for name in EFFORT_WEIGHTS:
            assert getattr(w, name) == pytest.approx(scale * getattr(base, name))
        assert w.A == base.A and w.muscle_efficiency == base.muscle_efficiency


@pytest.mark.parametrize("fitness,args,message", [
    ("eq71", [], "scales the effort preset's weights, but"),
    ("eq71", ["--weight", "W_work"], "--weight W_work has no effect"),
    ("effort", ["--weight", "A"], "A only scales the effort preset's score"),
    ("effort", ["--weight", "B"], "only through W_step, which is 0"),
])
def test_a_sweep_that_cannot_change_a_run_is_refused(tmp_path, capsys, fitness, args, message):
    """Reviewer: an eq71 config took --values that changed nothing (both points identical)."""
    cfg = tiny_config(tmp_path, fitness=fitness, generations=1)
    out = tmp_path / "sweep"
    one_line_failure(capsys, ["pareto", "--config", str(cfg), "--out", str(out), "--values", "0,1", *args],
                     match=message)
    assert not out.exists()


def test_effort_scale_that_overflows_names_the_values(tmp_path, capsys):
    """Reviewer: --values 1,1e308 named --weight W_switch, a flag nobody gave."""
    cfg = tiny_config(tmp_path, "neat_standing_effort.ini", generations=1)
    out = tmp_path / "sweep"
    line = one_line_failure(capsys, ["pareto", "--config", str(cfg), "--out", str(out), "--values", "1,1e308"],
                            match="--values: effort_scale = 1e+308 makes W_switch")
    assert "--weight" not in line
    assert not out.exists()


@pytest.mark.parametrize("duration,message", [("1e12", "--eval-duration 1e+12: parameter sim.duration must be at most"),
                                              ("inf", "positive number of seconds")])
def test_eval_episode_too_long_fails_before_any_run(tmp_path, capsys, duration, message):
    """Reviewer: --eval-duration 1e12 failed after the first evolution; now before anything is written."""
    cfg = tiny_config(tmp_path, fitness="effort", generations=1)
    out = tmp_path / "sweep"
    one_line_failure(capsys, ["pareto", "--config", str(cfg), "--out", str(out), "--values", "0,1",
                              "--eval-duration", duration], match=message)
    assert not out.exists()
