"""Hostile-user review, fourth round: reproduce runs the swing each row names, torque caps are bounded, output
files and directories follow one rule (no symlinks, no other command's files, no system directories).

Every test here failed on the code before its fix (a wrong row, exit 1 with nulls, a replaced link, a
destroyed result).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from swingbullet.cli import main
from swingbullet import reproduce

from evolution_helpers import tiny_neat_run
from hardening_helpers import one_line_failure, snapshot

# --- finding 1: every reproduce controllers row runs the swing it names and finds its README value ------


def test_reproduce_controller_rows_run_the_swing_they_name(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(reproduce, "QUICK_S", 0.2)  # s: the swing kind, not the amplitude, is under test
    out = tmp_path / "R"
    assert main(["reproduce", "--quick", "--only", "controllers", "--out", str(out)]) == 0
    text = reproduce.readme_text()
    report = (out / "report.md").read_text()
    for label, model, ctrl, extra, _dur, row in reproduce.CONTROLLERS:
        summ = json.loads((out / "controllers" / reproduce.controller_dir(model, ctrl, extra) / "summary.json")
                          .read_text())
        assert summ["model"] == model
        if model != "pendulum":
            kind = label.split()[1]  # "standing chain / ..." -> chain
            assert summ["parameters"]["swing"]["kind"] == kind, label
        readme = reproduce.readme_reached(text, row)
        assert readme != "-", row  # the README row is found
        line = next(ln for ln in report.splitlines() if ln.startswith(f"| {label.rsplit(',', 1)[0]},"))
        assert line.endswith(f"| {readme} |"), line
    for line in report.splitlines():
        if line.startswith("!["):
            assert (out / line.split("](")[1].rstrip(")")).is_file(), line


# --- finding 3: torque caps have an upper bound (N m) ------------------------------------------------------

@pytest.mark.parametrize("model, extra", [
    ("seated", ["--param", "seated.hip_torque=1e308", "--param", "sim.control_mode=torque",
                "--param", "sim.physics_hz=960"]),
    ("seated", ["--param", "seated.hip_torque=1e308"]),
    ("standing", ["--param", "standing.knee_torque=1e308"]),
    ("pendulum", ["--param", "pendulum.flywheel_torque=1e308"]),
])
def test_absurd_torque_caps_are_refused(model, extra, tmp_path, capsys):
    out = tmp_path / "X"
    line = one_line_failure(capsys, ["simulate", "--model", model, *extra, "--duration", "0.1", "--out", str(out)],
                            match="must be at most 10000 N m")
    assert "human joint" in line
    assert not out.exists()


def test_strong_but_physical_torque_caps_still_run(tmp_path, capsys):
    out = tmp_path / "ok"
    assert main(["simulate", "--model", "seated", "--param", "seated.hip_torque=2000", "--duration", "0.1",
                 "--out", str(out)]) == 0


# --- finding 7: one rule for every output file: a symbolic link is refused -------------------------------

def _file_commands(tmp_path: Path, link: Path) -> list[list[str]]:
    run = tiny_neat_run(tmp_path, generations=1)
    return [
        ["validate", "--quick", "--json", str(link)],
        ["export", str(run), "--format", "json", "--out", str(link)],
        ["urdf", "--model", "pendulum", "--out", str(link)],
        ["simulate", "--model", "pendulum", "--duration", "0.1", "--out", str(tmp_path / "sim"),
         "--video", str(link)],
        ["inspect", str(run), "--draw", str(link)],
    ]


@pytest.mark.parametrize("live", [False, True])
def test_a_symlink_as_output_file_is_refused(live, tmp_path, capsys):
    target = tmp_path / "target.txt"
    if live:
        target.write_text("old content")
    suffixes = {"validate": ".json", "export": ".json", "urdf": ".urdf", "simulate": ".gif", "inspect": ".png"}
    commands = _file_commands(tmp_path, tmp_path / "placeholder")
    capsys.readouterr()
    for argv in commands:
        link = tmp_path / f"L{suffixes[argv[0]]}"
        if link.is_symlink():
            link.unlink()
        link.symlink_to(target)
        argv = [str(link) if a.endswith("placeholder") else a for a in argv] + (["--overwrite"] if live else [])
        line = one_line_failure(capsys, argv, match="is a symbolic link to")
        assert ("does not exist" in line) != live, line
        assert link.is_symlink() and os.readlink(link) == str(target), argv  # the link is untouched
        assert (target.read_text() == "old content") if live else not target.exists(), argv
    assert not (tmp_path / "sim").exists()


# --- finding 10: no command destroys or mixes into another's files ----------------------------------------

def test_replay_refuses_a_simulate_directory_even_with_overwrite(tmp_path, capsys):
    run = tiny_neat_run(tmp_path, generations=1)
    sim = tmp_path / "sim"
    assert main(["simulate", "--model", "pendulum", "--duration", "0.2", "--out", str(sim)]) == 0
    capsys.readouterr()
    before = snapshot(sim)
    one_line_failure(capsys, ["replay", str(run), "--out", str(sim), "--overwrite"], match="holds simulate's results")
    assert snapshot(sim) == before
    rep = tmp_path / "rep"
    assert main(["replay", str(run), "--out", str(rep)]) == 0
    capsys.readouterr()
    before = snapshot(rep)
    one_line_failure(capsys, ["simulate", "--model", "pendulum", "--duration", "0.2", "--out", str(rep),
                              "--overwrite"], match="another command's results")
    assert snapshot(rep) == before
    # each still replaces its own results with --overwrite
    assert main(["simulate", "--model", "pendulum", "--duration", "0.2", "--out", str(sim), "--overwrite"]) == 0
    assert main(["replay", str(run), "--out", str(rep), "--overwrite"]) == 0


def test_nothing_writes_into_a_runs_checkpoints(tmp_path, capsys):
    run = tiny_neat_run(tmp_path, generations=1)
    capsys.readouterr()
    before = snapshot(run)
    one_line_failure(capsys, ["replay", str(run), "--out", str(run / "checkpoints")], match="inside the checkpoints")
    one_line_failure(capsys, ["simulate", "--model", "pendulum", "--duration", "0.2", "--out",
                              str(run / "checkpoints" / "sim")], match="inside the checkpoints")
    one_line_failure(capsys, ["urdf", "--model", "pendulum", "--out", str(run / "checkpoints" / "p.urdf")],
                     match="inside the checkpoints")
    assert snapshot(run) == before


@pytest.mark.parametrize("name", ["best.json", "run.json", "config.ini", "stats.csv"])
def test_urdf_and_export_do_not_take_over_a_runs_files(name, tmp_path, capsys):
    run = tiny_neat_run(tmp_path, generations=1)
    capsys.readouterr()
    before = snapshot(run)
    one_line_failure(capsys, ["urdf", "--model", "standing", "--out", str(run / name), "--overwrite"],
                     match="is a file another command wrote")
    one_line_failure(capsys, ["export", str(run), "--format", "json", "--out", str(run / name), "--overwrite"],
                     match="is a file another command wrote")
    assert snapshot(run) == before


def test_a_system_directory_is_refused_as_out(monkeypatch, capsys):
    import swingbullet.commands.simulate as sim_cmd

    def never(*a, **k):  # should the check regress, fail before anything lands in / (the tests may run as root)
        raise AssertionError("simulate went on to write into a system directory")
    monkeypatch.setattr(sim_cmd, "results_dir", never)
    monkeypatch.setattr("swingbullet.commands.urdf.write_atomic", never)
    one_line_failure(capsys, ["simulate", "--model", "pendulum", "--duration", "0.1", "--out", "/"],
                     match="is a system directory")
    one_line_failure(capsys, ["simulate", "--model", "pendulum", "--duration", "0.1", "--out", "/usr/../etc"],
                     match="is a system directory")
    one_line_failure(capsys, ["urdf", "--model", "pendulum", "--out", "/etc/p.urdf"], match="is a system directory")
