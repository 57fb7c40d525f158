"""A training run's checkpoints from the loop's side: what one saves, and resuming from the newest.

A checkpoint (``checkpoints/step_N``: model, replay buffer, state; their integrity:
:mod:`.checkpoints`) saves the loop's counters, the best evaluation, the logs' row counts, the wall
time and every random state (numpy, Python, torch, the action space's). At an episode boundary a
resumed run continues exactly; from a checkpoint that fell mid-episode it starts a fresh episode
there. The newest ``KEEP_CHECKPOINTS`` are kept; ``run.json`` records each one's SHA-256, and a
resume loads nothing it did not record.
"""

from __future__ import annotations

import logging
import math
import random
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import UserError
from .checkpoints import payload_files, sha256, verified_state
from .rundir import read_run, write_json

log = logging.getLogger(__name__)

KEEP_CHECKPOINTS = 2


def _rng_state() -> dict[str, Any]:
    """Every random state the run draws from (numpy's global, Python's, torch's), as JSON lists."""
    import torch as th
    st = np.random.get_state()
    return {"numpy": [st[0], st[1].tolist(), int(st[2]), int(st[3]), float(st[4])],
            "python": [random.getstate()[0], list(random.getstate()[1]), random.getstate()[2]],
            "torch": th.get_rng_state().tolist()}


def _set_rng_state(s: dict[str, Any]) -> None:
    """Restore the random states :func:`_rng_state` saved."""
    import torch as th
    n = s["numpy"]
    np.random.set_state((n[0], np.array(n[1], dtype=np.uint32), n[2], n[3], n[4]))
    p = s["python"]
    random.setstate((p[0], tuple(p[1]), p[2]))
    th.set_rng_state(th.tensor(s["torch"], dtype=th.uint8))


class Checkpointing:
    """Checkpoints written and resumed, as methods of :class:`.trainer.Trainer` (its state: ``cfg``, ``out``,
    the counters, ``best``, the ``learning`` / ``evals`` logs, ``ckpt_hashes``; its ``_save``, ``_build``,
    ``_write_run`` and ``wall``)."""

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


__all__ = ["KEEP_CHECKPOINTS", "Checkpointing"]
