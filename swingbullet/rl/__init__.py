"""Reinforcement learning with Stable-Baselines3 (the ``rl`` extra): presets, training, run directories.

Importing the submodules needs stable-baselines3, torch and gymnasium
(``pip install -e '.[rl]'``); :func:`require` says so in one line.
"""

from __future__ import annotations

from ..errors import UserError

INSTALL_HINT = "install the rl extra: pip install -e '.[rl]'"


def require() -> None:
    """Raise UserError with the install hint when the rl extra is missing."""
    missing = []
    for mod in ("gymnasium", "stable_baselines3", "torch"):
        try:
            __import__(mod)
        except ImportError:
            missing.append(mod)
    if missing:
        raise UserError(f"reinforcement learning needs {', '.join(missing)}: {INSTALL_HINT}")
