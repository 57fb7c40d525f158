"""An RL run directory: its files, its lock, run.json, and loading its policies safely.

Files: ``run.json`` (format :data:`RUN_FORMAT`: configuration, versions, best and
last results), ``learning.csv`` (one row per training episode), ``eval.csv`` (one
row per deterministic evaluation), ``learning.png``, ``best.zip`` and
``last.zip`` (SB3 models), ``checkpoints/`` (model, replay buffer, state).

Replaying a policy never unpickles: the network is rebuilt from run.json and
only its weights (``policy.pth`` inside the SB3 zip) are read, with
``torch.load(weights_only=True)``. Resuming a run loads its own checkpoints
with SB3, which unpickles: only files whose SHA-256 matches the one the run
recorded (:mod:`swingbullet.rl.checkpoints`), so a changed or foreign file is
refused before it is read; run.json itself is trusted.
"""

from __future__ import annotations

import io
import json
import os
import zipfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator

from ..errors import UserError

RUN_FORMAT = "swingbullet-rl-run/1"
RUN_FILES = ("run.json", "learning.csv", "eval.csv", "best.zip", "last.zip", "checkpoints")


def is_rl_run(path: Path) -> bool:
    """True when ``path`` is a directory holding an RL run.json."""
    doc = path / "run.json"
    if not (path.is_dir() and doc.is_file()):
        return False
    try:
        return json.loads(doc.read_text()).get("format") == RUN_FORMAT
    except (OSError, ValueError, AttributeError):
        return False


def read_run(path: Path) -> dict[str, Any]:
    """run.json of an RL run directory; UserError if it is not one."""
    if not is_rl_run(path):
        doc = path / "run.json"
        if doc.is_file():
            try:
                json.loads(doc.read_text())
            except (OSError, ValueError) as exc:
                reason = "empty" if doc.stat().st_size == 0 else f"not JSON: {' '.join(str(exc).split())}"
                raise UserError(f"{doc} is {reason} (damaged or cut short): the run cannot be read or resumed; "
                                f"start a new run in another directory") from None
        what = "an evolution run" if (path / "stats.csv").is_file() else "not an RL run directory"
        raise UserError(f"{path} is {what} (no run.json of format {RUN_FORMAT}): give the --out of a "
                        f"`swingbullet train` run")
    return json.loads((path / "run.json").read_text())


def write_json(path: Path, doc: dict[str, Any]) -> None:
    """Write strict JSON atomically (temporary file + rename; NaN / infinity written as null)."""
    from ..rundir import to_json
    tmp = path.with_name(path.name + f".{os.getpid()}.tmp")
    tmp.write_text(to_json(doc))
    os.replace(tmp, path)


@contextmanager
def locked(out: Path) -> Iterator[None]:
    """Hold the run directory's lock (swingbullet.rundir.DirLock) while training."""
    from ..rundir import DirLock
    out.mkdir(parents=True, exist_ok=True)
    with DirLock(out):
        yield


def sb3_version_of(zip_path: Path) -> str | None:
    """The Stable-Baselines3 version recorded in a saved model, or None."""
    try:
        with zipfile.ZipFile(zip_path) as z:
            text = z.read("system_info.txt").decode()
    except (OSError, KeyError, zipfile.BadZipFile):
        return None
    for line in text.splitlines():
        if "Stable-Baselines3:" in line:
            return line.split(":", 1)[1].strip()
    return None


def policy_weights(zip_path: Path) -> dict[str, Any]:
    """The policy's state dict from an SB3 zip (``policy.pth``), read without unpickling code."""
    import stable_baselines3
    import torch as th
    if not zip_path.is_file():
        raise UserError(f"{zip_path} not found: the run has no such policy (best.zip appears after the first "
                        f"evaluation, last.zip when training ends)")
    version = sb3_version_of(zip_path)
    if version is None:
        raise UserError(f"{zip_path} is not a Stable-Baselines3 model zip (no system_info.txt)")
    if version != stable_baselines3.__version__:
        raise UserError(f"{zip_path} was saved by Stable-Baselines3 {version}, this is "
                        f"{stable_baselines3.__version__}: install stable-baselines3=={version} to use it")
    try:
        with zipfile.ZipFile(zip_path) as z:
            raw = z.read("policy.pth")
        return th.load(io.BytesIO(raw), map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001  torch.load raises many kinds on a damaged policy.pth
        raise UserError(f"{zip_path} is corrupt: its policy.pth cannot be read ({type(exc).__name__}: {exc}); "
                        f"retrain, or use the run's other policy (best.zip / last.zip)") from None


def _misfit(want: dict[str, Any], got: dict[str, Any]) -> str | None:
    """The first weight of ``want`` missing from ``got`` or of another shape, said in words; None if all fit."""
    for key, value in want.items():
        if key not in got:
            return f"it has no {key}"
        if tuple(got[key].shape) != tuple(value.shape):
            return f"{key} is {tuple(got[key].shape)} in the file, {tuple(value.shape)} in the network"
    return None


def load_policy(run_dir: Path, which: str = "best"):
    """(model, run.json) with ``which`` ("best" | "last") weights, rebuilt without unpickling."""
    from stable_baselines3.common.vec_env import DummyVecEnv
    from ..envs import SwingEnv
    from .algos import OFF_POLICY, build
    from .config import TrainConfig
    doc = read_run(run_dir)
    cfg = TrainConfig.from_dict(doc["config"])
    hyper = cfg.hyperparameters()
    if cfg.algo in OFF_POLICY:
        hyper["buffer_size"] = 1
    kw = cfg.env_kwargs()
    kw["episode_s"] = 1.0
    venv = DummyVecEnv([lambda: SwingEnv(model=cfg.model, **kw)])
    model = build(cfg.algo, venv, hyper, cfg.seed)
    state = policy_weights(run_dir / f"{which}.zip")
    misfit = _misfit(model.policy.state_dict(), state)
    try:
        if misfit is None:
            model.policy.load_state_dict(state)
    except (RuntimeError, KeyError) as exc:
        misfit = str(exc).splitlines()[0]
    if misfit is not None:
        raise UserError(f"{run_dir / (which + '.zip')} does not fit the {cfg.model} model's {cfg.algo} network of "
                        f"run.json (a policy from another model or run?): {misfit}")
    venv.close()
    return model, doc
