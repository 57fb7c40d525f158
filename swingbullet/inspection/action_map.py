"""Action maps: what each joint does against swing angle and rate (the report's figures 55/56).

Two views, one figure (``action_map.png``):

- *episode*: the recorded (theta, theta_dot) trajectory, each point coloured
  by the joint's PD target (deg, or m for the pendulum length; torque-driven
  joints: the commanded torque, N m), one panel per joint, plus the torque;
- *policy* (memoryless controllers only, e.g. feed-forward networks): the
  controller's action on a grid of (theta, theta_dot) with the body held in
  its start posture at rest, so the switching lines can be read off directly.
  A recurrent network's output depends on its history, so it has no policy map.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..recording import Recording

GRID = 41  # points per axis of the policy grid


def policy_grid(controller: Any, template_obs: np.ndarray, theta_max: float, rate_max: float,
                n: int = GRID) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(theta (n,) rad, theta_dot (n,) rad/s, actions (n, n, A)) of a memoryless controller.

    ``template_obs`` gives the joint part of the observation (start posture, at rest).
    """
    th = np.linspace(-theta_max, theta_max, n)
    rate = np.linspace(-rate_max, rate_max, n)
    out = None
    for i, r in enumerate(rate):
        for j, t in enumerate(th):
            obs = np.array(template_obs, dtype=float)
            obs[0], obs[1] = t, r
            controller.reset()
            a = np.asarray(controller.act(obs), dtype=float)
            if out is None:
                out = np.zeros((n, n, a.size))
            out[i, j] = a
    return th, rate, out


def _joint_display(rec: Recording, j: int) -> tuple[np.ndarray, str]:
    unit = rec.joint_units[j]
    tgt = rec.target[:, j]
    if np.all(np.isnan(tgt[1:])):
        eff = "N" if unit == "m" else "N m"
        return rec.tau[:, j], f"{rec.joint_names[j]} torque, {eff}"
    if unit == "m":
        return tgt, f"{rec.joint_names[j]} target, m"
    return np.degrees(tgt), f"{rec.joint_names[j]} target, deg"


def plot_action_map(rec: Recording, path: str | Path, policy: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
                    title: str = "") -> None:
    """Write the action map of ``rec`` (and of ``policy`` from :func:`policy_grid`) to ``path``.

    One row per joint; columns: the episode coloured by the joint's target, by its torque, and
    (memoryless controllers) the policy grid with the episode drawn over it.
    """
    from ..mpl import pyplot
    plt = pyplot()
    nj = len(rec.joint_names)
    cols = 3 if policy is not None else 2
    fig, axes = plt.subplots(nj, cols, figsize=(5.2 * cols, 3.6 * nj + 0.6), squeeze=False, layout="constrained")
    th, thd = np.degrees(rec.theta[1:]), np.degrees(rec.theta_dot[1:])
    for j in range(nj):
        val, label = _joint_display(rec, j)
        name = rec.joint_names[j]
        torque = f"{name} torque, {'N' if rec.joint_units[j] == 'm' else 'N m'}"
        for col, (c, lab, cmap) in enumerate(((val[1:], label, "viridis"), (rec.tau[1:, j], torque, "coolwarm"))):
            ax = axes[j, col]
            sc = ax.scatter(th, thd, c=c, s=3, cmap=cmap)
            fig.colorbar(sc, ax=ax, label=lab)
            ax.set_xlabel("swing angle, deg")
            ax.set_ylabel("swing rate, deg/s")
            ax.axhline(0, color="grey", lw=0.5)
            ax.axvline(0, color="grey", lw=0.5)
            ax.set_title(f"episode, coloured by {lab.split(',')[0]}", fontsize=10)
        if policy is not None:
            gth, grate, acts = policy
            ax = axes[j, 2]
            im = ax.pcolormesh(np.degrees(gth), np.degrees(grate), acts[:, :, j], cmap="RdBu_r", vmin=-1, vmax=1,
                               shading="auto")
            fig.colorbar(im, ax=ax, label=f"{name} action\n(-1 lower limit, +1 upper)")
            ax.plot(th, thd, color="black", lw=0.4, alpha=0.5)
            ax.set_xlabel("swing angle, deg")
            ax.set_ylabel("swing rate, deg/s")
            ax.set_title(f"policy for {name} (start posture, at rest),\nepisode in black", fontsize=10)
    fig.suptitle(title or "action map", fontsize=11)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def episode_ranges(rec: Recording) -> tuple[float, float]:
    """(theta_max rad, rate_max rad/s) covering the episode, with 10 % margin (at least 5 deg, 20 deg/s)."""
    tmax = max(float(np.max(np.abs(rec.theta))) * 1.1, math.radians(5.0))
    rmax = max(float(np.max(np.abs(rec.theta_dot))) * 1.1, math.radians(20.0))
    return tmax, rmax
