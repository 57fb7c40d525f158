"""The hostile-user review's tools/ findings (F6-F16 of review 5): every script in tools/ refuses bad input with
one line and exit code 2 before any long work, explains every option in --help, and prints "-" for a number it
could not measure instead of crashing on it."""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TOOLS = ("anticipation", "bangbang_until", "bench", "bench_evolution", "bench_ga_study", "compare_table",
         "gui_screenshot", "random_genomes", "rl_eval", "seated_lean_timing", "seated_phase_scan",
         "seated_smooth_pump", "standing_gain_ablation")


def _tool(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _refused(capsys, name: str, argv: list[str], *words: str) -> str:
    """Run tool ``name`` on ``argv``: exit code 2, nothing on stdout, one line on stderr naming ``words``."""
    tool = _tool(name)
    try:
        code = tool.main(argv)
    except SystemExit as exc:  # argparse's own refusals exit
        code = exc.code
    out = capsys.readouterr()
    assert code == 2, (argv, out)
    assert out.out == "" and out.err.count("\n") == 1 and "Traceback" not in out.err, (argv, out)
    assert out.err.startswith(f"{name}: error: "), out.err
    for w in words:
        assert w in out.err, (argv, w, out.err)
    return out.err


def _never(*_a, **_k):
    raise AssertionError("the long work started before the arguments were checked")


@pytest.mark.parametrize("name", TOOLS)
def test_every_tool_option_has_help_and_errors_are_one_line(name, monkeypatch):
    """--help explains every option (F9, F10, F11, F12, F13): each has a help text."""
    tool = _tool(name)
    assert hasattr(tool, "ToolParser"), f"tools/{name}.py does not use tools/toolargs.py's parser"
    seen = {}

    class Stop(Exception):
        pass

    def parse_args(self, argv=None, namespace=None):
        seen["missing"] = [a.option_strings or a.dest for a in self._actions if not a.help]
        raise Stop

    monkeypatch.setattr(tool.ToolParser, "parse_args", parse_args)
    with pytest.raises(Stop):
        tool.main([])
    assert seen["missing"] == [], f"{name}: options without help: {seen['missing']}"


def test_anticipation_refuses_bad_episodes_and_leads_and_shows_dash_when_90_is_not_reached(capsys):  # F6
    for argv in (["--episode", "-1"], ["--episode", "0"], ["--episode", "1e9"]):
        _refused(capsys, "anticipation", argv, "--episode")
    _refused(capsys, "anticipation", ["--episode", "0.001"], "--episode", "control step")
    for lead in ("-5", "nan", "100"):
        _refused(capsys, "anticipation", ["--leads", lead], "--leads", lead)
    assert _tool("anticipation").main(["--leads", "0", "--episode", "1"]) == 0  # 1 s: 90 deg is not reached
    row = capsys.readouterr().out.splitlines()[1].split()
    assert row[:4] == ["0.000", "0.000", "-", "-"] and "nan" not in row


def test_bangbang_until_short_episode_prints_dashes_and_bad_values_are_refused(capsys):  # F7
    assert _tool("bangbang_until").main(["--duration", "0.5"]) == 0  # no complete half cycle: no median
    out = capsys.readouterr()
    assert "switches per half cycle (median) -;" in out.out and out.err == ""
    for argv, word in ((["--duration", "-1"], "--duration"), (["--duration", "0"], "--duration"),
                       (["--stop-deg", "-5"], "--stop-deg"), (["--stop-deg", "nan"], "--stop-deg"),
                       (["--theta0", "inf"], "--theta0")):
        _refused(capsys, "bangbang_until", argv, word)


def test_bench_checks_json_before_the_benchmark_and_names_the_bad_option(tmp_path, capsys, monkeypatch):  # F8
    tool = _tool("bench")
    monkeypatch.setattr(tool, "bench_model", _never)
    monkeypatch.setattr(tool, "chains", _never)
    monkeypatch.setattr(tool, "work_error", _never)
    (tmp_path / "file").write_text("x")

    def refused(argv, *words):
        assert tool.main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and all(w in err for w in words), err
    refused(["--seconds", "0.01", "--repeat", "1", "--json", str(tmp_path)], "--json", "directory")
    refused(["--json", str(tmp_path / "file" / "x.json")], "--json", "is a file")
    refused(["--chains", "--json", str(tmp_path)], "--json")
    refused(["--work-error", "--json", str(tmp_path)], "--json")
    _refused(capsys, "bench", ["--rules", "bogus"], "--rules", "'bogus'")
    _refused(capsys, "bench", ["--repeat", "0"], "--repeat", "got 0")
    _refused(capsys, "bench", ["--seconds", "nan"], "--seconds", "got nan")
    row = {"physics_hz": 240.0, "raw": 4.0, "raw_client": 3.5, "world": 3.0, "episode": 2.0, "record": 1.0,
           "episode_over_raw": 0.5, "episode_over_raw_client": 2.0 / 3.5, "evaluations_per_s_10s": 0.2}
    monkeypatch.setattr(tool, "bench_model", lambda *a, **k: {"bullet": dict(row), "python": dict(row)})
    target = tmp_path / "new" / "b.json"  # its directory is made, as swingbullet's --out is
    assert tool.main(["--seconds", "0.01", "--repeat", "1", "--json", str(target)]) == 0
    assert '"bullet_over_python_episode": 1.0' in target.read_text()


def test_bench_evolution_refuses_bad_models_workers_and_missing_dask(capsys, monkeypatch):  # F9
    tool = _tool("bench_evolution")
    monkeypatch.setattr(tool, "throughput", _never)
    _refused(capsys, "bench_evolution", ["--models", "horse"], "--models", "'horse'", "pendulum, standing, seated")
    _refused(capsys, "bench_evolution", ["--workers", "0", "--models", "pendulum"], "--workers", "got 0")
    _refused(capsys, "bench_evolution", ["--genomes", "0"], "--genomes")
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda n, *a: None if n == "distributed" else real(n, *a))
    assert tool.main(["--dask", "--models", "pendulum"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("bench_evolution: error: --dask needs Dask") and err.count("\n") == 1


def test_bench_ga_study_names_the_checkpoint_it_was_given(tmp_path, capsys):  # F10
    err = _refused(capsys, "bench_ga_study", ["--checkpoint", str(tmp_path / "none.pkl")], str(tmp_path / "none.pkl"),
                   "does not exist")
    assert "run.json as a run document" not in err
    (tmp_path / "x.pkl").write_text("not a checkpoint")
    _refused(capsys, "bench_ga_study", ["--checkpoint", str(tmp_path / "x.pkl")], "is not in a run's checkpoints/")
    _refused(capsys, "bench_ga_study", ["--checkpoint", str(tmp_path)], "is a directory")
    _refused(capsys, "bench_ga_study", ["--population", "1"], "--population")


def test_gui_screenshot_checks_everything_before_starting_xvfb(tmp_path, capsys, monkeypatch):  # F11
    tool = _tool("gui_screenshot")
    monkeypatch.setattr(tool, "virtual_display", _never)
    monkeypatch.setattr(tool, "missing_tools", lambda *a: [])
    (tmp_path / "file").write_text("x")
    png = str(tmp_path / "g.png")
    for argv, words in ((["--out", png, "--model", "horse"], ("--model", "'horse'", "standing")),
                        (["--out", png, "--controller", "zzz"], ("--controller", "heuristic")),
                        (["--out", png, "--at", "-5"], ("--at",)),
                        (["--out", png, "--size", "abc"], ("--size",)),
                        (["--out", png, "--size", "0x0"], ("--size",)),
                        (["--out", str(tmp_path / "file" / "g.png")], ("--out", "is a file")),
                        (["--out", str(tmp_path / "g.jpg")], ("--out", ".png")),
                        (["--out", str(tmp_path)], ("--out",))):
        _refused(capsys, "gui_screenshot", argv, *words)
    # a GUI run that fails shows its own error line, not only "the program exited"
    assert tool._child_error("\r 0/36000 [00:00<?]\nswingbullet: error: unknown model 'x'\n") == \
        "swingbullet: error: unknown model 'x'"
    assert tool._child_error("") == "(nothing on its stderr)"


def test_gui_screenshot_shows_the_gui_runs_own_error_line(tmp_path, capsys, monkeypatch):  # F11
    """A GUI run that exits before its window shows: the tool's one line carries the run's own error line."""
    import contextlib
    import time
    tool = _tool("gui_screenshot")
    fake = tmp_path / "python"
    fake.write_text("#!/bin/sh\necho \"swingbullet: error: the model refused (check it)\" >&2\nexit 2\n")
    fake.chmod(0o755)
    monkeypatch.setattr(tool.sys, "executable", str(fake))
    monkeypatch.setattr(tool, "missing_tools", lambda *a: [])
    monkeypatch.setattr(tool, "virtual_display", lambda size: contextlib.nullcontext(":99"))

    def find_window(display, proc=None):  # as tests/xvfb_helpers.find_window once the program has exited
        while proc.poll() is None:
            time.sleep(0.01)
        raise RuntimeError(f"the program exited (code {proc.returncode}) before its window appeared")
    monkeypatch.setattr(tool, "find_window", find_window)
    assert tool.main(["--out", str(tmp_path / "g.png")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("gui_screenshot: error: the program exited (code 2)"), err
    assert err.rstrip().endswith("the GUI run says: swingbullet: error: the model refused (check it)"), err
    assert not (tmp_path / "g.png").exists()


def test_random_genomes_refuses_bad_counts_and_episodes_in_one_line(capsys):  # F12
    _refused(capsys, "random_genomes", ["--genomes", "0"], "--genomes", "got 0")
    _refused(capsys, "random_genomes", ["--genomes", "1"], "--genomes")
    _refused(capsys, "random_genomes", ["--episode", "-1", "--genomes", "2"], "--episode")
    _refused(capsys, "random_genomes", ["--episode", "0.001", "--genomes", "2"], "--episode", "control step")


def test_rl_eval_without_the_rl_extra_says_how_to_install_it(tmp_path, capsys, monkeypatch):  # F13
    monkeypatch.setitem(sys.modules, "torch", None)  # import torch now fails, as without the extra
    _refused(capsys, "rl_eval", [str(tmp_path / "none")], "pip install -e '.[rl]'", "torch")


def test_compare_table_checks_csv_and_target_before_replaying(tmp_path, capsys, monkeypatch):  # F14
    import swingbullet.inspection.source as source
    monkeypatch.setattr(source, "load_genome", _never)
    (tmp_path / "file").write_text("x")
    _refused(capsys, "compare_table", [str(tmp_path), "--csv", str(tmp_path)], "--csv", "directory")
    _refused(capsys, "compare_table", [str(tmp_path), "--csv", str(tmp_path / "file" / "x.csv")], "--csv")
    _refused(capsys, "compare_table", [str(tmp_path), "--target", "-5"], "--target")
    _refused(capsys, "compare_table", [str(tmp_path), "--duration", "nan"], "--duration")


def test_seated_lean_timing_refuses_bad_duration_and_f_and_prints_no_nan(capsys):  # F15
    _refused(capsys, "seated_lean_timing", ["--duration", "-1", "--theta0", "10", "--f", "0"], "--duration")
    _refused(capsys, "seated_lean_timing", ["--f", "5", "--duration", "1", "--theta0", "10"], "--f", "[-1, 1)")
    _refused(capsys, "seated_lean_timing", ["--f", "x"], "comma-separated numbers")
    _refused(capsys, "seated_lean_timing", ["--theta0", "10,", "--f", "0"], "--theta0")
    assert _tool("seated_lean_timing").main(["--theta0", "10", "--f", "0", "--duration", "0.5"]) == 0
    line = capsys.readouterr().out
    assert "nan" not in line and re.search(r"lean-back cycle phase +- deg", line), line


def test_seated_smooth_pump_refuses_nan_phase_and_other_models_and_prints_no_none(tmp_path, capsys):  # F15
    _refused(capsys, "seated_smooth_pump", ["--phi", "nan", "--duration", "1", "--gains", "1"], "--phi")
    assert _tool("seated_smooth_pump").main(["--duration", "0.5", "--gains", "1"]) == 0
    line = capsys.readouterr().out
    assert "None" not in line and "median - switches per half cycle" in line, line
    from swingbullet.cli import main
    cfg = tmp_path / "tiny.ini"
    text = (ROOT / "neat_configs" / "ga_pendulum.ini").read_text()
    text = re.sub(r"(?m)^population_size *=.*$", "population_size = 2", text)
    cfg.write_text(re.sub(r"(?m)^episode *=.*$", "episode = 0.5", text))
    run = tmp_path / "pendulum-run"
    assert main(["evolve", "--algo", "ga", "--model", "pendulum", "--config", str(cfg), "--generations", "1",
                 "--workers", "1", "--out", str(run)]) == 0
    capsys.readouterr()
    _refused(capsys, "seated_smooth_pump", ["--against", str(run), "--duration", "1"], "pendulum run", "seated")


def test_standing_gain_ablation_says_when_no_case_matches(capsys):  # F15
    _refused(capsys, "standing_gain_ablation", ["--only", "zzz"], "'zzz'", "cases:", "physics 1920 Hz")


def test_equal_budget_script_help_usage_and_rerun(tmp_path):  # F16
    script = str(ROOT / "tools" / "equal_budget.sh")

    def run(*args, env=None):
        return subprocess.run(["bash", script, *args], capture_output=True, text=True, cwd=tmp_path, env=env)
    r = run()
    assert r.returncode == 2 and r.stdout == "" and r.stderr.count("\n") == 1 and "usage:" in r.stderr, r
    for flag in ("-h", "--help"):
        r = run(flag)
        assert r.returncode == 0 and "RUNS_DIR" in r.stdout and "--resume" in r.stdout and r.stderr == "", r
        assert not (tmp_path / flag).exists() and not (tmp_path / f"{flag}/cfg").exists()
    r = run("-x")
    assert r.returncode == 2 and "starts with '-'" in r.stderr and not (tmp_path / "-x").exists(), r
    assert run("D", "horse").returncode == 2
    # a rerun into a directory that holds a run continues it (--resume) instead of stopping at evolve's refusal
    stubs, log = tmp_path / "bin", tmp_path / "calls.log"
    stubs.mkdir()
    for prog in ("swingbullet", "python"):
        (stubs / prog).write_text(f'#!/bin/sh\necho "{prog} $*" >> {log}\n')
        (stubs / prog).chmod(0o755)
    (tmp_path / "R" / "neat_seated").mkdir(parents=True)
    (tmp_path / "R" / "neat_seated" / "run.json").write_text("{}")
    env = dict(os.environ, PATH=f"{stubs}:{os.environ['PATH']}")
    r = run("R", "seated", env=env)
    assert r.returncode == 0, r
    calls = log.read_text().splitlines()
    neat = next(c for c in calls if "--out R/neat_seated" in c)
    ga = next(c for c in calls if "--out R/ga_seated" in c)
    assert neat.endswith("--resume") and not ga.endswith("--resume"), calls
