"""Issue 10, proofs 2-4 and the run lifecycle: kill -9 then --resume, one run per directory, write failures.

Faults are injected in a child process (``python -c``) that patches one
function and then calls the CLI, so the kill lands at a known point.
"""

from __future__ import annotations

import errno
import json
import os
import subprocess
import sys
import textwrap

import pytest

from swingbullet.rundir import DirLock

from evolution_helpers import evolve, stats, tiny_config
from hardening_helpers import ROOT, one_line_failure, run_cli, run_python, snapshot, temporaries

GENERATIONS = 3


@pytest.fixture(scope="module")
def cfg(tmp_path_factory):
    return tiny_config(tmp_path_factory.mktemp("cfg"), generations=GENERATIONS)


@pytest.fixture(scope="module")
def reference(cfg, tmp_path_factory):
    """stats.csv of the uninterrupted run."""
    out = tmp_path_factory.mktemp("ref") / "run"
    assert evolve("--config", str(cfg), "--workers", "1", "--seed", "5", "--out", str(out)) == 0
    return stats(out)


def _killed_run(cfg, out, patch: str) -> None:
    """Run evolve in a child that applies ``patch`` (which SIGKILLs the child at some point)."""
    code = textwrap.dedent(f"""
        import os, signal
        {textwrap.indent(textwrap.dedent(patch), '        ').strip()}
        from swingbullet.cli import main
        main(["evolve", "--config", {str(cfg)!r}, "--workers", "1", "--seed", "5", "--out", {str(out)!r}])
        """)
    r = run_python(code)
    assert r.returncode == -9, (r.returncode, r.stderr)


KILL_AT_GENERATION_0 = """
import swingbullet.evolution.runner as runner
real = runner.generation_row
def row(gen, *a, **k):
    if gen == 0:
        os.kill(os.getpid(), signal.SIGKILL)
    return real(gen, *a, **k)
runner.generation_row = row
"""

KILL_DURING_FIRST_CHECKPOINT = """
import swingbullet.evolution.checkpoint as ckpt
def half_written(path, data):
    tmp = path.with_name("." + path.stem + "." + str(os.getpid()) + ".tmp" + path.suffix)
    with open(tmp, "wb") as fh:
        fh.write(data[: len(data) // 2])
    os.kill(os.getpid(), signal.SIGKILL)
ckpt.write_atomic = half_written
"""

KILL_BEFORE_THE_HASH_IS_RECORDED = """
import swingbullet.evolution.checkpoint as ckpt
real = ckpt.save_checkpoint
def save(out, cp):
    real(out, cp)
    os.kill(os.getpid(), signal.SIGKILL)
ckpt.save_checkpoint = save
"""


@pytest.mark.parametrize("patch", [KILL_AT_GENERATION_0, KILL_DURING_FIRST_CHECKPOINT,
                                   KILL_BEFORE_THE_HASH_IS_RECORDED],
                         ids=["generation-0", "first-checkpoint-write", "before-hash-recorded"])
def test_kill_9_then_resume_gives_the_uninterrupted_run(patch, cfg, reference, tmp_path):
    out = tmp_path / "run"
    _killed_run(cfg, out, patch)
    assert (out / "run.json").is_file()
    assert bool(temporaries(out)) == (patch is KILL_DURING_FIRST_CHECKPOINT)
    r = run_cli(["evolve", "--resume", "--workers", "1", "--out", str(out)])
    assert r.returncode == 0, r.stderr
    assert stats(out) == reference
    assert temporaries(out) == []


def test_resume_accepts_the_flags_the_run_was_started_with(cfg, reference, tmp_path):
    out = tmp_path / "run"
    argv = ["--config", str(cfg), "--workers", "1", "--seed", "5", "--out", str(out)]
    assert evolve(*argv, "--generations", "1") == 0
    assert evolve(*argv, "--generations", str(GENERATIONS), "--resume") == 0
    assert stats(out) == reference


