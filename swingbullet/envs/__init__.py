"""Gymnasium environments on the swingbullet world (needs the ``rl`` extra: ``pip install -e '.[rl]'``).

Importing this package registers ``swingbullet/Pendulum-v0``, ``swingbullet/Standing-v0`` and
``swingbullet/Seated-v0``; keyword arguments of ``gymnasium.make`` go to :class:`SwingEnv`::

    import gymnasium, swingbullet.envs
    env = gymnasium.make("swingbullet/Seated-v0", action_type="discrete", fitness="eq73", episode_s=60)

``gymnasium.make("swingbullet.envs:swingbullet/Seated-v0")`` imports the package itself.
"""

from __future__ import annotations

import gymnasium

from .swing_env import SwingEnv

ENV_IDS = {"pendulum": "swingbullet/Pendulum-v0", "standing": "swingbullet/Standing-v0",
           "seated": "swingbullet/Seated-v0"}


def _register() -> None:
    for model, env_id in ENV_IDS.items():
        if env_id not in gymnasium.registry:
            # no TimeLimit wrapper: the env truncates its own episode at episode_s
            gymnasium.register(id=env_id, entry_point="swingbullet.envs.swing_env:SwingEnv",
                               kwargs={"model": model}, disable_env_checker=False)


_register()

__all__ = ["SwingEnv", "ENV_IDS"]
