"""Hostile-user review, third round: each bad input is one line, exit 2, nothing written; workers die with
their command; the Python API and the gym env refuse bad values in one UserError.

Every test here failed on the code before its fix (a traceback, exit 0, a silent wrong run, or a process left).
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from swingbullet.cli import build_parser
from swingbullet.errors import UserError
from swingbullet.sweep.grid import set_value

from evolution_helpers import tiny_config, tiny_neat_run
from hardening_helpers import ROOT, one_line_failure, snapshot

# --- finding 1: sweep checks every cell's world parameters before anything is written ----------------

_SWEEP = ["--workers", "1", "--generations", "1", "--seeds", "1", "--grid", "GA.crossover_method=uniform,average"]


@pytest.mark.parametrize("extra, match", [
    (["--set", "swingbullet.params=pendulum.mass=-1"], "pendulum.mass must be positive"),
    (["--grid", "swingbullet.params=pendulum.mass=60,pendulum.mass=-1"], "pendulum.mass must be positive"),
    (["--set", "swingbullet.params=bogus=1"], "unknown parameter 'bogus'"),
    (["--set", "swingbullet.params=sim.physics_hz=7"], "physics_hz"),
])
def test_sweep_checks_world_parameters_of_every_cell_up_front(extra, match, tmp_path, capsys):
    cfg = tiny_config(tmp_path, "ga_pendulum.ini", generations=1)
    out = tmp_path / "w2"
    line = one_line_failure(capsys, ["sweep", "--config", str(cfg), *_SWEEP, *extra, "--out", str(out)], match=match)
    assert line.count("cell ") == 1, line  # names the cell
    assert not out.exists()  # nothing written: the corrected command is not blocked


def test_sweep_checks_the_base_configs_params_line(tmp_path, capsys):
    cfg = tiny_config(tmp_path, "ga_pendulum.ini", generations=1)
    cfg.write_text(set_value(cfg.read_text(), "swingbullet.params", "pendulum.mass=-1"))
    out = tmp_path / "w3"
    one_line_failure(capsys, ["sweep", "--config", str(cfg), *_SWEEP, "--out", str(out)],
                     match="pendulum.mass must be positive")
    assert not out.exists()


# --- finding 2: TOML booleans are no numbers; a file's value is checked even when a flag overrides it --

@pytest.mark.parametrize("toml, flags, match", [
    ("[pendulum]\nmass = true\n", [], "pendulum.mass must be a number, got true"),
    ("[sim]\nphysics_hz = true\n", [], "sim.physics_hz must be a number, got true"),
    ("[sim]\nsolver_iterations = false\n", [], "solver_iterations must be a whole number, got false"),
    ('[sim]\nduration = "abc"\n', ["--duration", "1"], "sim.duration"),
    ("[sim]\ntheta0_deg = 1000\n", ["--theta0", "5"], "theta0_deg"),
])
def test_config_file_values_are_checked(toml, flags, match, tmp_path, capsys):
    path = tmp_path / "p.toml"
    path.write_text(toml)
    out = tmp_path / "o"
    line = one_line_failure(capsys, ["simulate", "--model", "pendulum", "--config", str(path), *flags,
                                     "--out", str(out)], match=match)
    assert "1/60" not in line
    assert not out.exists()


def test_a_toml_boolean_is_still_a_boolean(tmp_path):
    from swingbullet.params import load_params
    path = tmp_path / "p.toml"
    path.write_text("[sim]\nragdoll = true\nduration = 2\n")
    p = load_params("pendulum", path, {"sim.duration": "1"})
    assert p.sim.ragdoll is True and p.sim.duration == 1.0


# --- finding 3: negative numbers in exponent / inf / nan notation are values, for every option --------

def test_negative_exponent_numbers_parse(tmp_path, capsys):
    out = str(tmp_path / "s")
    args = build_parser().parse_args(["simulate", "--model", "pendulum", "--theta0", "-1e1", "--out", out])
    assert args.theta0 == -10.0
    one_line_failure(capsys, ["simulate", "--model", "pendulum", "--theta0", "-1e3", "--out", out],
                     match="at least -180")
    for v in ("-inf", "-nan", "-Infinity"):
        one_line_failure(capsys, ["simulate", "--model", "pendulum", "--theta0", v, "--out", out], match="finite")
    assert not (tmp_path / "s").exists()


def _options(parser: argparse.ArgumentParser, prefix: list[str]):
    """(argv prefix, option string) of every option taking one value, in every sub-command."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _options(sub, prefix + [name])
        elif action.option_strings and action.nargs in (None, "?", "+", "*") and action.type not in (None, str) \
                and not isinstance(action, (argparse._StoreTrueAction, argparse._StoreFalseAction)):
            yield prefix, action.option_strings[-1]


