"""The Gymnasium environments: env checker, return = preset fitness, determinism, recording fidelity."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium", reason="needs the rl extra (pip install -e '.[test,rl]', as CI installs)")

from gymnasium.utils.env_checker import check_env  # noqa: E402  (after the skip: gymnasium is the rl extra's)

import swingbullet.envs  # noqa: E402, F401  (registers the ids; imports gymnasium)
from swingbullet.envs import ENV_IDS  # noqa: E402
from swingbullet.episode import run_episode  # noqa: E402
from swingbullet.errors import UserError  # noqa: E402
from swingbullet.evolution import fitness as F  # noqa: E402


def _make(model, **kw):
    return gymnasium.make(ENV_IDS[model], **kw).unwrapped


@pytest.mark.parametrize("model", sorted(ENV_IDS))
@pytest.mark.parametrize("action_type", ["continuous", "discrete"])
def test_check_env_clean(model, action_type):
    env = gymnasium.make(ENV_IDS[model], episode_s=1.0, action_type=action_type, render_mode="rgb_array")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped, skip_render_check=True)  # it would open every render mode; "human" needs a display
    assert [str(w.message) for w in caught] == []
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8 and frame.std() > 0
    env.close()


def _random_episode(env, seed):
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    ret, done, infos = 0.0, False, []
    while not done:
        _, r, term, trunc, info = env.step(env.action_space.sample() if env.action_type == "continuous"
                                           else int(rng.integers(env.action_space.n)))
        ret += r
        infos.append(info)
        done = term or trunc
    return ret, infos


@pytest.mark.parametrize("model,action_type", [("standing", "continuous"), ("seated", "discrete"),
                                               ("pendulum", "discrete")])
@pytest.mark.parametrize("preset", sorted(F.PRESETS))
def test_return_equals_preset_fitness(model, action_type, preset):
    env = _make(model, episode_s=4.0, theta0_deg=8.0, fitness=preset, action_type=action_type)
    env.action_space.seed(3)
    ret, infos = _random_episode(env, 3)
    ref = F.evaluate(preset, env.recording(), env.weights)
    assert ret == pytest.approx(ref.total, rel=1e-9, abs=1e-12)
    assert infos[-1]["terms"] == pytest.approx(ref.terms, rel=1e-9, abs=1e-12)
    assert sum(infos[-1]["terms"].values()) == pytest.approx(ret, rel=1e-9, abs=1e-12)
    assert math.degrees(F.amplitude(env.recording(), env.weights)) == pytest.approx(infos[-1]["amplitude_deg"])
    env.close()


@pytest.mark.parametrize("preset", ["eq71", "eq74", "effort"])
def test_return_so_far_is_prefix_fitness(preset):
    """After every step the return so far is the preset's fitness of the episode cut there."""
    env = _make("standing", episode_s=3.0, fitness=preset, reward_interval=7)
    env.reset(seed=0)
    env.action_space.seed(0)
    ret = 0.0
    for k in range(1, env.max_steps + 1):
        _, r, _, _, info = env.step(env.action_space.sample())
        ret += r
        if k % 17 == 0 or k == env.max_steps:
            ref = F.evaluate(preset, env.recording(), env.weights).total
            if preset != "effort" or k % 7 == 0 or k == env.max_steps:
                assert ret == pytest.approx(ref, rel=1e-9, abs=1e-12), k
            else:  # between evaluations the generic preset's reward waits
                assert ret == pytest.approx(info["fitness"], rel=1e-12)
    env.close()


def test_recording_matches_run_episode():
    """The env records exactly what run_episode records for the same actions."""
    rng = np.random.default_rng(1)
    env = _make("seated", episode_s=2.0, action_type="discrete")
    env.reset(seed=0)
    seq = [int(x) for x in rng.integers(5, size=env.max_steps)]
    for a in seq:
        env.step(a)
    rec = env.recording()
    acts = rec.action[:-1].copy()

    class Replay:
        def reset(self):
            self.k = 0

        def act(self, obs):
            self.k += 1
            return acts[self.k - 1]

    ref_env = _make("seated", episode_s=2.0)
    ref_env.world.restore()
    ref = run_episode(ref_env.world, Replay(), 2.0, energy=False)
    for name in ("t", "theta", "theta_dot", "q", "qd", "tau", "work", "tau_sq", "action"):
        np.testing.assert_array_equal(getattr(rec, name), getattr(ref, name), err_msg=name)
    np.testing.assert_array_equal(rec.target[1:], ref.target[1:])
    env.close()
    ref_env.close()


