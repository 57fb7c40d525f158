"""A trained policy as a swingbullet controller, and an RL run as a replayable "genome" document."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..envs.actions import PHASE_NAMES, ActionMap, ObservationMap
from ..errors import UserError
from ..riders import get_rider
from .rundir import load_policy, read_run

POLICIES = ("best", "last")


class PolicyController:
    """``act(obs)``: the policy's deterministic action (``predict(deterministic=True)``) as a world action.

    ``deterministic=False`` samples the policy instead (seed torch and numpy first to repeat it).

    The observation goes through the env's observation map (clipped to its bounds, the
    phase appended with ``phase_obs``) and the action through the env's action map, so the world sees exactly what it saw in training. With
    ``action_repeat`` k the policy decides every k control steps from the first one
    after :meth:`reset`, and its action is held in between, as in the env.
    """

    def __init__(self, model: Any, world: Any, action_type: str, action_repeat: int = 1,
                 deterministic: bool = True, phase_obs: bool = False) -> None:
        self.model = model
        self.deterministic = deterministic  # False: sample (torch's / numpy's global generators)
        self._obs = ObservationMap(world, world.params, phase_obs)
        self._map = ActionMap(world, world.params, action_type)
        self.action_repeat = int(action_repeat)
        self.reset()

    def reset(self) -> None:
        self._map.reset()
        self._k = 0
        self._action: Any = None

    def act(self, obs: np.ndarray) -> np.ndarray:
        if self._k % self.action_repeat == 0:
            self._action, _ = self.model.predict(self._obs(obs), deterministic=self.deterministic)
        self._k += 1
        return self._map(self._action)


def network_summary(model: Any) -> dict[str, Any]:
    """Layer shapes of the policy's networks (target copies left out) and their parameter count."""
    layers = [{"name": name, "shape": list(p.shape)} for name, p in model.policy.state_dict().items()
              if "_target" not in name]
    hidden = [s["shape"][0] for s in layers if s["name"].endswith(".weight") and len(s["shape"]) == 2]
    n = int(sum(int(np.prod(s["shape"])) for s in layers))
    return {"layers": layers, "parameters": n, "counts": {"hidden": int(sum(hidden[:-1])) if hidden else 0,
                                                          "enabled": n}}


def rl_document(run_dir: Path, which: str = "best") -> tuple[dict[str, Any], Any]:
    """(best.json-like document, loaded SB3 model) of an RL run's ``which`` policy."""
    if which not in POLICIES:
        raise UserError(f"policy {which!r}: choose {' or '.join(POLICIES)}")
    run = read_run(run_dir)
    model, _ = load_policy(run_dir, which)
    cfg = run["config"]
    result = run.get("best") if which == "best" else run.get("last")
    rate = bool(get_rider(run["model"]).rate_actions) and run["action_type"] == "discrete"
    doc = {"model": run["model"], "algo": run["algo"], "seed": cfg["seed"],
           "inputs": {"names": [n for n in run["observation_names"] if n not in PHASE_NAMES]},
           "outputs": {"names": list(run["joint_names"])},
           "policy_actions": list(run["action_names"]), "action_type": run["action_type"],
           "action_repeat": int(run.get("action_repeat", 1)), "phase_obs": bool(cfg.get("phase_obs", False)),
           "network": {"kind": "sb3-rate" if rate else "sb3", "policy": f"{which}.zip", **network_summary(model)},
           "fitness": {"preset": run["fitness"], "total": (result or {}).get("return"), "weights": run["weights"],
                       "terms": {}, "info": {}},
           "episode_s": run["episode_s"], "theta0_deg": run["theta0_deg"],
           "param_overrides": dict(cfg.get("params", {})),
           "generation": None, "genome_key": None, "steps": (result or {}).get("steps"),
           "hyperparameters": run["hyperparameters"], "run": {k: run.get(k) for k in
                                                             ("best", "last", "episodes", "steps_done", "complete",
                                                              "wall_s", "versions")}}
    return doc, model
