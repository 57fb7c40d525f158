"""The training loop behind ``swingbullet train``: SB3 ``learn`` with swingbullet's callbacks.

One :class:`_RunCallback` writes ``learning.csv`` (every training episode, its
unscaled return = the preset's fitness, its terms, amplitude, wall time), runs a
deterministic evaluation episode every ``eval_every`` steps (``eval.csv``,
``best.zip`` when it improves), and writes a checkpoint every
``checkpoint_every`` steps, both at episode boundaries. ``--workers K`` runs K
environments in K processes (SB3 ``SubprocVecEnv``); K is part of the run (K
environments give another run than 1, as in SB3).
"""

from __future__ import annotations

import csv
import logging
import math
import platform
import random
import shutil
import sys
import time
from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import Any, Callable

import gymnasium as gym
import numpy as np

from ..errors import UserError
from ..riders import get_rider
from .checkpoints import payload_files, sha256, verified_state
from .config import TrainConfig, check
from .rundir import RUN_FILES, RUN_FORMAT, is_rl_run, locked, read_run, write_json

log = logging.getLogger(__name__)

EPISODES_PER_EVENT = 10  # default eval / checkpoint interval, episodes
KEEP_CHECKPOINTS = 2


class ScaledReward(gym.RewardWrapper):
    """Multiplies the reward by ``scale`` (the learner's view); ``info`` keeps the unscaled fitness."""

    def __init__(self, env: gym.Env, scale: float) -> None:
        super().__init__(env)
        self.scale = scale

    def reward(self, reward: float) -> float:
        return reward * self.scale


def make_env(model: str, kwargs: dict[str, Any], scale: float | None = None) -> gym.Env:
    """One environment (module level, so worker processes can build it)."""
    from ..envs import SwingEnv
    env = SwingEnv(model=model, **kwargs)
    return ScaledReward(env, scale) if scale is not None else env


def _vec_env(cfg: TrainConfig):
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv
    fns = [partial(make_env, cfg.model, cfg.env_kwargs(), cfg.reward_scale) for _ in range(cfg.workers)]
    return SubprocVecEnv(fns, start_method="spawn") if cfg.workers > 1 else DummyVecEnv(fns)


def evaluate_policy(model, env, seed: int) -> dict[str, Any]:
    """One deterministic episode of ``model`` in ``env`` (an unscaled SwingEnv): return, terms, amplitude."""
    obs, _ = env.reset(seed=seed)
    target = get_rider(env.model).target_amplitude_deg
    reach = math.nan
    done, info, ret = False, {}, 0.0
    while not done:
        action, _ = model.predict(obs, deterministic=True)
        obs, r, term, trunc, info = env.step(action)
        ret += r
        if math.isnan(reach) and info["amplitude_deg"] >= target:
            reach = info["t"]
        done = term or trunc
    return {"return": ret, "terms": info["terms"], "amplitude_deg": info["amplitude_deg"],
            f"t_{int(target)}deg_s": reach, "status": info["status"]}


class _Csv:
    """Append-only CSV with a fixed header; ``truncate(n)`` keeps the first n data rows."""

    def __init__(self, path: Path, header: list[str]) -> None:
        self.path, self.header = path, header
        if not path.is_file():
            with open(path, "w", newline="") as fh:
                csv.writer(fh).writerow(header)

    def rows(self) -> int:
        with open(self.path) as fh:
            return max(0, sum(1 for _ in fh) - 1)

    def truncate(self, n: int) -> None:
        with open(self.path, newline="") as fh:  # keep the csv module's \r\n line ends
            lines = fh.readlines()[:n + 1]
        with open(self.path, "w", newline="") as fh:
            fh.writelines(lines)

    def append(self, row: dict[str, Any]) -> None:
        with open(self.path, "a", newline="") as fh:
            csv.writer(fh).writerow([_fmt(row.get(k, "")) for k in self.header])


def _fmt(v: Any) -> str:
    return f"{v:.10g}" if isinstance(v, float) else str(v)


def _rng_state() -> dict[str, Any]:
    import torch as th
    st = np.random.get_state()
    return {"numpy": [st[0], st[1].tolist(), int(st[2]), int(st[3]), float(st[4])],
            "python": [random.getstate()[0], list(random.getstate()[1]), random.getstate()[2]],
            "torch": th.get_rng_state().tolist()}


def _set_rng_state(s: dict[str, Any]) -> None:
    import torch as th
    n = s["numpy"]
    np.random.set_state((n[0], np.array(n[1], dtype=np.uint32), n[2], n[3], n[4]))
    p = s["python"]
    random.setstate((p[0], tuple(p[1]), p[2]))
    th.set_rng_state(th.tensor(s["torch"], dtype=th.uint8))


