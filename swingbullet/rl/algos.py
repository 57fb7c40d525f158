"""Stable-Baselines3 algorithms and their presets: the report's DQN and DDPG, PPO and SAC defaults.

=====  ========  ==============================================================
algo   actions   preset
=====  ========  ==============================================================
dqn    discrete  report section 4.4, table 6: Q-network one hidden layer of 100 ReLU, linear
                 output; learning rate 0.01 x 0.65 per episode (floor ``lr_min``), epsilon
                 1 -> 0.1 x 0.97 per episode, gamma 0.97
ddpg   box       report section 4.5: actor and critic 3 hidden SELU layers, softsign actor
                 output, gamma 0.8, learning rate 1e-4 (actor and critic)
ppo    box       SB3 / rl-zoo defaults (64-64 tanh, gamma 0.99, GAE 0.95, clip 0.2)
sac    box       SB3 defaults (256-256 ReLU, automatic entropy), a 300k buffer
=====  ========  ==============================================================

The report gives no layer width for DDPG (64 here) and no floor for its decaying
DQN learning rate (without one it is 2e-6 after 20 episodes; ``lr_min`` = 1e-4).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import torch as th
from stable_baselines3 import DDPG, DQN, PPO, SAC
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.utils import update_learning_rate
from stable_baselines3.td3.policies import TD3Policy


class SeedDQN(DQN):
    """DQN with the report's per-episode decays (table 6) instead of SB3's linear schedules."""

    def __init__(self, *args: Any, lr_decay: float = 0.65, lr_min: float = 1e-4, eps_decay: float = 0.97,
                 **kwargs: Any) -> None:
        self.lr_decay, self.lr_min, self.eps_decay = lr_decay, lr_min, eps_decay
        super().__init__(*args, **kwargs)

    def _seed_lr(self) -> float:
        lr0 = float(self.learning_rate) if not callable(self.learning_rate) else self.lr_schedule(1.0)
        return max(self.lr_min, lr0 * self.lr_decay ** self._episode_num)

    def _on_step(self) -> None:
        super()._on_step()
        self.exploration_rate = max(self.exploration_final_eps,
                                    self.exploration_initial_eps * self.eps_decay ** self._episode_num)
        self.logger.record("rollout/exploration_rate", self.exploration_rate)

    def _update_learning_rate(self, optimizers) -> None:
        lr = self._seed_lr()
        self.logger.record("train/learning_rate", lr)
        for opt in optimizers if isinstance(optimizers, list) else [optimizers]:
            update_learning_rate(opt, lr)


class SoftsignTD3Policy(TD3Policy):
    """TD3/DDPG policy whose actor ends in softsign (report section 4.5) instead of tanh."""

    def make_actor(self, features_extractor=None):
        actor = super().make_actor(features_extractor)
        layers = list(actor.mu)
        if layers and isinstance(layers[-1], th.nn.Tanh):
            layers[-1] = th.nn.Softsign()
        actor.mu = th.nn.Sequential(*layers).to(self.device)
        return actor


ALGOS = ("dqn", "ddpg", "ppo", "sac")
CLASSES = {"dqn": SeedDQN, "ddpg": DDPG, "ppo": PPO, "sac": SAC}
ACTION_TYPE = {"dqn": "discrete", "ddpg": "continuous", "ppo": "continuous", "sac": "continuous"}
OFF_POLICY = ("dqn", "ddpg", "sac")

# Hyperparameters a config file's [algo] table may set (plain numbers), per algorithm.
DEFAULTS: dict[str, dict[str, Any]] = {
    "dqn": {"learning_rate": 0.01, "lr_decay": 0.65, "lr_min": 1e-4, "exploration_initial_eps": 1.0,
            "exploration_final_eps": 0.1, "eps_decay": 0.97, "gamma": 0.97, "hidden": [100],
            "activation": "relu",
            "buffer_size": 100_000, "learning_starts": 1000, "batch_size": 64, "train_freq": 4,
            "target_update_interval": 1000},
    "ddpg": {"learning_rate": 1e-4, "gamma": 0.8, "hidden": [64, 64, 64], "activation": "selu", "buffer_size": 100_000,
             "learning_starts": 1000, "batch_size": 100, "action_noise": 0.1},
    "ppo": {"learning_rate": 3e-4, "gamma": 0.99, "hidden": [64, 64], "activation": "tanh", "n_steps": 1024,
            "batch_size": 64,
            "n_epochs": 10, "gae_lambda": 0.95, "clip_range": 0.2, "ent_coef": 0.0},
    "sac": {"learning_rate": 3e-4, "gamma": 0.99, "hidden": [256, 256], "activation": "relu", "buffer_size": 300_000,
            "learning_starts": 1000, "batch_size": 256, "tau": 0.005},
}
ACTIVATIONS = {"relu": th.nn.ReLU, "tanh": th.nn.Tanh, "selu": th.nn.SELU, "elu": th.nn.ELU}  # hidden layers
REWARD_SCALE = 1e-3  # reward multiplier seen by the learner (returns are ~1e3: A theta^2 in deg^2)


def quiet_logger() -> Logger:
    """An SB3 logger with no outputs and no folder.

    Without one, every ``learn`` call configures SB3's default logger, which makes an
    empty directory ``SB3-<date>`` in ``tempfile.gettempdir()`` even when it writes
    nothing; the run's own files (learning.csv, eval.csv) are swingbullet's.
    """
    return Logger(folder=None, output_formats=[])


def build(algo: str, env, hyper: dict[str, Any], seed: int):
    """A new SB3 model of ``algo`` on ``env`` (a VecEnv) with ``hyper`` (DEFAULTS[algo] merged)."""
    model = _build(algo, env, hyper, seed)
    model.set_logger(quiet_logger())
    return model


def _build(algo: str, env, hyper: dict[str, Any], seed: int):
    h = dict(hyper)
    hidden = list(h.pop("hidden"))
    act = ACTIVATIONS[h.pop("activation")]
    common = {"seed": seed, "verbose": 0, "device": "cpu"}
    if algo == "dqn":
        kw = {"policy_kwargs": {"net_arch": hidden, "activation_fn": act}, "exploration_fraction": 1.0}
        return SeedDQN("MlpPolicy", env, **h, **kw, **common)
    if algo == "ddpg":
        sigma = float(h.pop("action_noise"))
        n = int(np.prod(env.action_space.shape))
        noise = NormalActionNoise(np.zeros(n), sigma * np.ones(n)) if sigma > 0 else None
        kw = {"policy_kwargs": {"net_arch": hidden, "activation_fn": act}, "action_noise": noise}
        return DDPG(SoftsignTD3Policy, env, **h, **kw, **common)
    if algo == "ppo":
        h["n_steps"] = max(8, int(h["n_steps"]) // env.num_envs)
        kw = {"policy_kwargs": {"net_arch": hidden, "activation_fn": act}}
        return PPO("MlpPolicy", env, **h, **kw, **common)
    kw = {"policy_kwargs": {"net_arch": hidden, "activation_fn": act}}
    return SAC("MlpPolicy", env, **h, **kw, **common)


def load(algo: str, path, env=None):
    """Load a saved model of ``algo`` (SB3 zip) on CPU, with :func:`quiet_logger` (a zip does not keep one)."""
    model = CLASSES[algo].load(str(path), env=env, device="cpu")
    model.set_logger(quiet_logger())
    return model


def is_finite_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
