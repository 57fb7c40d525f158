"""The environments of a training run: the learner's (reward scaled, ``workers`` of them) and the evaluation's.

``--workers K`` runs K environments in K processes (SB3 ``SubprocVecEnv``); K is part of the run (K
environments give another run than 1, as in SB3). The evaluation's environment is one unscaled SwingEnv.
"""

from __future__ import annotations

from functools import partial
from typing import TYPE_CHECKING, Any

import gymnasium as gym

if TYPE_CHECKING:
    from .config import TrainConfig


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


def vec_env(cfg: TrainConfig):
    """The learner's ``cfg.workers`` environments (reward scaled), in as many processes when more than one."""
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv
    fns = [partial(make_env, cfg.model, cfg.env_kwargs(), cfg.reward_scale) for _ in range(cfg.workers)]
    return SubprocVecEnv(fns, start_method="spawn") if cfg.workers > 1 else DummyVecEnv(fns)


__all__ = ["ScaledReward", "make_env", "vec_env"]
