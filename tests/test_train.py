"""swingbullet train: outputs, resume, bad input, the missing-extra message."""

from __future__ import annotations

import csv
import json
import sys

import pytest

from swingbullet.cli import main

QUICK = ["--model", "seated", "--episode", "2", "--steps", "2000"]


def _rows(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def dqn_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("rl") / "dqn"
    assert main(["train", "--algo", "dqn", *QUICK, "--out", str(out)]) == 0
    return out


def test_dqn_run_writes_its_outputs(dqn_run):
    for name in ("run.json", "learning.csv", "eval.csv", "learning.png", "best.zip", "last.zip"):
        assert (dqn_run / name).is_file(), name
    doc = json.loads((dqn_run / "run.json").read_text())
    assert doc["complete"] and doc["algo"] == "dqn" and doc["action_type"] == "discrete"
    assert doc["action_names"] == ["leg_forwards", "leg_backwards", "torso_forwards", "torso_backwards", "nothing"]
    assert doc["hyperparameters"]["gamma"] == 0.97 and doc["hyperparameters"]["hidden"] == [100]
    rows = _rows(dqn_run / "learning.csv")
    assert len(rows) == 16 and rows[-1]["steps"] == "1920"  # 120-step episodes
    header = list(rows[0])
    terms = header[header.index("return") + 1:header.index("amplitude_deg")]
    assert {"amplitude", "model_effort", "metabolic"} <= set(terms)
    for r in rows:  # the return is the sum of the preset's terms
        total = sum(float(r[k]) for k in terms)
        assert float(r["return"]) == pytest.approx(total, rel=1e-8, abs=1e-9)
    assert list(dqn_run.glob("checkpoints/step_*.zip"))


def test_dqn_resume_continues_exactly(dqn_run, tmp_path):
    """Resumed from its checkpoint at step 1200, the run gives the rows of an uninterrupted run."""
    assert main(["train", "--out", str(dqn_run), "--resume", "--steps", "3000"]) == 0
    ref = tmp_path / "ref"
    assert main(["train", "--algo", "dqn", *QUICK[:-1], "3000", "--out", str(ref)]) == 0
    a, b = _rows(dqn_run / "learning.csv"), _rows(ref / "learning.csv")
    assert len(a) == len(b) == 25
    drop = lambda rows: [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]  # noqa: E731
    assert drop(a) == drop(b)
    assert json.loads((dqn_run / "run.json").read_text())["steps_done"] == 3000
    raw = (dqn_run / "learning.csv").read_bytes()  # the kept rows keep the csv module's line ends
    assert raw.count(b"\r\n") == raw.count(b"\n") == 26


def test_ppo_resume_continues_exactly(tmp_path):
    """PPO rollouts of a whole number of episodes (n_steps 240, 120-step episodes): every rollout starts an
    episode, so the finished run's last checkpoint (step 1440) is at a boundary and the run extended from it
    gives the uninterrupted run's rows."""
    cfg = tmp_path / "ppo.toml"
    cfg.write_text("[algo]\nn_steps = 240\nbatch_size = 60\n")
    run, ref = tmp_path / "run", tmp_path / "ref"
    assert main(["train", "--algo", "ppo", "--config", str(cfg), *QUICK[:-1], "1440", "--out", str(run)]) == 0
    state = json.loads(sorted((run / "checkpoints").glob("step_*.json"))[-1].read_text())
    assert state["steps"] == 1440 and state["boundary"]
    assert main(["train", "--out", str(run), "--resume", "--steps", "2400"]) == 0
    assert main(["train", "--algo", "ppo", "--config", str(cfg), *QUICK[:-1], "2400", "--out", str(ref)]) == 0
    drop = lambda rows: [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]  # noqa: E731
    a, b = _rows(run / "learning.csv"), _rows(ref / "learning.csv")
    assert len(a) == len(b) == 20 and drop(a) == drop(b)
    assert drop(_rows(run / "eval.csv")) == drop(_rows(ref / "eval.csv"))


def test_ppo_run_writes_its_outputs(tmp_path):
    out = tmp_path / "ppo"
    assert main(["train", "--algo", "ppo", *QUICK, "--workers", "2", "--out", str(out)]) == 0
    doc = json.loads((out / "run.json").read_text())
    assert doc["action_type"] == "continuous" and doc["config"]["workers"] == 2
    assert len(_rows(out / "learning.csv")) >= 16
    assert (out / "last.zip").is_file() and (out / "learning.png").is_file()


def test_phase_obs_run_replays_its_evaluation(tmp_path):
    """--phase-obs: the policy sees the phase in training and in replay, which repeats best.zip's evaluation."""
    out = tmp_path / "ppo"
    assert main(["train", "--algo", "ppo", "--model", "standing", "--actions", "discrete", "--fitness", "eq73",
                 "--phase-obs", "--episode", "2", "--theta0", "10", "--steps", "480", "--out", str(out)]) == 0
    doc = json.loads((out / "run.json").read_text())
    assert doc["config"]["phase_obs"] is True and doc["observation_names"][-2:] == ["phase_cos", "phase_sin"]
    assert main(["replay", str(out), "--out", str(tmp_path / "r")]) == 0
    summ = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert doc["best"]["return"] != 0
    assert summ["fitness_replayed"]["total"] == pytest.approx(doc["best"]["return"], rel=1e-12)
    assert main(["train", "--out", str(out), "--resume", "--theta0", "5"]) == 2  # the run started from 10 deg


@pytest.mark.parametrize("argv,message", [
    (["--algo", "a2c"], "unknown algorithm 'a2c'"),
    (["--algo", "dqn", "--actions", "continuous"], "dqn needs a discrete action space"),
    (["--algo", "sac", "--actions", "discrete"], "sac needs a continuous action space"),
    (["--algo", "ppo", "--steps", "0"], "argument --steps: must be at least 1"),
    (["--algo", "ppo", "--seed", "-1"], "argument --seed: must be at least 0"),
    (["--algo", "ppo", "--action-repeat", "100000"], "holds each action longer than the episode"),
    (["--algo", "ppo", "--fitness", "nope"], "unknown fitness preset"),
    (["--algo", "ppo", "--param", "sim.nope=1"], "unknown parameter"),
    (["--algo", "ppo", "--config", "ACT"], "activation 'sigmoid': choose one of"),
])
def test_bad_input_one_line_exit_2(tmp_path, capsys, argv, message):
    out = tmp_path / "run"
    if "ACT" in argv:
        (tmp_path / "act.toml").write_text('[algo]\nactivation = "sigmoid"\n')
        argv = [str(tmp_path / "act.toml") if a == "ACT" else a for a in argv]
    assert main(["train", *argv, "--episode", "1", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1
    assert not (out / "run.json").exists()


def test_resume_on_a_non_rl_directory(tmp_path, capsys):
    (tmp_path / "stats.csv").write_text("generation\n0\n")
    assert main(["train", "--out", str(tmp_path), "--resume"]) == 2
    err = capsys.readouterr().err.strip()
    assert "is an evolution run" in err and len(err.splitlines()) == 1
    assert (tmp_path / "stats.csv").read_text() == "generation\n0\n"


def test_existing_run_is_not_overwritten(dqn_run, capsys):
    before = (dqn_run / "learning.csv").read_text()
    assert main(["train", "--algo", "dqn", *QUICK, "--out", str(dqn_run)]) == 2
    assert "already holds a run" in capsys.readouterr().err
    assert (dqn_run / "learning.csv").read_text() == before


def test_policy_from_another_model_or_version_refused(dqn_run, tmp_path, capsys):
    import shutil
    import zipfile
    from swingbullet.errors import UserError
    from swingbullet.rl.rundir import load_policy
    model, doc = load_policy(dqn_run, "best")
    assert doc["model"] == "seated"
    other = tmp_path / "other"
    shutil.copytree(dqn_run, other)
    doc["config"]["model"] = "pendulum"  # a seated policy in a pendulum run
    (other / "run.json").write_text(json.dumps(doc))
    with pytest.raises(UserError, match="does not fit the pendulum model"):
        load_policy(other, "best")
    old = tmp_path / "old"
    shutil.copytree(dqn_run, old)
    with zipfile.ZipFile(dqn_run / "best.zip") as src, zipfile.ZipFile(old / "best.zip", "w") as dst:
        for item in src.namelist():
            data = src.read(item)
            if item == "system_info.txt":
                data = data.replace(b"Stable-Baselines3: 2.", b"Stable-Baselines3: 1.")
            dst.writestr(item, data)
    with pytest.raises(UserError, match="install stable-baselines3=="):
        load_policy(old, "best")
    for run, message in ((other, "does not fit the pendulum model"), (old, "install stable-baselines3==")):
        assert main(["replay", str(run), "--out", str(tmp_path / "r")]) == 2  # the command line: one line, exit 2
        err = capsys.readouterr().err.strip()
        assert message in err and len(err.splitlines()) == 1 and not (tmp_path / "r").exists()
    assert "q_net.q_net.0.weight is (100, 6) in the file, (100, 4) in the network" in str(
        pytest.raises(UserError, load_policy, other, "best").value)
    # --resume with a checkpoint from another SB3 version, or of another model: refused, nothing changed
    ckpt = sorted(old.glob("checkpoints/step_*.zip"))[-1]
    with zipfile.ZipFile(dqn_run / "checkpoints" / ckpt.name) as src, zipfile.ZipFile(ckpt, "w") as dst:
        for item in src.namelist():
            data = src.read(item)
            dst.writestr(item, data.replace(b"Stable-Baselines3: 2.", b"Stable-Baselines3: 1.")
                         if item == "system_info.txt" else data)
    _reseal(ckpt)  # as if that SB3 had written it: its hashes are the run's own
    for run, message in ((old, "install stable-baselines3==1."), (other, "does not fit the run's pendulum environment")):
        before = {f.name: f.read_bytes() for f in run.iterdir() if f.is_file()}
        assert main(["train", "--out", str(run), "--resume", "--steps", "4000"]) == 2
        err = capsys.readouterr().err.strip()
        assert message in err and len(err.splitlines()) == 1, err
        assert {f.name: f.read_bytes() for f in run.iterdir() if f.is_file()} == before


def _reseal(zip_path):
    """Record a replaced checkpoint zip's SHA-256 in its state file, and the state file's in run.json."""
    from swingbullet.rl.checkpoints import sha256
    state_path = zip_path.with_suffix(".json")
    state = json.loads(state_path.read_text())
    state["files"][zip_path.name] = sha256(zip_path)
    state_path.write_text(json.dumps(state))
    run_json = zip_path.parent.parent / "run.json"
    doc = json.loads(run_json.read_text())
    doc["checkpoints"][state_path.name] = sha256(state_path)
    run_json.write_text(json.dumps(doc))


def test_without_the_rl_extra(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # import fails as if not installed
    assert main(["train", "--algo", "dqn", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith("install the rl extra: pip install -e '.[rl]'") and len(err.splitlines()) == 1


def test_inspect_replay_compare_accept_an_rl_run(dqn_run, tmp_path, capsys):
    from tests.evolution_helpers import evolve, tiny_config
    assert main(["inspect", str(dqn_run)]) == 0
    text = capsys.readouterr().out
    assert "algorithm dqn" in text and "leg_forwards" in text and "q_net.q_net.0.weight" in text
    assert main(["inspect", str(dqn_run), "--draw", str(tmp_path / "n.png")]) == 2
    best = json.loads((dqn_run / "run.json").read_text())["best"]
    out = tmp_path / "replay"
    assert main(["replay", str(dqn_run), "--out", str(out)]) == 0
    summ = json.loads((out / "summary.json").read_text())
    # the deterministic replay is the evaluation episode that made best.zip
    assert summ["fitness_replayed"]["total"] == pytest.approx(best["return"], rel=1e-12)
    for name in ("pump_phase.png", "action_map.png", "amplitude.png", "trajectory.csv"):
        assert (out / name).is_file()
    assert main(["replay", str(dqn_run / "last.zip"), "--out", str(tmp_path / "last")]) == 0
    neat = tmp_path / "neat"
    cfg = tiny_config(tmp_path, "neat_seated.ini", generations=1, episode=2.0)
    assert evolve("--config", str(cfg), "--workers", "1", "--out", str(neat)) == 0
    capsys.readouterr()
    assert main(["compare", str(neat), str(dqn_run), "--out", str(tmp_path / "cmp")]) == 0
    table = capsys.readouterr().out
    assert "dqn" in table and "neat" in table
    rows = _rows(tmp_path / "cmp" / "compare.csv")
    assert [r["algo"] for r in rows] == ["neat", "dqn"]
    assert float(rows[1]["fitness_replayed"]) == pytest.approx(best["return"], rel=1e-12)
    _compare_table(neat, dqn_run, tmp_path, capsys)


def _tool(name):
    import importlib.util
    from pathlib import Path
    spec = importlib.util.spec_from_file_location(name, Path(__file__).resolve().parents[1] / "tools" / f"{name}.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    return tool


def test_rl_eval_tool(dqn_run, capsys):
    """tools/rl_eval.py: the deterministic episode is the evaluation that made best.zip; sampling repeats."""
    tool = _tool("rl_eval")
    best = json.loads((dqn_run / "run.json").read_text())["best"]
    rows = tool.run_episodes(dqn_run, "best", False, 1, 1)
    assert rows[0]["return"] == pytest.approx(best["return"], rel=1e-12)
    a, b = (tool.run_episodes(dqn_run, "best", True, 4, 2) for _ in range(2))
    assert a == b
    assert tool.main([str(dqn_run), "--stochastic", "--episodes", "2"]) == 0
    assert len(capsys.readouterr().out.strip().splitlines()) == 2
    assert tool.main([str(dqn_run), "--episodes", "0"]) == 2
    assert "--episodes must be at least 1" in capsys.readouterr().err


def _compare_table(neat, dqn_run, tmp_path, capsys):
    """tools/compare_table.py: one markdown row per run, budgets from stats.csv / run.json."""
    tool = _tool("compare_table")
    assert tool.main([str(neat), str(dqn_run), "--duration", "3", "--csv", str(tmp_path / "t.csv")]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 4 and lines[0].startswith("| run | algo | model | budget, simulated s")
    rows = _rows(tmp_path / "t.csv")
    assert [r["algo"] for r in rows] == ["neat", "dqn"]
    stats = _rows(neat / "stats.csv")
    assert float(rows[0]["budget_s"]) == pytest.approx(int(stats[-1]["evaluations"]) * 2.0)  # a running total
    done = json.loads((dqn_run / "run.json").read_text())["steps_done"]
    assert float(rows[1]["budget_s"]) == pytest.approx(done / 60)  # steps of 1/60 s
    evals = _rows(dqn_run / "eval.csv")
    assert float(rows[1]["amplitude_deg"]) > 0 and len(evals) >= 1
    assert tool.main([str(dqn_run), "--duration", "3", "--actions"]) == 0
    out = capsys.readouterr().out
    assert f"| {dqn_run.name} (dqn seated) | hip |" in out and f"| {dqn_run.name} (dqn seated) | knee |" in out
    import types
    import numpy as np
    rec = types.SimpleNamespace(joint_names=("a", "b"), action=np.array([[-1.0, 0.95], [-0.95, 1.0], [0.1, 1.0],
                                                                         [0.5, 0.0], [9.0, 9.0]]))
    hist = tool.action_histogram(rec)  # the last row (a repeat) is left out
    assert hist["a"]["low"] == 0.5 and hist["a"]["high"] == 0.0 and hist["b"]["high"] == 0.75
    assert hist["a"]["counts"] == [2, 0, 0, 0, 0, 1, 0, 1, 0, 0] and hist["a"]["mean"] == pytest.approx(-0.3375)
    sampled = []
    for _ in range(2):  # a sampled replay repeats with its seed
        assert tool.main([str(dqn_run), "--duration", "3", "--sample", "3"]) == 0
        sampled.append(capsys.readouterr().out.strip().splitlines()[-1])
    assert sampled[0] == sampled[1] and "sampled (seed 3)" in sampled[0]
    assert tool.main([str(tmp_path / "nothing")]) == 2
    err = capsys.readouterr().err.strip()
    assert "not found" in err and len(err.splitlines()) == 1


def test_locked_directory_refused(tmp_path, capsys):
    from swingbullet.rundir import DirLock
    out = tmp_path / "busy"
    out.mkdir()
    with DirLock(out):
        assert main(["train", "--algo", "ppo", "--episode", "1", "--steps", "10", "--out", str(out)]) == 2
    assert "in use by another swingbullet process" in capsys.readouterr().err
    assert not (out / "run.json").exists()


def test_example_configs_are_valid():
    """examples/rl/*.toml (the README's runs) load and pass the checks; they decide every 0.1 s (DDPG every 0.3 s)."""
    from pathlib import Path
    from swingbullet.rl.config import check, load_config
    paths = sorted((Path(__file__).resolve().parents[1] / "examples" / "rl").glob("*.toml"))
    assert len(paths) == 6
    for path in paths:
        cfg = check(load_config(path))
        assert cfg.action_repeat == (18 if cfg.algo == "ddpg" else 6) and cfg.episode_s == 60.0, path.name


@pytest.mark.parametrize("algo", ["dqn"])
def test_train_writes_nothing_in_the_temp_dir(tmp_path, monkeypatch, algo):
    """A new and a resumed run leave nothing in tempfile.gettempdir() (SB3's default logger made an empty
    SB3-<date> directory there at every learn call)."""
    import tempfile
    import torch._dynamo  # noqa: F401  torch's one per-user cache dir (torchinductor_<user>) is made on this import
    tmp = tmp_path / "tmpdir"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    assert tempfile.gettempdir() == str(tmp)
    cfg = tmp_path / "c.toml"
    cfg.write_text("[train]\ncheckpoint_every = 120\neval_every = 120\n" +
                   ("[algo]\nn_steps = 120\nbatch_size = 60\n" if algo == "ppo" else ""))
    out = tmp_path / "run"
    assert main(["train", "--algo", algo, "--config", str(cfg), "--model", "seated", "--episode", "2",
                 "--steps", "240", "--out", str(out)]) == 0
    assert main(["train", "--out", str(out), "--resume", "--steps", "360"]) == 0
    assert json.loads((out / "run.json").read_text())["steps_done"] == 360
    assert sorted(p.name for p in tmp.iterdir()) == []


def test_short_ppo_run_records_its_rollout_and_can_be_extended(tmp_path, capsys):
    """PPO trains whole rollouts: --steps 256 with 1024-step rollouts trains 1024 steps, says so, and run.json
    records 1024; the finished run has a checkpoint, so --resume --steps 2048 continues from it, not from 0."""
    run = tmp_path / "run"
    assert main(["train", "--algo", "ppo", "--model", "pendulum", "--episode", "1", "--steps", "256",
                 "--out", str(run)]) == 0
    assert "whole rollouts of 1024 steps: 256 more steps asked for, 1024 will be trained" in capsys.readouterr().err
    doc = json.loads((run / "run.json").read_text())
    assert doc["steps_done"] == doc["last"]["steps"] == 1024
    assert [p.name for p in (run / "checkpoints").glob("step_*.json")] == ["step_0000001024.json"]
    assert main(["train", "--out", str(run), "--resume", "--steps", "2048"]) == 0
    err = capsys.readouterr().err
    assert "no checkpoint yet" not in err and "fell mid-episode" in err  # 1024 is not a whole number of episodes
    assert json.loads((run / "run.json").read_text())["steps_done"] == 2048
    assert main(["train", "--out", str(run), "--resume", "--steps", "1500"]) == 2  # below the 2048 trained