def test_reset_seed_reproducible():
    env = _make("pendulum", episode_s=1.0, theta0_noise_deg=2.0, action_type="discrete")
    o1, _ = env.reset(seed=5)
    o2, _ = env.reset(seed=5)
    o3, _ = env.reset(seed=6)
    np.testing.assert_array_equal(o1, o2)
    assert o1[0] != o3[0]
    a, _ = _random_episode(env, 5)
    b, _ = _random_episode(env, 5)
    assert a == b
    env.close()


def test_discrete_seated_actions_move_the_named_joint():
    env = _make("seated", episode_s=1.0, action_type="discrete")
    env.reset(seed=0)
    knee, hip = env.world.joint_names.index("knee"), env.world.joint_names.index("hip")
    q0 = env.recording().q[0].copy()
    for _ in range(15):
        env.step(0)  # leg forwards: knee extends
    for _ in range(15):
        env.step(3)  # torso backwards: hip leans back
    q = env.recording().q[-1]
    assert q[knee] < q0[knee] - math.radians(30)
    assert q[hip] < q0[hip] - math.radians(30)
    env.close()


def test_bad_options_refused():
    with pytest.raises(UserError, match="unknown fitness preset"):
        _make("seated", fitness="nope")
    with pytest.raises(UserError, match="continuous"):
        _make("seated", action_type="discrete", params={"seated.arms": True})
    with pytest.raises(UserError, match="unknown parameter"):
        _make("standing", params={"standing.nope": 1})
    for key, value in (("theta0_deg", math.inf), ("theta0_deg", 400), ("theta0_noise_deg", math.nan),
                       ("theta0_noise_deg", -5)):
        with pytest.raises(UserError, match=f"{key} must be"):
            _make("pendulum", **{key: value})


@pytest.mark.parametrize("preset", ["eq73", "effort"])
def test_action_repeat_holds_the_action_and_keeps_the_return(preset):
    """action_repeat=k: one env step = k control steps of the same action; return = preset fitness."""
    rng = np.random.default_rng(2)
    env = _make("seated", episode_s=2.05, action_type="discrete", fitness=preset, action_repeat=6)
    ref = _make("seated", episode_s=2.05, action_type="discrete", fitness=preset)
    env.reset(seed=0)
    ref.reset(seed=0)
    assert env.decisions == 21 and env.max_steps == 123  # the last action is held for 3 steps
    ret, ret_ref, n, done = 0.0, 0.0, 0, False
    while not done:
        a = int(rng.integers(5))
        _, r, term, trunc, info = env.step(a)
        for _ in range(min(6, ref.max_steps - ref._k)):
            _, r_ref, *_ = ref.step(a)
            ret_ref += r_ref
        ret, n, done = ret + r, n + 1, term or trunc
    assert n == 21 and trunc and not term
    np.testing.assert_array_equal(env.recording().theta, ref.recording().theta)
    total = F.evaluate(preset, env.recording(), env.weights).total
    assert ret == pytest.approx(total, rel=1e-9, abs=1e-12)
    assert ret == pytest.approx(ret_ref, rel=1e-9, abs=1e-12)
    with pytest.raises(UserError, match="action_repeat must be a whole number"):
        _make("seated", action_repeat=0)
    env.close()
    ref.close()


def test_phase_observation():
    """phase_obs=True appends the swing's phase on the unit circle: theta = a cos psi, theta_dot = -a omega sin psi."""
    env = _make("standing", episode_s=3.0, theta0_deg=5.0, fitness="eq71", action_type="discrete", phase_obs=True)
    raw = _make("standing", episode_s=3.0, theta0_deg=5.0, fitness="eq71", action_type="discrete")
    assert env.observation_names == raw.observation_names + ("phase_cos", "phase_sin")
    assert env.observation_space.shape == (raw.observation_space.shape[0] + 2,)
    obs, _ = env.reset(seed=0)
    obs_raw, _ = raw.reset(seed=0)
    omega = math.sqrt(9.81 / env.params.swing.length)
    done = False
    while not done:
        n = len(obs_raw)
        np.testing.assert_array_equal(obs[:n], obs_raw)
        a = math.hypot(obs_raw[0], obs_raw[1] / omega)
        assert obs[n] == pytest.approx(obs_raw[0] / a, abs=1e-12)
        assert obs[n + 1] == pytest.approx(-obs_raw[1] / (omega * a), abs=1e-12)
        assert math.hypot(obs[n], obs[n + 1]) == pytest.approx(1.0, abs=1e-12)
        assert env.observation_space.contains(obs)
        act = 0 if obs[0] * obs[1] >= 0 else 1
        obs, _, term, trunc, _ = env.step(act)
        obs_raw, *_ = raw.step(act)
        done = term or trunc
    for model in sorted(ENV_IDS):
        other = _make(model, episode_s=1.0, phase_obs=True)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(other, skip_render_check=True)
        assert [str(w.message) for w in caught] == [], model
        other.close()
    with pytest.raises(UserError, match="phase_obs must be true or false"):
        _make("standing", phase_obs="yes")
    env.close()
    raw.close()


