"""The deterministic evaluation episode of a training run (a row of ``eval.csv``; ``best.zip`` when it improves)."""

from __future__ import annotations

import math
from typing import Any

from ..riders import get_rider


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


__all__ = ["evaluate_policy"]
