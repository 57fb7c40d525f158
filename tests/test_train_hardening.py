"""swingbullet train and its neighbours attacked as a hostile user would: nothing stranded, nothing destroyed."""

from __future__ import annotations

import csv
import json

import pytest

from swingbullet.cli import main

pytest.importorskip("stable_baselines3", reason="the rl extra is installed in CI (pip install -e '.[test,rl]')")

QUICK = ["--algo", "dqn", "--model", "pendulum", "--episode", "2"]


def _rows(path):
    with open(path) as fh:
        return [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(fh)]


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    return err


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """A finished run shorter than the checkpoint interval (10 episodes): its one checkpoint is its last step."""
    out = tmp_path_factory.mktemp("rl") / "short"
    assert main(["train", *QUICK, "--steps", "600", "--out", str(out)]) == 0
    assert [p.name for p in out.glob("checkpoints/step_*.json")] == ["step_0000000600.json"]
    return out


def test_resume_below_the_steps_done_is_refused(short_run, capsys):
    before = (short_run / "learning.csv").read_bytes(), (short_run / "run.json").read_bytes()
    assert main(["train", "--out", str(short_run), "--resume", "--steps", "300"]) == 2
    assert "below the 600 steps" in _one_line(capsys)
    assert ((short_run / "learning.csv").read_bytes(), (short_run / "run.json").read_bytes()) == before


@pytest.mark.parametrize("with_checkpoint", [False, True])
def test_extended_run_is_the_uninterrupted_longer_run(short_run, tmp_path, with_checkpoint, capsys):
    """Extending a finished run gives the uninterrupted longer run: from its last checkpoint, or, without
    one (killed before its first), from the start (as evolve restarts)."""
    import shutil
    ext = tmp_path / "ext"
    if with_checkpoint:
        shutil.copytree(short_run, ext)
    else:
        ext.mkdir()
        for f in short_run.iterdir():
            if f.is_file():
                (ext / f.name).write_bytes(f.read_bytes())
    assert main(["train", "--out", str(ext), "--resume", "--steps", "900"]) == 0
    assert ("no checkpoint yet" in capsys.readouterr().err) != with_checkpoint
    ref = tmp_path / "ref"
    assert main(["train", *QUICK, "--steps", "900", "--out", str(ref)]) == 0
    assert _rows(ext / "learning.csv") == _rows(ref / "learning.csv")
    assert _rows(ext / "eval.csv") == _rows(ref / "eval.csv")
    assert json.loads((ext / "run.json").read_text())["steps_done"] == 900


@pytest.mark.parametrize("algo,algo_settings,message", [
    ("ppo", "n_steps = 120\nbatch_size = 0", "batch_size must be a whole number from 2"),  # SB3's PPO asserts
    ("dqn", "batch_size = 0", "batch_size must be a whole number from 2"),  # SB3's DQN trained silently
    ("dqn", "learning_rate = -1.0", "learning_rate must be in (0, 1]"),
    ("ppo", "learning_rate = 50.0", "learning_rate must be in (0, 1]"),  # trained, then NaN in torch
    ("ppo", "learning_rate = 1e308", "learning_rate must be in (0, 1]"),
    ("ddpg", "action_noise = 100.0", "action_noise must be in [0, 2]"),
    ("dqn", "gamma = 2.0", "gamma must be in (0, 1]"),
    ("ppo", "n_steps = 0", "n_steps must be a whole number from 2"),
    ("ppo", "batch_size = 100000000", "batch_size must be a whole number from 2 to 65536"),  # SB3 warned
    ("ppo", "n_steps = 120\nbatch_size = 200", "batch_size 200 is larger than a rollout (120 steps"),
    ("dqn", "buffer_size = 100\nbatch_size = 200", "batch_size 200 is larger than buffer_size 100"),
    ("dqn", "hidden = [0]", "hidden must list layer sizes"),
    ("dqn", "hidden = [100000, 100000, 100000]", "hidden must list layer sizes"),
    ("dqn", "buffer_size = 1000000000000", "buffer_size must be a whole number from 1 to 10000000"),
])
def test_settings_refused_by_sb3_leave_nothing(tmp_path, capsys, algo, algo_settings, message):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(f"[algo]\n{algo_settings}\n")
    out = tmp_path / "run"
    argv = ["train", "--algo", algo, *QUICK[2:], "--steps", "100", "--config", str(cfg), "--out", str(out)]
    assert main(argv) == 2
    assert message in _one_line(capsys).lower()
    assert not out.exists()