def test_every_typed_option_takes_a_negative_exponent(capsys):
    found = list(_options(build_parser(), []))
    assert len(found) > 20 and (["simulate"], "--theta0") in found
    for prefix, opt in found:
        for value in ("-1e1", "-inf"):
            try:
                build_parser().parse_args(prefix + [opt, value])
            except SystemExit:
                pass
            err = capsys.readouterr().err
            assert "expected one argument" not in err and "expected at least one" not in err, (prefix, opt, err)


# --- finding 4: worker processes end with their command, even after kill -9 --------------------------

def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(d.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"  # a zombie has exited (nobody reaped it yet)


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads the process table from /proc (Linux)")
def test_workers_exit_when_the_command_is_killed(tmp_path):
    cfg = tiny_config(tmp_path, generations=400)  # NEAT: one genome per job, so both workers start
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen([sys.executable, "-m", "swingbullet", "evolve", "--config", str(cfg), "--workers", "2",
                             "--out", str(tmp_path / "kw")], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    kids: list[int] = []
    try:
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline and proc.poll() is None and len(_children(proc.pid)) < 3:
            time.sleep(0.5)  # until the 2 workers and the resource tracker run
        kids = _children(proc.pid)
        assert proc.poll() is None and len(kids) >= 3, kids
        proc.send_signal(signal.SIGKILL)
        proc.wait(30)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and any(_alive(k) for k in kids):
            time.sleep(0.25)
        assert not [k for k in kids if _alive(k)], "worker processes outlived the killed command"
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(30)
        for k in kids:
            if _alive(k):
                os.kill(k, signal.SIGKILL)


# --- finding 5: the Python API's controller and the gym env refuse bad values ------------------------

@pytest.fixture(scope="module")
def run(tmp_path_factory):
    import swingbullet as sb
    return sb.load_run(tiny_neat_run(tmp_path_factory.mktemp("r3"), generations=1))


@pytest.mark.parametrize("obs, match", [
    ([0.0], "takes 4 observation values"), ([0.0] * 10, "takes 4 observation values"),
    ([math.nan] * 4, "must be finite"), ([0.0, math.inf, 0.0, 0.0], "must be finite"),
    ("abc", "takes 4 observation values"),
])
def test_best_controller_refuses_a_bad_observation(run, obs, match):
    ctrl = run.best_controller()
    with pytest.raises(UserError, match=match) as err:
        ctrl.act(obs)
    assert "theta_dot" in str(err.value)  # names the inputs
    assert np.asarray(ctrl.act([0.1, 0.0, 0.0, 0.0])).shape == (1,)


def test_gym_env_refuses_bad_weights_actions_and_step_before_reset():
    import gymnasium
    import swingbullet.envs  # noqa: F401  (registers the ids)
    with pytest.raises(UserError, match=r"unknown fitness weight 'W_bogus' \(known: A, B"):
        gymnasium.make("swingbullet/Pendulum-v0", weights={"W_bogus": 1})
    env = gymnasium.make("swingbullet/Pendulum-v0", episode_s=1.0)
    try:
        with pytest.raises((RuntimeError, gymnasium.error.ResetNeeded), match="reset"):
            env.unwrapped.step(np.array([0.0]))
        env.reset(seed=0)
        for bad in (np.array([math.nan]), np.array([math.inf]), np.array([0.0, 0.0])):
            with pytest.raises(UserError, match="finite value"):
                env.step(bad)
        obs, reward, *_ = env.step(np.array([0.5]))
        assert np.isfinite(obs).all() and math.isfinite(reward)
    finally:
        env.close()


# --- finding 6: the scipy models bound angles as simulate does -------------------------------------

@pytest.mark.parametrize("value", ["1e9", "-181"])
def test_model_angles_are_bounded(value, tmp_path, capsys):
    out = tmp_path / "m1"
    one_line_failure(capsys, ["model", "damped_pendulum", "--out", str(out), "--param", f"theta0_deg={value}"],
                     match="within +-180 deg")
    assert not out.exists()


def test_model_angle_at_the_bound_runs(tmp_path, capsys):
    from swingbullet.cli import main
    assert main(["model", "damped_pendulum", "--out", str(tmp_path / "m"), "--param", "theta0_deg=-180",
                 "--param", "duration=1"]) == 0


# --- finding 7: examples/api_tour.py run again is one line, exit 2 ---------------------------------

def test_api_tour_twice_is_one_line(tmp_path):
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "run.json").write_text("{}")
    before = snapshot(tmp_path)
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    res = subprocess.run([sys.executable, str(ROOT / "examples" / "api_tour.py"), "--out", str(tmp_path)],
                         capture_output=True, text=True, env=env, timeout=600)
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert res.returncode == 2 and len(lines) == 1 and "Traceback" not in res.stderr, res.stderr
    assert "already exists" in lines[0] and "another --out" in lines[0]
    assert snapshot(tmp_path) == before
