"""Hostile-user review 5, the product's findings (F1-F5, F17-F24; the tools' F6-F16 are hard6's): each fix
with a test that fails on the code before it."""

from __future__ import annotations

import json
import math
import shutil
import sys
from shlex import quote as shlex_quote
from pathlib import Path

import pytest

from swingbullet.cli import main

from evolution_helpers import tiny_config
from hardening_helpers import one_line_failure, snapshot

ROOT = Path(__file__).resolve().parents[1]


SWEEP_TINY = ["--set", "GA.population_size=4", "--set", "swingbullet.episode=1", "--generations", "1", "--seeds", "1",
              "--workers", "1"]


# F1: a sweep.json that is JSON but not an object
def test_sweep_refuses_a_sweep_json_that_is_not_an_object(tmp_path, capsys):
    out = tmp_path / "d"
    out.mkdir()
    (out / "sweep.json").write_text("[1, 2]")
    for extra in ([], ["--resume"]):
        one_line_failure(capsys, ["sweep", "--grid", "GA.crossover_method=average", *SWEEP_TINY, "--out", str(out),
                                  *extra], match="holds a sweep.json that is not a swingbullet sweep")
    assert (out / "sweep.json").read_text() == "[1, 2]"


# F2, F3 (plural), F17: a sweep's run with lost checkpoints; the summary lines; progress inside a run
def test_sweep_progress_summary_and_lost_checkpoints_advice(tmp_path, capsys):
    out = tmp_path / "s"
    argv = ["sweep", "--grid", "GA.crossover_method=average", *SWEEP_TINY, "--out", str(out)]
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "generation 1/1: best" in err  # the run's own per-generation line (no terminal: no bars)
    assert "sweep: 1 run run, 0 already finished" in err
    run = out / "runs" / "crossover_method-average" / "seed-1"
    assert main(["inspect", str(run)]) == 0  # F23: "1 output", not "1 outputs"
    assert ", 1 output; " in capsys.readouterr().out
    shutil.rmtree(run / "checkpoints")
    assert main([*argv, "--resume"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    line = err.strip().splitlines()[-1]  # after the run's start line
    assert line.startswith("swingbullet: error: --resume:") and f"delete {run} and repeat the sweep with --resume" in line
    assert "another --out" not in line


# F3: the --set example; the table header of an unfinished sweep
def test_set_example_is_a_single_value(capsys, tmp_path):
    line = one_line_failure(capsys, ["sweep", "--grid", "GA.crossover_method=average", "--set", "GA.population_size",
                                     "--out", str(tmp_path / "x")], match="e.g. GA.population_size=100")
    assert "uniform,average" not in line


def test_table_header_says_when_runs_are_missing():
    from swingbullet.commands.sweep import _plan
    from swingbullet.sweep.summary import table_md
    import argparse
    args = argparse.Namespace(seeds=2, seed_start=1, workers=1, config=None, algo="ga", model="pendulum",
                              grid=["GA.crossover_method=average"], set=["GA.population_size=4"], generations=1,
                              out=Path("/nonexistent"))
    plan = _plan(args)
    head = table_md(plan, [], {}).splitlines()[0]
    assert "only 0 of the 2 runs finished so far" in head


# F4: pareto --resume with another budget
def test_pareto_resume_refuses_another_generation_budget(tmp_path, capsys):
    cfg = tiny_config(tmp_path, fitness="effort", generations=1, episode=2.0)
    out = tmp_path / "p"
    argv = ["pareto", "--config", str(cfg), "--weight", "W_model", "--values", "0,0.01", "--workers", "1",
            "--generations", "1", "--out", str(out)]
    assert main(argv) == 0
    assert json.loads((out / "pareto.json").read_text())["generations"] == 1
    capsys.readouterr()
    before = snapshot(out)
    i = argv.index("--generations")
    one_line_failure(capsys, [*argv[:i], "--generations", "2", *argv[i + 2:], "--values", "0,0.01,0.02", "--resume"],
                     match="--generations (the sweep's: 1)")
    assert snapshot(out) == before


# F18: --set swingbullet.model against --model
def test_sweep_refuses_a_set_model_other_than_the_configs(tmp_path, capsys):
    one_line_failure(capsys, ["sweep", "--model", "seated", "--grid", "GA.crossover_method=average", "--set",
                              "swingbullet.model=standing", *SWEEP_TINY[4:], "--out", str(tmp_path / "d")],
                     match="give --model standing")
    one_line_failure(capsys, ["sweep", "--grid", "swingbullet.model=standing,seated", "--out", str(tmp_path / "e")],
                     match="run one sweep per model (--model NAME)")
    assert not (tmp_path / "d").exists()


# F19: two grid values that name one cell directory
def test_sweep_refuses_two_cells_with_one_directory(tmp_path, capsys):
    one_line_failure(capsys, ["sweep", "--grid", "GA.hidden_layers=25 25,25  25", *SWEEP_TINY,
                              "--out", str(tmp_path / "d")], match="would share the run directory runs/hidden_layers")
    assert not (tmp_path / "d").exists()


# F20: --weight of a measuring setting
def test_pareto_refuses_a_setting_that_is_no_weight(tmp_path, capsys):
    cfg = tiny_config(tmp_path, fitness="effort", generations=1, episode=2.0)
    for w in ("smooth_s", "amplitude_cap_deg"):
        one_line_failure(capsys, ["pareto", "--config", str(cfg), "--weight", w, "--values", "0,1", "--out",
                                  str(tmp_path / "p")], match=f"--weight {w} is not a weight")
    assert not (tmp_path / "p").exists()


# F5: reproduce's ga_study says which run it repeats
def test_reproduce_ga_study_names_the_reduced_run():
    from swingbullet import reproduce_items
    assert "--seeds" in reproduce_items.TABLE4_FULL and "2" in reproduce_items.TABLE4_FULL
    readme = (ROOT / "README.md").read_text()
    row = next(ln for ln in readme.splitlines() if "| `ga_study` |" in ln)
    assert "reduced" in row and "not rerun by `reproduce`" in row
    assert "16,000 pendulum episodes" not in readme
    import inspect
    assert "not the full-size Table 4" in inspect.getsource(reproduce_items.run_ga_study)


# F21: generations in --grid / --set
def test_sweep_generations_are_the_budget_not_a_cell(tmp_path, capsys):
    one_line_failure(capsys, ["sweep", "--grid", "swingbullet.generations=1,2", *SWEEP_TINY[:4], "--seeds", "1",
                              "--out", str(tmp_path / "d")], match="give --generations N")
    one_line_failure(capsys, ["sweep", "--grid", "GA.crossover_method=average", "--set", "swingbullet.generations=3",
                              "--generations", "1", "--out", str(tmp_path / "d")], match="disagree")
    assert not (tmp_path / "d").exists()


# F22: a key spelled in another case
@pytest.mark.parametrize("extra", [["--grid", "GA.crossover_method=uniform,average", "--set", "GA.CROSSOVER_METHOD=none"],
                                   ["--grid", "GA.Crossover_Method=uniform,average"]])
def test_sweep_keys_spelled_as_the_config(tmp_path, capsys, extra):
    one_line_failure(capsys, ["sweep", *extra, "--out", str(tmp_path / "d")],
                     match="write it as the config does, GA.crossover_method")


# F23: pareto's resume message names the config's episode, not None; sweep.png names the preset
def test_pareto_resume_message_without_python_none(tmp_path):
    from swingbullet.commands.pareto import MANIFEST, MANIFEST_FORMAT, check_resumable
    from swingbullet.errors import UserError
    have = {"format": MANIFEST_FORMAT, "config_text": "x", "weight": "W_model", "seed": 1, "eval_duration": None,
            "generations": 1}
    (tmp_path / MANIFEST).write_text(json.dumps(have))
    with pytest.raises(UserError) as exc:
        check_resumable(tmp_path, {**have, "eval_duration": 2.0})
    assert "--eval-duration (the sweep's: the config's episode)" in str(exc.value) and "None" not in str(exc.value)


def test_sweep_plot_names_the_fitness_preset(tmp_path, monkeypatch):
    import argparse
    from matplotlib.axes import Axes
    from swingbullet.commands.sweep import _plan
    from swingbullet.sweep.summary import plot
    labels = []
    real = Axes.set_ylabel
    monkeypatch.setattr(Axes, "set_ylabel", lambda self, text, *a, **k: labels.append(text) or real(self, text, *a, **k))
    args = argparse.Namespace(seeds=1, seed_start=1, workers=1, config=None, algo="ga", model="pendulum",
                              grid=["GA.crossover_method=average"], set=[], generations=1, out=tmp_path)
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # no rows yet: an empty legend
        plot(_plan(args), [], tmp_path / "sweep.png")
    assert any(lab.split()[:4] == ["best", "fitness", "so", "far,"] and lab.split()[4] == "eq71" for lab in labels), labels


# F24: standard output closed
def test_closed_stdout_is_not_an_unexpected_error():
    import os
    import subprocess
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    p = subprocess.run(["bash", "-c", f"{shlex_quote(sys.executable)} -m swingbullet params --model pendulum >&-"],
                       capture_output=True, text=True, env=env, timeout=120)
    assert p.returncode == 0 and p.stderr == "", p.stderr


def test_pareto_png_note_does_not_cover_the_points(tmp_path, monkeypatch):
    """F23: with no rider gaining energy the note sat on the highest point (axis top 1.1 x amplitude, note at 0.9)."""
    from matplotlib.figure import Figure
    from swingbullet.evolution.pareto import ParetoPoint, plot
    figs = []
    monkeypatch.setattr(Figure, "savefig", lambda self, *a, **k: figs.append(self))
    pts = [ParetoPoint(w, 1, "", 0.0, amp, math.inf, 0.0, -39.6, 0.0, 2.0, 0.0, 0.0) for w, amp in ((0, 8.2), (1, 6.0))]
    plot(pts, tmp_path / "p.png", "effort_scale")
    (ax,) = figs[0].axes
    (note,) = [t for t in ax.texts if t.get_text().startswith("no rider gained")]
    top = 8.2 / ax.get_ylim()[1]  # the highest point, in axes fraction
    assert note.get_position()[1] - top > 0.1