def test_bad_world_parameter_leaves_no_directory(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["train", *QUICK, "--steps", "100", "--param", "sim.physics_hz=nan", "--out", str(out)]) == 2
    _one_line(capsys)
    assert not out.exists()


def test_failed_start_in_an_existing_directory_keeps_its_files(tmp_path, capsys):
    cfg = tmp_path / "bad.toml"
    cfg.write_text("[algo]\nbuffer_size = 1000000000000\n")
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    assert main(["train", *QUICK, "--steps", "100", "--config", str(cfg), "--out", str(out)]) == 2
    _one_line(capsys)
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]


def test_train_into_an_evolution_run_says_another_out(tmp_path, capsys):
    (tmp_path / "stats.csv").write_text("generation\n0\n")
    assert main(["train", *QUICK, "--steps", "100", "--out", str(tmp_path)]) == 2
    assert "give another --out" in _one_line(capsys)
    assert (tmp_path / "stats.csv").read_text() == "generation\n0\n"


def test_export_and_evolve_resume_on_an_rl_run(short_run, tmp_path, capsys):
    out = tmp_path / "net.json"
    assert main(["export", str(short_run), "--out", str(out)]) == 2
    assert "reinforcement-learning policy" in _one_line(capsys)
    assert not out.exists()
    before = (short_run / "run.json").read_bytes()
    assert main(["evolve", "--out", str(short_run), "--resume"]) == 2
    assert "swingbullet train --out" in _one_line(capsys)
    assert (short_run / "run.json").read_bytes() == before


@pytest.mark.parametrize("argv", [
    ["sweep", "--algo", "ga", "--model", "pendulum", "--grid", "GA.crossover_method=uniform", "--seeds", "1",
     "--seed-start", "-5"],
    ["evolve", "--seed", "-5"],
    ["pareto", "--model", "pendulum", "--seed", "-1"],
])
def test_negative_seeds_refused_before_anything_is_written(tmp_path, capsys, argv):
    out = tmp_path / "out"
    assert main([*argv, "--out", str(out)]) == 2
    assert "must be at least 0" in capsys.readouterr().err
    assert not out.exists()


