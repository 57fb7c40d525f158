"""Hostile-user findings of the second review (a fresh clone): each one fails on the code before its fix.

The product's rule for bad input: one clear line saying what is wrong and what to do, exit code 2,
no traceback, nothing half-written or destroyed.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import pickle
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from swingbullet.cli import main
from swingbullet.outputs import EPISODE_FILES
from swingbullet.rundir import DirLock

from evolution_helpers import tiny_config
from hardening_helpers import ROOT, one_line_failure, run_cli, snapshot


@pytest.fixture(scope="module")
def spaced_run(tmp_path_factory):
    """A finished tiny NEAT pendulum run in a directory whose name has a space, and evolve's log."""
    base = tmp_path_factory.mktemp("spaced")
    out = base / "my run"
    err = io.StringIO()
    with contextlib.redirect_stderr(err):  # the CLI logs to sys.stderr as it is when main starts
        rc = main(["evolve", "--config", str(tiny_config(base, generations=1)), "--workers", "1", "--seed", "3",
                   "--out", str(out)])
    assert rc == 0, err.getvalue()
    return out, err.getvalue()


def _pendulum_urdf(tmp: Path, old: str, new: str) -> Path:
    text = (ROOT / "urdf" / "pendulum.urdf").read_text()
    assert old in text
    path = tmp / "edited.urdf"
    path.write_text(text.replace(old, new))
    return path


def _simulate_dir(tmp: Path) -> Path:
    """A directory holding simulate's results (the file names are what marks them)."""
    d = tmp / "s1"
    d.mkdir()
    for name in EPISODE_FILES[:4]:
        (d / name).write_bytes(b"simulate's " + name.encode())
    return d


# --- 1: a URDF that cannot be the model, and a run that runs away --------------------------------------------

WILD = ('lower="2.5" upper="3.5"', 'lower="-1e30" upper="1e30"')
FIXED = ('name="length" type="prismatic"', 'name="length" type="fixed"')


@pytest.mark.parametrize("edit,match", [(WILD, "must be within"), (FIXED, "needs a prismatic joint")],
                         ids=["limits-1e30", "fixed-length-joint"])
def test_urdf_with_limits_or_types_the_model_cannot_use_is_refused(edit, match, tmp_path, capsys):
    urdf = _pendulum_urdf(tmp_path, *edit)
    out = tmp_path / "D"
    one_line_failure(capsys, ["simulate", "--model", "pendulum", "--duration", "1", "--urdf", str(urdf),
                              "--out", str(out)], match=match)
    assert not out.exists()