def test_human_render_without_a_display_is_one_user_error(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(UserError, match=r"render_mode='human' needs a display.*rgb_array"):
        gymnasium.make(ENV_IDS["pendulum"], episode_s=1.0, render_mode="human")


HUMAN_SCRIPT = """
import json, sys, time
import numpy as np
import gymnasium
import swingbullet.envs
from swingbullet.envs import ENV_IDS
env = gymnasium.make(ENV_IDS["seated"], episode_s=1.0, render_mode=sys.argv[1])
obs, _ = env.reset(seed=3)
start, rows, done = time.monotonic(), [obs.tolist()], False
while not done:
    obs, r, term, trunc, _ = env.step(np.full(env.action_space.shape, 0.7, dtype=np.float32))
    rows.append(obs.tolist())
    done = term or trunc
env.close()
open(sys.argv[2], "w").write(json.dumps({"wall": time.monotonic() - start, "obs": rows}))
"""


def test_human_render_opens_the_window_and_keeps_the_physics(tmp_path):
    """render_mode='human' runs in PyBullet's window (under Xvfb), paced to real time, with the same
    observations as the headless env."""
    import json
    import os
    import subprocess
    import sys
    from xvfb_helpers import INSTALL_HINT, missing_tools, virtual_display
    assert not missing_tools(("Xvfb",)), INSTALL_HINT
    runs = {}
    with virtual_display() as display:
        for mode in ("human", "rgb_array"):
            env = dict(os.environ, DISPLAY=display)
            result = tmp_path / f"{mode}.json"  # PyBullet's window writes its own lines to stdout
            out = subprocess.run([sys.executable, "-c", HUMAN_SCRIPT, mode, str(result)], env=env,
                                 capture_output=True, text=True, timeout=300)
            assert out.returncode == 0, out.stderr[-2000:]
            runs[mode] = json.loads(result.read_text())
    assert np.array_equal(np.array(runs["human"]["obs"]), np.array(runs["rgb_array"]["obs"]))
    assert runs["human"]["wall"] >= 0.95  # a 1 s episode shown in real time takes at least 1 s


TWO_WINDOWS = """
import gymnasium
import swingbullet.envs
from swingbullet.envs import ENV_IDS
from swingbullet.errors import UserError
first = gymnasium.make(ENV_IDS["pendulum"], episode_s=1.0, render_mode="human")
first.reset(seed=1)
try:
    gymnasium.make(ENV_IDS["pendulum"], episode_s=1.0, render_mode="human")
except UserError as exc:
    print("REFUSED:", exc)
second = gymnasium.make(ENV_IDS["pendulum"], episode_s=1.0, render_mode="rgb_array")  # headless still works
second.reset(seed=1)
second.close()
first.close()
print("HEADLESS")
"""


def test_a_second_human_window_is_one_user_error(tmp_path):
    """PyBullet allows one GUI connection per process: the second human-mode env gets one UserError line
    (not pybullet.error plus BulletClient.__del__'s AttributeError noise), and headless envs still open.
    (Reopening a window after close in one process is PyBullet-flaky: 1 in 8 exited 1; not tested.)"""
    import os
    import subprocess
    import sys
    from xvfb_helpers import INSTALL_HINT, missing_tools, virtual_display
    assert not missing_tools(("Xvfb",)), INSTALL_HINT
    with virtual_display() as display:
        out = subprocess.run([sys.executable, "-c", TWO_WINDOWS], env=dict(os.environ, DISPLAY=display),
                             capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    refused = [line for line in out.stdout.splitlines() if line.startswith("REFUSED:")]
    assert len(refused) == 1 and "one GUI window per process" in refused[0] and "rgb_array" in refused[0]
    assert "HEADLESS" in out.stdout
    assert "Exception ignored" not in out.stderr and "AttributeError" not in out.stderr