def test_foreign_and_damaged_policies_named_in_one_line(short_run, tmp_path, capsys):
    import zipfile
    stray = tmp_path / "mypolicy.zip"
    stray.write_bytes((short_run / "last.zip").read_bytes())
    assert main(["inspect", str(stray)]) == 2
    assert "is a zip, not a best.json" in _one_line(capsys)
    broken = tmp_path / "broken"
    broken.mkdir()
    for f in ("run.json", "learning.csv", "eval.csv"):
        (broken / f).write_bytes((short_run / f).read_bytes())
    with zipfile.ZipFile(short_run / "best.zip") as src, zipfile.ZipFile(broken / "best.zip", "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            dst.writestr(item, data[:len(data) // 2] if item.filename == "policy.pth" else data)
    assert main(["inspect", str(broken)]) == 2
    err = _one_line(capsys)
    assert "best.zip is corrupt" in err and "policy.pth" in err


@pytest.mark.parametrize("only", [",", ""])
def test_reproduce_only_naming_nothing_is_refused(tmp_path, capsys, only):
    out = tmp_path / "rp"
    assert main(["reproduce", "--quick", "--only", only, "--out", str(out)]) == 2
    assert "names no item" in _one_line(capsys)
    assert not out.exists()


def test_run_json_is_strict_json(short_run):
    """run.json opens in any JSON reader: no NaN / Infinity tokens (an unreached target is null)."""
    def refuse(token):
        raise AssertionError(f"run.json holds the non-JSON token {token}")
    doc = json.loads((short_run / "run.json").read_text(), parse_constant=refuse)
    assert doc["steps_done"] == 600


def test_reproduce_into_another_run_is_refused(tmp_path, capsys):
    """reproduce --out names a directory of its own: an evolution run there is left as it was."""
    run = tmp_path / "evolved"
    run.mkdir()
    (run / "stats.csv").write_text("generation\n0\n")
    assert main(["reproduce", "--only", "models", "--quick", "--out", str(run)]) == 2
    assert "not reproduce's (stats.csv)" in _one_line(capsys)
    assert sorted(p.name for p in run.iterdir()) == ["stats.csv"]


@pytest.fixture(scope="module")
def checkpointed_run(tmp_path_factory):
    """A DQN run with two checkpoints (every 300 steps of 2 s pendulum episodes)."""
    out = tmp_path_factory.mktemp("rl") / "ckpt"
    cfg = out.parent / "ckpt.toml"
    cfg.write_text('[train]\nmodel = "pendulum"\nalgo = "dqn"\nepisode_s = 2.0\nsteps = 900\n'
                   'checkpoint_every = 300\neval_every = 300\n')
    assert main(["train", "--config", str(cfg), "--out", str(out)]) == 0
    assert len(list((out / "checkpoints").glob("step_*.json"))) == 2
    return out


def _copy(run, dest):
    import shutil
    shutil.copytree(run, dest)
    return dest


@pytest.mark.parametrize("victim,damage", [
    ("buffer.pkl", "crafted"), ("buffer.pkl", "empty"), ("json", "brace"), ("zip", "truncated")])
def test_changed_checkpoint_files_are_refused_before_unpickling(checkpointed_run, tmp_path, capsys, victim, damage):
    """A replay buffer that would run code when unpickled is never unpickled; each damage is named in one line."""
    import pickle
    run = _copy(checkpointed_run, tmp_path / "run")
    newest = sorted((run / "checkpoints").glob("step_*.json"))[-1].stem
    path = run / "checkpoints" / f"{newest}.{victim}"
    flag = tmp_path / "PWNED"

    class Crafted:
        def __reduce__(self):
            return (open, (str(flag), "w"))
    if damage == "crafted":
        path.write_bytes(pickle.dumps(Crafted()))
    elif damage == "empty":
        path.write_bytes(b"")
    elif damage == "brace":
        path.write_text("{")
    else:
        path.write_bytes(path.read_bytes()[:100])
    before = (run / "learning.csv").read_bytes()
    assert main(["train", "--out", str(run), "--resume", "--steps", "1200"]) == 2
    err = _one_line(capsys)
    assert path.name in err and "remove checkpoints/" in err and "to resume from the checkpoint before it" in err
    assert not flag.exists()
    assert (run / "learning.csv").read_bytes() == before


def test_removing_a_damaged_checkpoint_resumes_from_the_one_before(checkpointed_run, tmp_path):
    """The advice works: without the newest checkpoint the run resumes from the one before, exactly."""
    run = _copy(checkpointed_run, tmp_path / "run")
    states = sorted((run / "checkpoints").glob("step_*.json"))
    for f in (run / "checkpoints").glob(states[-1].stem + ".*"):
        f.unlink()
    assert main(["train", "--out", str(run), "--resume", "--steps", "900"]) == 0
    assert _rows(run / "learning.csv") == _rows(checkpointed_run / "learning.csv")
    assert _rows(run / "eval.csv") == _rows(checkpointed_run / "eval.csv")


def test_a_checkpoint_the_run_never_recorded_is_ignored(checkpointed_run, tmp_path):
    """Killed between writing a checkpoint and recording it in run.json: that checkpoint never counted."""
    run = _copy(checkpointed_run, tmp_path / "run")
    doc = json.loads((run / "run.json").read_text())
    newest = sorted(doc["checkpoints"])[-1]
    del doc["checkpoints"][newest]
    (run / "run.json").write_text(json.dumps(doc))
    assert main(["train", "--out", str(run), "--resume", "--steps", "900"]) == 0
    assert _rows(run / "learning.csv") == _rows(checkpointed_run / "learning.csv")


def test_commands_do_not_write_into_each_others_directories(tmp_path, capsys):
    """simulate into an evolve run, evolve or train into simulate's results: refused, nothing changed."""
    from tests.evolution_helpers import tiny_config
    sim = tmp_path / "sim"
    assert main(["simulate", "--model", "pendulum", "--duration", "1", "--out", str(sim)]) == 0
    capsys.readouterr()
    before = sorted(p.name for p in sim.iterdir())
    cfg = tiny_config(tmp_path)
    assert main(["evolve", "--config", str(cfg), "--workers", "1", "--generations", "1", "--out", str(sim)]) == 2
    assert "holds another command's results (trajectory.csv" in _one_line(capsys)
    assert main(["train", *QUICK, "--steps", "120", "--out", str(sim)]) == 2
    assert "holds another command's results (trajectory.csv" in _one_line(capsys)
    assert sorted(p.name for p in sim.iterdir()) == before
    run = tmp_path / "run"
    run.mkdir()
    (run / "stats.csv").write_text("generation\n0\n")
    assert main(["simulate", "--model", "pendulum", "--duration", "1", "--overwrite", "--out", str(run)]) == 2
    assert "holds another command's run (stats.csv)" in _one_line(capsys)
    assert sorted(p.name for p in run.iterdir()) == ["stats.csv"]


def test_resume_accepts_the_flags_the_run_was_started_with(short_run, tmp_path, capsys):
    run = _copy(short_run, tmp_path / "run")
    assert main(["train", *QUICK, "--steps", "600", "--out", str(run), "--resume"]) == 0
    capsys.readouterr()
    assert main(["train", *QUICK, "--seed", "2", "--out", str(run), "--resume"]) == 2
    err = _one_line(capsys)
    assert "these differ from it: --seed (seed: 2, the run's: 1)" in err and "only --steps and --workers" in err


def test_steps_and_workers_bounds_name_only_what_train_has(tmp_path, capsys):
    assert main(["train", *QUICK, "--steps", str(10**13), "--out", str(tmp_path / "a")]) == 2
    assert "--steps must be at most 1,000,000,000" in _one_line(capsys)
    assert main(["train", *QUICK, "--workers", "1000", "--out", str(tmp_path / "b")]) == 2
    err = _one_line(capsys)
    assert "give 1 to" in err and "--cluster" not in err
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


@pytest.mark.parametrize("existing", [False, True])
def test_training_that_diverges_is_one_line_and_leaves_no_half_run(tmp_path, capsys, monkeypatch, existing):
    """A learning rate inside the bounds can still blow the networks up: torch then fails inside SB3 with a
    many-line message about NaN distributions. One line instead, and a new run's files removed (resuming
    it would diverge again); a user's own files in --out stay."""
    import stable_baselines3
    import torch as th

    def diverge(self, *args, **kwargs):
        with th.no_grad():
            for p in self.policy.parameters():
                p.fill_(float("nan"))
        raise ValueError("Expected parameter loc (Tensor of shape (64, 1)) ... found invalid values: tensor([[nan]])")

    monkeypatch.setattr(stable_baselines3.DQN, "learn", diverge)
    out = tmp_path / "run"
    if existing:
        out.mkdir()
        (out / "notes.txt").write_text("keep me")
    assert main(["train", *QUICK, "--steps", "100", "--out", str(out)]) == 2
    line = _one_line(capsys)
    assert "training diverged at step 0" in line and "lower [algo] learning_rate" in line
    if existing:
        assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]
    else:
        assert not out.exists()


def test_an_error_with_finite_weights_is_not_called_divergence(tmp_path, capsys, monkeypatch):
    import stable_baselines3

    def fail(self, *args, **kwargs):
        raise ValueError("something else")

    monkeypatch.setattr(stable_baselines3.DQN, "learn", fail)
    assert main(["train", *QUICK, "--steps", "100", "--out", str(tmp_path / "run")]) == 2
    assert "diverged" not in _one_line(capsys)
