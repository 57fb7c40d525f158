"""The training loop behind ``swingbullet train``: SB3 ``learn`` with swingbullet's callback.

The callback (:class:`_RunCallback`) hands each step to the :class:`Trainer`, which writes
``learning.csv`` (every training episode, :mod:`.logs`), runs a deterministic evaluation
episode every ``eval_every`` steps (``eval.csv``, ``best.zip`` when it improves,
:mod:`.evaluation`), and writes a checkpoint every ``checkpoint_every`` steps (:mod:`.resume`),
both at episode boundaries; at the end ``last.zip``, run.json and learning.png.
"""

from __future__ import annotations

import logging
import math
import platform
import time
from pathlib import Path
from typing import Any, Callable

import gymnasium as gym

from ..errors import UserError
from .config import TrainConfig
from .environments import make_env, vec_env
from .evaluation import evaluate_policy
from .logs import open_logs
from .resume import Checkpointing
from .rundir import RUN_FORMAT, write_json

log = logging.getLogger(__name__)

EPISODES_PER_EVENT = 10  # default eval / checkpoint interval, episodes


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


class Trainer(Checkpointing):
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
        self.learning, self.evals = open_logs(self.out, cfg.model, list(info["terms"]))
        venv = vec_env(cfg)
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


class Diverged(UserError):
    """Training produced non-finite network weights (too large a learning rate)."""


def _finite(model) -> bool:
    """Whether every parameter of the model's policy (and target networks) is finite."""
    import torch as th
    return all(bool(th.isfinite(p).all()) for p in model.policy.parameters())


__all__ = ["Diverged", "EPISODES_PER_EVENT", "Trainer"]