def test_runaway_centre_of_mass_is_a_blowup(tmp_path, monkeypatch, capsys):
    """The 1e30 length limit let the bob fly 186 m from the pivot in 1 s, reported ok (energy 1.4 kJ -> 2 MJ).
    With the URDF check out of the way, the episode itself must stop it: exit 1, marked incomplete."""
    import swingbullet.commands.simulate as sim_cmd
    import swingbullet.urdf_check as uc
    urdf = _pendulum_urdf(tmp_path, *WILD)
    monkeypatch.setattr(sim_cmd, "check_urdf", lambda *a, **k: None)
    monkeypatch.setattr(uc, "check_urdf", lambda *a, **k: None)
    out = tmp_path / "D"
    rc = main(["simulate", "--model", "pendulum", "--duration", "1", "--urdf", str(urdf), "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 1, err
    assert "centre of mass" in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False
    import csv
    radius = [float(r["com_radius_m"]) for r in csv.DictReader(open(out / "trajectory.csv"))]
    assert max(radius) < 30.0  # stopped within a step of passing 2 x 3.5 m + 2 m (it reached 186 m)


# --- 2: inspect / replay / compare / export read PATH without a size or type check --------------------------

def _argv(cmd: str, path: Path, tmp: Path) -> list[str]:
    return {"inspect": ["inspect", str(path)],
            "replay": ["replay", str(path), "--duration", "1", "--out", str(tmp / "X")],
            "compare": ["compare", str(path), "--duration", "1", "--out", str(tmp / "X")],
            "export": ["export", str(path), "--out", str(tmp / "X.json")]}[cmd]


def _capped_cli(args: list[str], gib: int = 4) -> subprocess.CompletedProcess:
    """``run_cli`` with the address space capped: a reader of /dev/zero fails (MemoryError) instead of
    growing until the kernel kills it (the old code took 21 GB before the OOM killer)."""
    import resource
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (gib << 30, gib << 30))
    return subprocess.run([sys.executable, "-m", "swingbullet", *args], capture_output=True, text=True, env=env,
                          timeout=300, preexec_fn=cap)


@pytest.mark.parametrize("cmd", ["inspect", "replay", "compare", "export"])
def test_device_file_is_refused_before_reading(cmd, tmp_path):
    r = _capped_cli(_argv(cmd, Path("/dev/zero"), tmp_path))
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "not a regular file" in lines[0], r.stderr
    assert "best.json" in lines[0]  # what to give instead
    assert not (tmp_path / "X").exists() and not (tmp_path / "X.json").exists()


@pytest.mark.parametrize("cmd", ["inspect", "export"])
def test_fifo_is_refused_without_hanging(cmd, tmp_path):
    fifo = tmp_path / "best.json"
    os.mkfifo(fifo)
    r = run_cli(_argv(cmd, fifo, tmp_path), timeout=120)  # the old code blocked on open() forever
    assert r.returncode == 2, r.stderr
    assert "not a regular file" in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("cmd", ["inspect", "replay"])
def test_oversized_file_is_refused_before_reading(cmd, tmp_path, capsys):
    from swingbullet.evolution.documents import MAX_DOC_BYTES
    big = tmp_path / "best.json"
    with open(big, "wb") as fh:  # sparse: no disk used, and nothing is read before the refusal
        fh.truncate(MAX_DOC_BYTES + 1)
    one_line_failure(capsys, _argv(cmd, big, tmp_path), match="MiB")
    assert not (tmp_path / "X").exists()


# --- 3: inspect --draw overwrote an existing file --------------------------------------------------------------

def test_inspect_draw_keeps_an_existing_file(spaced_run, tmp_path, capsys):
    run, _ = spaced_run
    plot = tmp_path / "angle.png"
    plot.write_bytes(b"a simulate plot")
    one_line_failure(capsys, ["inspect", str(run), "--draw", str(plot)], match="--overwrite")
    assert plot.read_bytes() == b"a simulate plot"
    assert main(["inspect", str(run), "--draw", str(plot), "--overwrite"]) == 0
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# --- 4: one command's files mixed into another's directory -----------------------------------------------------

def test_compare_refuses_a_simulate_directory(spaced_run, tmp_path, capsys):
    run, _ = spaced_run
    s1 = _simulate_dir(tmp_path)
    before = snapshot(s1)
    one_line_failure(capsys, ["compare", str(run), "--duration", "1", "--out", str(s1)],
                     match="another command's results")
    one_line_failure(capsys, ["compare", str(run), "--duration", "1", "--out", str(s1), "--overwrite"],
                     match="another command's results")
    assert snapshot(s1) == before


def test_validate_plots_refuses_a_run_directory(spaced_run, capsys):
    run, _ = spaced_run
    before = snapshot(run)
    one_line_failure(capsys, ["validate", "--only", "period_10", "--quick", "--plots", str(run)],
                     match="another command's results")
    assert snapshot(run) == before


def test_model_refuses_a_simulate_directory_even_with_overwrite(tmp_path, capsys):
    s1 = _simulate_dir(tmp_path)
    before = snapshot(s1)
    one_line_failure(capsys, ["model", "damped_pendulum", "--out", str(s1), "--overwrite"],
                     match="another command's results")
    assert snapshot(s1) == before


def test_simulate_refuses_a_model_directory(tmp_path, capsys):
    d = tmp_path / "m"
    assert main(["model", "damped_pendulum", "--out", str(d)]) == 0
    capsys.readouterr()
    before = snapshot(d)
    one_line_failure(capsys, ["simulate", "--model", "pendulum", "--duration", "0.5", "--out", str(d),
                              "--overwrite"], match="another command's results")
    assert snapshot(d) == before


# --- 5: a run directory without (or with a broken) run.json -----------------------------------------------------

def test_run_without_run_json_gets_one_consistent_message(spaced_run, tmp_path, capsys):
    run, _ = spaced_run
    copy = tmp_path / "copy"
    shutil.copytree(run, copy)
    (copy / "run.json").unlink()
    before = snapshot(copy)
    cfg = str(tiny_config(tmp_path, generations=2))
    with_resume = one_line_failure(capsys, ["evolve", "--config", cfg, "--out", str(copy), "--resume"],
                                   match="no run.json")
    without = one_line_failure(capsys, ["evolve", "--config", cfg, "--out", str(copy)], match="no run.json")
    assert with_resume == without
    assert "cannot be resumed" in without and "choose a new --out" in without
    assert "add --resume" not in without and "drop --resume" not in without
    assert snapshot(copy) == before


def test_truncated_run_json_says_what_to_do(spaced_run, tmp_path, capsys):
    run, _ = spaced_run
    copy = tmp_path / "copy"
    shutil.copytree(run, copy)
    text = (copy / "run.json").read_text()
    (copy / "run.json").write_text(text[: len(text) // 2])
    before = snapshot(copy)
    line = one_line_failure(capsys, ["evolve", "--out", str(copy), "--resume"], match="run.json")
    assert "choose a new --out" in line
    assert snapshot(copy) == before


# --- 6: best.json's params block ---------------------------------------------------------------------------------

@pytest.mark.parametrize("change,match", [
    (lambda p: p["pendulum"].__setitem__("mass", -5), "must be positive"),
    (lambda p: p["pendulum"].__setitem__("mass", "heavy"), "must be a number"),
    (lambda p: p.__setitem__("rocket", {"thrust": 1.0}), "params.rocket"),
    (lambda p: p["pendulum"].__setitem__("warp", 1.0), "pendulum.warp"),
], ids=["negative-mass", "text-mass", "unknown-section", "unknown-key"])
def test_best_json_params_are_validated(change, match, spaced_run, tmp_path, capsys):
    run, _ = spaced_run
    doc = json.loads((run / "best.json").read_text())
    change(doc["params"])
    best = tmp_path / "best.json"
    best.write_text(json.dumps(doc))
    out = tmp_path / "X"
    line = one_line_failure(capsys, ["replay", str(best), "--duration", "1", "--out", str(out)], match=match)
    assert "params" in line
    assert not out.exists()


# --- 7: simulate had no directory lock ---------------------------------------------------------------------------

def test_simulate_into_a_directory_in_use_is_refused(tmp_path, capsys):
    out = tmp_path / "D"
    out.mkdir()
    with DirLock(out):  # another swingbullet process writing there (evolve's lock)
        one_line_failure(capsys, ["simulate", "--model", "pendulum", "--duration", "0.5", "--out", str(out),
                                  "--overwrite"], match="in use")
    assert list(out.iterdir()) == []
    assert main(["simulate", "--model", "pendulum", "--duration", "0.5", "--out", str(out)]) == 0


# --- 8: small messages ---------------------------------------------------------------------------------------------

def test_full_standard_output_is_named():
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    with open("/dev/full", "w") as full:
        r = subprocess.run([sys.executable, "-m", "swingbullet", "params", "--model", "standing"], stdout=full,
                           stderr=subprocess.PIPE, text=True, env=env, timeout=120)
    assert r.returncode == 2, r.stderr
    assert "standard output" in r.stderr and "No space left" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_full_disk_names_the_file(tmp_path, monkeypatch):
    """A write that fails with ENOSPC (no file name in the error) is reported with the file's name."""
    import errno
    import swingbullet.rundir as rundir
    from swingbullet.cli import describe_error

    class FullDisk(io.BytesIO):
        def __init__(self, *args):
            super().__init__()

        def write(self, data):
            raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(rundir, "open", FullDisk, raising=False)  # the module's open() only
    with pytest.raises(OSError) as info:
        rundir.write_atomic(tmp_path / "summary.json", "{}")
    message, code = describe_error(info.value)
    assert code == 2 and str(tmp_path / "summary.json") in message, message
    assert list(tmp_path.iterdir()) == []


def test_validate_empty_only_suggests_real_names(capsys):
    from swingbullet.validation import CHECKS
    line = one_line_failure(capsys, ["validate", "--only", ""], match="--only")
    suggested = line.split("e.g. --only ")[1].split()[0].split(",")
    assert suggested and all(name in CHECKS for name in suggested), line


def test_validate_runs_a_repeated_check_once(monkeypatch, capsys):
    import swingbullet.commands.validate as val
    ran = []
    monkeypatch.setattr(val, "run_checks", lambda checks, quick, done: ran.extend(c.name for c in checks) or [])
    assert main(["validate", "--only", "period_10,period_10", "--quick"]) == 0
    assert ran == ["period_10"]


def test_out_dangling_symlink_is_named(tmp_path, capsys):
    link = tmp_path / "dangling"
    link.symlink_to(tmp_path / "nowhere")
    line = one_line_failure(capsys, ["simulate", "--model", "pendulum", "--duration", "0.5", "--out", str(link)],
                            match="symbolic link")
    assert "File exists" not in line
    assert link.is_symlink() and not (tmp_path / "nowhere").exists()


@pytest.mark.parametrize("where,match", [("/dev/zero", "not a regular file"), ("DIR", "is a directory")])
def test_urdf_device_or_directory_is_named(where, match, tmp_path, capsys):
    urdf = str(tmp_path) if where == "DIR" else where
    line = one_line_failure(capsys, ["simulate", "--model", "pendulum", "--duration", "0.5", "--urdf", urdf,
                                     "--out", str(tmp_path / "D")], match=match)
    assert "not found" not in line
    assert not (tmp_path / "D").exists()


def test_next_hints_are_shell_quoted(spaced_run):
    run, log = spaced_run
    assert f"swingbullet inspect '{run}'" in log, log
    assert f"--out '{run / 'replay'}'" in log


def test_huge_param_value_is_not_echoed_whole(tmp_path, capsys):
    line = one_line_failure(capsys, ["simulate", "--model", "pendulum", "--param", "pendulum.mass=" + "9x" * 50_000,
                                     "--out", str(tmp_path / "D")], match="pendulum.mass")
    assert len(line) < 1000 and "characters)" in line


def test_pickle_that_is_not_a_genome_says_so(tmp_path, capsys):
    evil = tmp_path / "evil.pkl"
    evil.write_bytes(pickle.dumps({"not": "a genome"}))
    line = one_line_failure(capsys, ["inspect", str(evil), "--trust-pickle"], match="not a swingbullet genome")
    assert "bare genome" not in line