def test_two_evolves_into_one_directory_exactly_one_runs(cfg, tmp_path):
    out = tmp_path / "run"
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    procs = [subprocess.Popen([sys.executable, "-m", "swingbullet", "evolve", "--config", str(cfg), "--workers", "1",
                               "--seed", str(seed), "--out", str(out)], env=env, stderr=subprocess.PIPE, text=True)
             for seed in (3, 4)]
    results = [(p.wait(timeout=300), p.stderr.read()) for p in procs]
    codes = sorted(rc for rc, _ in results)
    assert codes == [0, 2], results
    loser = next(err for rc, err in results if rc == 2)
    assert loser.strip().count("\n") == 0 and ("in use by another" in loser or "already holds a run" in loser)
    seed = json.loads((out / "run.json").read_text())["seed"]
    assert json.loads((out / "best.json").read_text())["seed"] == seed


def test_locked_directory_is_refused(cfg, tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    with DirLock(out):
        one_line_failure(capsys, ["evolve", "--config", str(cfg), "--out", str(out)], match="in use by another")
    assert snapshot(out) == {}


def test_log_line_per_generation_without_a_terminal(cfg, tmp_path):
    out = tmp_path / "run"
    r = run_cli(["evolve", "--config", str(cfg), "--workers", "1", "--out", str(out)])
    assert r.returncode == 0, r.stderr
    lines = r.stderr.strip().splitlines()
    assert lines[0].startswith("evolving pendulum with neat on serial")
    gen_lines = [line for line in lines if line.startswith("generation ")]
    assert [line.split(":")[0] for line in gen_lines] == [f"generation {g}/{GENERATIONS}"
                                                          for g in range(1, GENERATIONS + 1)]
    assert all("best" in line and "mean" in line and "species" in line and "evaluations/s" in line
               and "left" in line for line in gen_lines)
    assert "replayed, it swings to" in lines[-1] and "swingbullet inspect" in lines[-1] \
        and "swingbullet replay" in lines[-1]


def test_bars_start_after_the_start_line(cfg, tmp_path):
    r = run_cli(["evolve", "--config", str(cfg), "--workers", "1", "--generations", "1",
                 "--out", str(tmp_path / "run")], env={"SWINGBULLET_PROGRESS": "1"})
    assert r.returncode == 0, r.stderr
    first = r.stderr.split("\n", 1)[0]
    assert first.startswith("evolving pendulum") and "it/s" not in first and "gen" not in first.split("writing")[0][8:]


def test_every_genome_failed_exits_nonzero(cfg, tmp_path, monkeypatch, capsys):
    from swingbullet.evolution import context
    monkeypatch.setattr(context._Context, "score",
                        lambda self, rec: context.EvalResult(float("nan"), status="blowup: test"))
    out = tmp_path / "run"
    assert evolve("--config", str(cfg), "--workers", "1", "--out", str(out)) == 2
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert "every genome of generation 0 failed" in last and "blowup: test" in last
    assert not out.exists()


def _enospc(*a, **k):
    raise OSError(errno.ENOSPC, "No space left on device")


def test_full_disk_simulate_one_line_no_temporaries(tmp_path, monkeypatch, capsys):
    import swingbullet.rundir as rundir
    monkeypatch.setattr(rundir.os, "fsync", _enospc)
    out = tmp_path / "new"
    one_line_failure(capsys, ["simulate", "--model", "pendulum", "--duration", "0.3", "--out", str(out)],
                     match="No space left on device")
    assert not out.exists()


@pytest.mark.parametrize("fail_at", [1, 4, 9])
def test_full_disk_during_evolve_keeps_the_run_resumable(fail_at, cfg, reference, tmp_path, monkeypatch, capsys):
    """The disk fills at the ``fail_at``-th fsync of a resumed run: one line, no temporaries, resumable."""
    import swingbullet.rundir as rundir
    out = tmp_path / "run"
    assert evolve("--config", str(cfg), "--workers", "1", "--seed", "5", "--generations", "1", "--out", str(out)) == 0
    real, calls = os.fsync, {"n": 0}

    def fsync(fd):
        calls["n"] += 1
        if calls["n"] >= fail_at:
            _enospc()
        real(fd)
    monkeypatch.setattr(rundir.os, "fsync", fsync)
    assert evolve("--resume", "--workers", "1", "--generations", str(GENERATIONS), "--out", str(out)) == 2
    assert "No space left on device" in capsys.readouterr().err.strip().splitlines()[-1]
    assert temporaries(out) == []
    monkeypatch.undo()
    assert evolve("--resume", "--workers", "1", "--generations", str(GENERATIONS), "--out", str(out)) == 0
    assert stats(out) == reference


def _mount(path, opts: str) -> bool:
    path.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", opts, "tmpfs", str(path)], capture_output=True)
    return r.returncode == 0


def test_tiny_filesystem_and_read_only_directory(tmp_path, capsys):
    """A 64 KiB tmpfs fills up while writing the plots; a read-only mount refuses at once."""
    tiny, ro = tmp_path / "tiny", tmp_path / "ro"
    if os.geteuid() != 0 or not _mount(tiny, "size=64k"):
        pytest.skip("needs root and tmpfs mounts to build a tiny file system (the ENOSPC tests above always run)")
    try:
        out = tiny / "res"
        one_line_failure(capsys, ["simulate", "--model", "pendulum", "--duration", "2", "--out", str(out)],
                         match="No space left on device")
        assert not out.exists() and list(tiny.iterdir()) == []
        assert _mount(ro, "ro,size=64k")
        one_line_failure(capsys, ["simulate", "--model", "pendulum", "--duration", "0.3", "--out", str(ro / "r")],
                         match="not writable")
        one_line_failure(capsys, ["evolve", "--out", str(ro / "e")], match="not writable")
        assert list(ro.iterdir()) == []
    finally:
        for m in (tiny, ro):
            subprocess.run(["umount", str(m)], capture_output=True)


def test_leftover_temporaries_are_removed_at_the_next_start(tmp_path):
    out = tmp_path / "res"
    out.mkdir()
    dead_pid = 2 ** 22 + 12345  # above Linux's pid_max: no such process
    for name in (".trajectory.csv.tmp", f".angle.{dead_pid}.tmp.png", f".summary.{dead_pid}.tmp.json"):
        (out / name).write_bytes(b"half")
    r = run_cli(["simulate", "--model", "pendulum", "--duration", "0.3", "--out", str(out)])
    assert r.returncode == 0, r.stderr
    assert temporaries(out) == [] and (out / "summary.json").is_file()


def test_ctrl_c_with_workers_is_one_line_and_resumable(cfg, tmp_path):
    """A terminal's Ctrl-C (SIGINT to the process group) ends a --workers 2 run with one line, no worker tracebacks."""
    import signal
    import time
    out = tmp_path / "run"
    e = dict(os.environ)
    e["PYTHONPATH"] = str(ROOT) + os.pathsep + e.get("PYTHONPATH", "")
    p = subprocess.Popen([sys.executable, "-m", "swingbullet", "evolve", "--config", str(cfg), "--workers", "2",
                          "--generations", "1000", "--out", str(out)], stderr=subprocess.PIPE, text=True, env=e,
                         start_new_session=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    lines = []
    for line in p.stderr:  # wait for a finished generation: the workers are busy evaluating
        lines.append(line)
        if line.startswith("generation 2/"):
            break
    time.sleep(0.5)
    os.killpg(p.pid, signal.SIGINT)
    rest = p.stderr.read()
    assert p.wait(timeout=120) == 130
    said = "swingbullet: interrupted (repeat the command with --resume to continue)"
    assert "Traceback" not in rest and rest.strip().splitlines()[-1] == said, rest
    assert [line for line in rest.splitlines() if not line.startswith("generation ")] == [said]
    done = max(int(p.stem.split("-")[1]) for p in (out / "checkpoints").glob("gen-*.pkl"))
    r = run_cli(["evolve", "--config", str(cfg), "--workers", "1", "--generations", str(done + 1),
                 "--out", str(out), "--resume"])  # one generation past where the interrupt left it
    assert r.returncode == 0, r.stderr


def test_resume_below_the_generations_done_or_without_its_checkpoints_is_refused(cfg, tmp_path, capsys):
    import shutil
    out = tmp_path / "run"
    argv = ["--config", str(cfg), "--workers", "1", "--seed", "5", "--out", str(out)]
    assert evolve(*argv, "--generations", "2") == 0
    capsys.readouterr()
    before = snapshot(out)
    one_line_failure(capsys, ["evolve", *argv, "--generations", "1", "--resume"],
                     match="--generations 1 is below the 2 generations")
    assert snapshot(out) == before
    shutil.rmtree(out / "checkpoints")
    (out / "checkpoints").mkdir()
    before = snapshot(out)
    one_line_failure(capsys, ["evolve", *argv, "--generations", "3", "--resume"],
                     match="that are not in checkpoints/: restore them")
    assert snapshot(out) == before  # not silently restarted from generation 1