class _RunCallback:
    """Factory of the SB3 callback (imported lazily so the module loads without SB3)."""

    @staticmethod
    def make(trainer: "Trainer"):
        from stable_baselines3.common.callbacks import BaseCallback

        class Callback(BaseCallback):
            def _on_step(self) -> bool:
                trainer.on_step(self.model, self.locals)
                return True

            def _on_rollout_start(self) -> None:
                trainer.on_rollout_start(self.model)

        return Callback()


class Trainer:
    """Runs one training (new or resumed) in ``out``."""

    def __init__(self, cfg: TrainConfig, out: Path, command: list[str],
                 progress: Callable[[int], None] | None = None) -> None:
        self.cfg, self.out, self.command, self.progress = cfg, out, command, progress
        self.t_wall0 = time.monotonic()
        self.wall_offset = 0.0
        self.episodes = 0
        self.best = {"return": -math.inf}
        self.last_eval = 0
        self.last_ckpt = 0
        self.ckpt_hashes: dict[str, str] = {}  # checkpoints/step_N.json -> SHA-256 (recorded in run.json)

    # ----------------------------------------------------------------- files
    def _open_logs(self, term_names: list[str]) -> None:
        target = int(get_rider(self.cfg.model).target_amplitude_deg)
        self.learning = _Csv(self.out / "learning.csv", ["steps", "episodes", "return"] + term_names +
                             ["amplitude_deg", "status", "wall_s"])
        self.evals = _Csv(self.out / "eval.csv", ["steps", "episodes", "return"] + term_names +
                          ["amplitude_deg", f"t_{target}deg_s", "status", "wall_s"])

    def wall(self) -> float:
        return self.wall_offset + time.monotonic() - self.t_wall0

    # ----------------------------------------------------------------- callback
    def on_step(self, model, loc: dict[str, Any]) -> None:
        n = model.num_timesteps
        dones = loc["dones"]
        if self.progress:
            self.progress(len(dones))
        for done, info in zip(dones, loc["infos"]):
            if done:
                self.episodes += 1
                self.learning.append({"steps": n, "episodes": self.episodes, "return": info["fitness"],
                                      **info["terms"], "amplitude_deg": info["amplitude_deg"],
                                      "status": info["status"], "wall_s": self.wall()})
        self._boundary = bool(all(dones))
        if self._boundary and n - self.last_eval >= self.eval_every:
            self.evaluate(model, n)

    def on_rollout_start(self, model) -> None:
        """Checkpoint here: the previous step's transition is stored and its training done.

        At an episode boundary a resumed run continues exactly; if rollouts and
        episodes never line up, a checkpoint is taken mid-episode once two episodes
        overdue, and the resumed run starts a fresh episode there.
        """
        n = model.num_timesteps
        due = n - self.last_ckpt >= self.ckpt_every
        overdue = n - self.last_ckpt >= self.ckpt_every + 2 * self.steps_per_episode
        if n > 0 and due and (self._boundary or overdue):
            self.checkpoint(model, n, boundary=self._boundary)

    def evaluate(self, model, n: int) -> dict[str, Any]:
        res = evaluate_policy(model, self.eval_env, self.cfg.seed)
        self.last_eval = n
        self.evals.append({"steps": n, "episodes": self.episodes, **res, **res["terms"], "wall_s": self.wall()})
        if res["return"] > self.best["return"]:
            self.best = {"steps": n, "episodes": self.episodes, **{k: v for k, v in res.items() if k != "terms"}}
            self._save(model, self.out / "best.zip")
        return res

    def _save(self, model, path: Path) -> None:
        tmp = path.with_name(path.stem + ".tmp.zip")
        model.save(tmp)
        tmp.replace(path)

    def checkpoint(self, model, n: int, boundary: bool = True) -> None:
        from .algos import OFF_POLICY
        d = self.out / "checkpoints"
        d.mkdir(exist_ok=True)
        name = f"step_{n:010d}"
        self._save(model, d / f"{name}.zip")
        if self.cfg.algo in OFF_POLICY:
            model.save_replay_buffer(d / f"{name}.buffer.tmp.pkl")
            (d / f"{name}.buffer.tmp.pkl").replace(d / f"{name}.buffer.pkl")
        state = {"steps": n, "episodes": self.episodes, "best": self.best, "last_eval": self.last_eval,
                 "learning_rows": self.learning.rows(), "eval_rows": self.evals.rows(), "wall_s": self.wall(),
                 "boundary": boundary, "rng": _rng_state(),
                 "action_space_rng": model.action_space.np_random.bit_generator.state,
                 "files": {p.name: sha256(p) for p in payload_files(d, name, self.cfg.algo in OFF_POLICY)}}
        write_json(d / f"{name}.json", state)  # written last: a checkpoint counts once its state exists
        self.ckpt_hashes[f"{name}.json"] = sha256(d / f"{name}.json")
        self.last_ckpt = n
        states = sorted(d.glob("step_*.json"))
        for old in states[:-KEEP_CHECKPOINTS]:
            for f in d.glob(old.stem + ".*"):
                f.unlink()
            self.ckpt_hashes.pop(old.name, None)
        self._write_run(complete=False)

    # ----------------------------------------------------------------- run
    def _write_run(self, complete: bool, last: dict[str, Any] | None = None, steps_done: int | None = None) -> None:
        """run.json; ``steps_done``: steps trained (default: the newest checkpoint's)."""
        import stable_baselines3
        import torch
        from .. import __version__
        env = self.eval_env
        doc = {"format": RUN_FORMAT, "kind": "rl", "command": self.command, "config": self.cfg.as_dict(),
               "hyperparameters": self.cfg.hyperparameters(), "model": self.cfg.model, "algo": self.cfg.algo,
               "fitness": env.fitness, "episode_s": env.episode_s, "theta0_deg": env.theta0_deg,
               "action_type": env.action_type, "observation_names": list(env.observation_names),
               "action_names": list(env.action_names), "joint_names": list(env.world.joint_names),
               "control_dt_s": env.world.control_dt, "action_repeat": env.action_repeat,
               "decision_dt_s": env.world.control_dt * env.action_repeat,
               "parameters": env.params.as_dict(), "weights": env.weights.__dict__,
               "steps_done": self.last_ckpt if steps_done is None else steps_done, "episodes": self.episodes,
               "best": self.best if math.isfinite(self.best["return"]) else None, "last": last,
               "complete": complete, "wall_s": self.wall(), "checkpoints": dict(sorted(self.ckpt_hashes.items())),
               "versions": {"swingbullet": __version__, "stable_baselines3": stable_baselines3.__version__,
                            "torch": torch.__version__, "gymnasium": gym.__version__,
                            "python": platform.python_version()}}
        write_json(self.out / "run.json", doc)

    def run(self, resume: bool) -> dict[str, Any]:
        import torch as th
        from .algos import build, load
        th.set_num_threads(1)  # small networks: more threads only contend with the simulation
        cfg = self.cfg
        self.eval_env = make_env(cfg.model, cfg.env_kwargs())
        steps_per_episode = self.eval_env.decisions * cfg.workers
        self.steps_per_episode = steps_per_episode
        self._boundary = False
        self.eval_every = cfg.eval_every or EPISODES_PER_EVENT * steps_per_episode
        self.ckpt_every = cfg.checkpoint_every or EPISODES_PER_EVENT * steps_per_episode
        self._check_rollouts()
        _, info = self.eval_env.reset(seed=cfg.seed)
        self._open_logs(list(info["terms"]))
        venv = _vec_env(cfg)
        try:
            def build_new():
                return build(cfg.algo, venv, cfg.hyperparameters(), cfg.seed)
            model = self._restore(venv, load, build_new) if resume else self._build(build_new)
            remaining = cfg.steps - model.num_timesteps
            if remaining > 0:
                self._warn_rollout_rounding(remaining)
                try:
                    model.learn(total_timesteps=remaining, callback=_RunCallback.make(self),
                                reset_num_timesteps=not resume)
                except (ValueError, RuntimeError) as exc:
                    if _finite(model):
                        raise
                    raise Diverged(f"training diverged at step {model.num_timesteps}: the {cfg.algo} networks "
                                   f"hold non-finite weights (learning_rate {cfg.hyperparameters()['learning_rate']:g});"
                                   f" start again with a lower [algo] learning_rate") from exc
            if model.num_timesteps > self.last_ckpt and (self._boundary or self.last_ckpt == 0):
                # so --resume --steps MORE extends a finished run: exactly from an episode boundary; from
                # mid-episode (warned on resume) only when the run has no checkpoint at all
                self.checkpoint(model, model.num_timesteps, boundary=self._boundary)
            last = self.evaluate(model, model.num_timesteps)
            self._save(model, self.out / "last.zip")
            last = {"steps": model.num_timesteps, **{k: v for k, v in last.items() if k != "terms"}}
            self._write_run(complete=True, last=last, steps_done=model.num_timesteps)
            from .plots import plot_learning
            plot_learning(self.out)
        finally:
            venv.close()
            self.eval_env.close()
        return {"best": self.best, "last": last, "episodes": self.episodes, "out": str(self.out)}

    def _warn_rollout_rounding(self, remaining: int) -> None:
        """PPO collects whole rollouts: say so when the steps asked for end inside one."""
        if self.cfg.algo != "ppo":
            return
        rollout = max(8, int(self.cfg.hyperparameters()["n_steps"]) // self.cfg.workers) * self.cfg.workers
        if remaining % rollout:
            trained = -(-remaining // rollout) * rollout
            log.warning("PPO trains whole rollouts of %d steps: %d more steps asked for, %d will be trained "
                        "(run.json records the steps trained)", rollout, remaining, trained)

    def _check_rollouts(self) -> None:
        """Warn when PPO's rollouts do not end episodes: its checkpoints then fall mid-episode."""
        if self.cfg.algo != "ppo":
            return
        per_env = max(8, int(self.cfg.hyperparameters()["n_steps"]) // self.cfg.workers)
        if per_env % self.eval_env.decisions:
            log.warning("PPO rollouts of %d steps per environment do not end %d-step episodes: checkpoints will "
                        "fall mid-episode and --resume will not be exact (set [algo] n_steps to a multiple of %d)",
                        per_env, self.eval_env.decisions, self.eval_env.decisions * self.cfg.workers)

    def _build(self, build_new):
        """A new model (the run's first step); SB3's refusals of a setting become one UserError line."""
        try:
            model = build_new()
        except (AssertionError, ValueError, RuntimeError, MemoryError) as exc:
            first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
            raise UserError(f"Stable-Baselines3 cannot build the {self.cfg.algo} model from these [algo] settings "
                            f"({first}): fix them in the config") from None
        self._write_run(complete=False)
        return model

    def _restore(self, venv, load, build_new):
        from .algos import OFF_POLICY
        d = self.out / "checkpoints"
        states = sorted(d.glob("step_*.json")) if d.is_dir() else []
        if not states:  # killed (or finished) before its first checkpoint
            return self._restart(build_new)
        recorded = read_run(self.out).get("checkpoints")
        if recorded is None:
            raise UserError(f"{self.out}'s run.json records no checkpoint hashes (written by an older swingbullet): "
                            f"its checkpoints cannot be verified before unpickling; start a new run with another --out")
        self.ckpt_hashes = dict(recorded)
        unrecorded = [p for p in states if p.name not in recorded]
        states = [p for p in states if p.name in recorded]
        if unrecorded:  # written as the run was stopped, before run.json recorded it: it never counted
            log.warning("ignoring %s (written as the run was stopped, before run.json recorded it)",
                        ", ".join(p.name for p in unrecorded))
        if not states:
            return self._restart(build_new)
        stem = states[-1].stem
        earlier = states[-2].stem if len(states) > 1 else None
        state = verified_state(d, stem, self.ckpt_hashes, self.cfg.algo in OFF_POLICY, earlier)
        if not state.get("boundary", True):
            log.warning("the checkpoint at step %d fell mid-episode: the resumed run starts a fresh episode there, "
                        "so it is not the uninterrupted run", state["steps"])
        model = self._load_checkpoint(d / f"{stem}.zip", venv, load)
        if self.cfg.algo in OFF_POLICY:
            model.load_replay_buffer(d / f"{stem}.buffer.pkl")
        model._last_obs = None  # the new environments start a fresh episode (the checkpoint is at a boundary)
        _set_rng_state(state["rng"])
        model.action_space.np_random.bit_generator.state = state["action_space_rng"]
        self.episodes, self.best = state["episodes"], state["best"]
        if self.best.get("return") is None:  # no evaluation before the checkpoint: -inf was written as null
            self.best = {"return": -math.inf}
        self.last_eval = state["last_eval"]
        self.last_ckpt = state["steps"]
        self.wall_offset = state["wall_s"]
        self.learning.truncate(state["learning_rows"])
        self.evals.truncate(state["eval_rows"])
        log.info("resuming %s from step %d (%d episodes)", self.out, state["steps"], self.episodes)
        return model

    def _restart(self, build_new):
        """No checkpoint to resume from: the run restarts from step 0, as `evolve` does."""
        log.warning("%s has no checkpoint yet: the run starts again from step 0", self.out)
        self.learning.truncate(0)
        self.evals.truncate(0)
        for f in ("best.zip", "last.zip"):
            (self.out / f).unlink(missing_ok=True)
        return self._build(build_new)

    def _load_checkpoint(self, path: Path, venv, load):
        """The checkpoint's SB3 model on ``venv``; UserError if another SB3 version saved it or it does not fit."""
        import stable_baselines3
        from .rundir import sb3_version_of
        version = sb3_version_of(path)
        if version is None:
            raise UserError(f"{path} is not a Stable-Baselines3 model zip (no system_info.txt): the checkpoint is "
                            f"damaged; start a new run with another --out")
        if version != stable_baselines3.__version__:
            raise UserError(f"{path} was saved by Stable-Baselines3 {version}, this is "
                            f"{stable_baselines3.__version__}: install stable-baselines3=={version} to resume it")
        try:
            return load(self.cfg.algo, path, env=venv)
        except ValueError as exc:  # SB3: spaces of the saved model and of the run's environment differ
            raise UserError(f"{path} does not fit the run's {self.cfg.model} environment (a checkpoint from another "
                            f"model or run?): {str(exc).split(':')[0]}") from None


class Diverged(UserError):
    """Training produced non-finite network weights (too large a learning rate)."""


def _finite(model) -> bool:
    """Whether every parameter of the model's policy (and target networks) is finite."""
    import torch as th
    return all(bool(th.isfinite(p).all()) for p in model.policy.parameters())


def prepare(cfg: TrainConfig | None, out: Path, resume: bool, steps: int | None = None,
            workers: int | None = None) -> TrainConfig:
    """The run's configuration: a new one checked against ``out``, or the resumed run's own."""
    if resume:
        if not out.is_dir() or not is_rl_run(out):
            read_run(out)  # raises with the reason
        doc = read_run(out)
        saved = TrainConfig.from_dict(doc["config"])
        done = int(doc.get("steps_done") or 0)
        if steps is not None and steps < done:
            raise UserError(f"--steps {steps} is below the {done} steps {out} has already trained: give a total "
                            f"of at least {done}, or start a new run with another --out")
        cfg = replace(saved, steps=steps if steps is not None else saved.steps,
                      workers=workers if workers is not None else saved.workers)
        if cfg.workers != saved.workers:
            raise UserError(f"--workers {cfg.workers}: the run in {out} trains {saved.workers} environments; "
                            f"resume it with --workers {saved.workers}")
        return check(cfg)
    assert cfg is not None
    cfg = check(cfg)
    if out.exists() and any(out.iterdir()):
        from ..outputs import EPISODE_FILES, refuse_foreign
        refuse_foreign(out, EPISODE_FILES + ("sweep.csv", "pareto.csv", "report.md"), "another command's results")
        clash = [f for f in RUN_FILES + ("stats.csv", "best.json") if (out / f).exists()]
        if clash and not is_rl_run(out):
            raise UserError(f"{out} already holds files of another run ({clash[0]}): give another --out")
        if clash:
            raise UserError(f"{out} already holds a run ({clash[0]}): use --resume to continue it, or another --out")
    return cfg


def train(cfg: TrainConfig | None, out: Path, resume: bool = False, steps: int | None = None,
          workers: int | None = None, command: list[str] | None = None,
          progress: Callable[[int], None] | None = None) -> dict[str, Any]:
    """Train (or resume) in ``out``; returns a summary (best and last evaluation)."""
    cfg = prepare(cfg, out, resume, steps, workers)
    created = not out.exists()
    with locked(out):
        try:
            trainer = Trainer(cfg, out, command or ["swingbullet"] + sys.argv[1:], progress)
            return trainer.run(resume)
        except Diverged:
            if not resume:  # a new run that diverged has nothing worth resuming (it would diverge again)
                _remove_unstarted(out, created, RUN_FILES)
            raise
        except BaseException:
            if not resume and not (out / "run.json").exists():  # failed before it started: leave nothing
                _remove_unstarted(out, created)
            raise


def _remove_unstarted(out: Path, created: bool, names: tuple[str, ...] = ("learning.csv", "eval.csv")) -> None:
    """Remove what a new run wrote before it failed (``names``, files or directories), and ``out`` if created."""
    for name in names:
        path = out / name
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path, ignore_errors=True)
        else:
            path.unlink(missing_ok=True)
    if created:
        try:
            out.rmdir()
        except OSError:  # something else is in it: leave it
            pass


__all__ = ["train", "prepare", "Trainer", "evaluate_policy", "make_env", "ScaledReward"]
