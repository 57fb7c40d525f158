"""Training configuration: TOML file -> :class:`TrainConfig` -> trainer; unknown keys refused.

A config file (``swingbullet train --config FILE``) has up to four tables::

    [train]                       # episode and run settings
    model = "seated"              # pendulum | standing | seated
    algo = "dqn"                  # dqn | ddpg | ppo | sac
    fitness = "eq73"              # reward preset (default: evolution's for the model)
    episode_s = 60.0              # s
    theta0_deg = 0.0              # deg
    theta0_noise_deg = 0.0        # deg, uniform start-angle jitter per episode
    action_type = "discrete"      # discrete | continuous (default: dqn discrete, others continuous)
    action_repeat = 1             # control steps each action is held for (frame skip)
    phase_obs = false             # append the swing's phase (phase_cos, phase_sin) to the observation
    steps = 100000                # environment steps (all workers together)
    eval_every = 20000            # steps between deterministic evaluations (best.zip)
    checkpoint_every = 20000      # steps between checkpoints (--resume)
    reward_scale = 0.001          # reward multiplier the learner sees (returns are logged unscaled)

    [algo]                        # hyperparameters (swingbullet.rl.algos.DEFAULTS[algo] keys)
    gamma = 0.97

    [params]                      # world parameters, dotted names as --param
    "sim.limits" = true

    [fitness]                     # preset weights (FitnessWeights)
    A = 1.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from ..errors import UserError
from ..evolution.fitness import FitnessWeights, get_preset
from ..params import read_toml
from ..riders import RIDERS
from ..workers import check_workers
from .algos import ACTIVATIONS, ALGOS, DEFAULTS, REWARD_SCALE


@dataclass(frozen=True)
class TrainConfig:
    """One training run. Steps count environment transitions over all workers."""
    algo: str = "ppo"
    model: str = "seated"
    fitness: str | None = None  # None: evolution's preset for the model
    episode_s: float | None = None  # s; None: evolution's episode for the model
    theta0_deg: float | None = None  # deg; None: evolution's start angle for the model
    theta0_noise_deg: float = 0.0  # deg
    action_type: str | None = None  # None: the algorithm's (dqn discrete, the others continuous)
    action_repeat: int = 1  # control steps each action is held for (frame skip)
    phase_obs: bool = False  # append the swing's phase to the observation (envs.actions.ObservationMap)
    steps: int = 100_000
    seed: int = 1
    workers: int = 1
    eval_every: int | None = None  # steps; None: every 10 episodes
    checkpoint_every: int | None = None  # steps; None: every 10 episodes
    reward_scale: float = REWARD_SCALE
    hyper: dict[str, Any] = field(default_factory=dict)  # overrides of DEFAULTS[algo]
    params: dict[str, Any] = field(default_factory=dict)  # dotted world parameters
    weights: dict[str, float] = field(default_factory=dict)  # FitnessWeights fields

    def hyperparameters(self) -> dict[str, Any]:
        h = dict(DEFAULTS[self.algo])
        h.update(self.hyper)
        return h

    def env_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of :class:`swingbullet.envs.SwingEnv` (model excluded)."""
        from .algos import ACTION_TYPE
        return {"params": dict(self.params), "episode_s": self.episode_s, "theta0_deg": self.theta0_deg,
                "theta0_noise_deg": self.theta0_noise_deg, "fitness": self.fitness,
                "weights": dict(self.weights), "action_type": self.action_type or ACTION_TYPE[self.algo],
                "action_repeat": self.action_repeat, "phase_obs": self.phase_obs}

    def as_dict(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "TrainConfig":
        return cls(**{f.name: d[f.name] for f in fields(cls) if f.name in d})


_TRAIN_KEYS = ("model", "algo", "fitness", "episode_s", "theta0_deg", "theta0_noise_deg", "action_type",
               "action_repeat", "phase_obs", "steps", "seed", "eval_every", "checkpoint_every", "reward_scale")


def load_config(path: Path | None, base: TrainConfig | None = None) -> TrainConfig:
    """Read a TOML config (or none) onto ``base``; refuses unknown tables and keys."""
    cfg = base or TrainConfig()
    if path is None:
        return cfg
    data = read_toml(path)
    unknown = set(data) - {"train", "algo", "params", "fitness"}
    if unknown:
        raise UserError(f"config file {path}: unknown table [{sorted(unknown)[0]}] (tables: train, algo, params, "
                        f"fitness)")
    train = data.get("train", {})
    for key in train:
        if key not in _TRAIN_KEYS:
            raise UserError(f"config file {path}: unknown key {key!r} in [train] (keys: {', '.join(_TRAIN_KEYS)})")
    cfg = replace(cfg, **train)
    return replace(cfg, hyper={**cfg.hyper, **data.get("algo", {})}, params={**cfg.params, **data.get("params", {})},
                   weights={**cfg.weights, **data.get("fitness", {})})


MAX_STEPS = 10**9  # environment steps of one run: ~3 years of 0.1 s decisions
_FLAGS = ("steps", "seed", "workers", "action_repeat")  # fields with a command-line flag of that name


def check(cfg: TrainConfig) -> TrainConfig:
    """Validate every field; UserError naming the bad one and what to do."""
    if cfg.algo not in ALGOS:
        raise UserError(f"unknown algorithm {cfg.algo!r}: choose one of {', '.join(ALGOS)}")
    if cfg.model not in RIDERS:
        raise UserError(f"unknown model {cfg.model!r}: choose one of {', '.join(RIDERS)}")
    if cfg.fitness is not None:
        get_preset(cfg.fitness)
    if not isinstance(cfg.phase_obs, bool):
        raise UserError(f"phase_obs must be true or false, got {cfg.phase_obs!r}")
    if cfg.action_type not in (None, "discrete", "continuous"):
        raise UserError(f"action_type must be discrete or continuous, got {cfg.action_type!r}")
    if cfg.algo == "dqn" and cfg.action_type == "continuous":
        raise UserError("dqn needs a discrete action space: set action_type = \"discrete\" (the report's actions), "
                        "or pick ddpg, ppo or sac for continuous actions")
    if cfg.algo in ("ddpg", "sac") and cfg.action_type == "discrete":
        raise UserError(f"{cfg.algo} needs a continuous action space: set action_type = \"continuous\", or pick "
                        f"dqn or ppo for the discrete actions")
    for name in ("steps", "seed", "workers", "action_repeat", "eval_every", "checkpoint_every"):
        v = getattr(cfg, name)
        if v is None and name in ("eval_every", "checkpoint_every"):
            continue
        if not isinstance(v, int) or isinstance(v, bool) or v < (0 if name == "seed" else 1):
            flag = "--" + name.replace("_", "-") if name in _FLAGS else name
            raise UserError(f"{flag} must be a whole number "
                            f"{'>= 0' if name == 'seed' else '>= 1'}, got {v!r}")
    check_workers(cfg.workers, cluster=False)
    if cfg.steps > MAX_STEPS:
        raise UserError(f"--steps must be at most {MAX_STEPS:,}, got {cfg.steps:,}")
    for name in ("episode_s", "theta0_deg", "theta0_noise_deg", "reward_scale"):
        v = getattr(cfg, name)
        if v is not None and (not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v)):
            raise UserError(f"{name} must be a number, got {v!r}")
    if cfg.theta0_deg is not None and abs(cfg.theta0_deg) > 180:
        raise UserError(f"theta0_deg must be at most 180 in magnitude (deg), got {cfg.theta0_deg}")
    if not 0 <= cfg.theta0_noise_deg <= 180:
        raise UserError(f"theta0_noise_deg must be between 0 and 180 (deg), got {cfg.theta0_noise_deg}")
    if cfg.episode_s is not None and cfg.episode_s <= 0:
        raise UserError(f"episode_s must be positive, got {cfg.episode_s}")
    if not cfg.reward_scale > 0:
        raise UserError(f"reward_scale must be positive, got {cfg.reward_scale}")
    known = DEFAULTS[cfg.algo]
    for key, val in cfg.hyper.items():
        if key not in known:
            raise UserError(f"[algo] {key!r} is not a {cfg.algo} hyperparameter here (known: {', '.join(known)})")
        if type(val) is not type(known[key]) and not (isinstance(known[key], float) and isinstance(val, int)):
            raise UserError(f"[algo] {key} must be like {known[key]!r}, got {val!r}")
    _check_ranges(cfg.hyper)
    _check_batch(cfg)
    if cfg.hyper.get("activation", "relu") not in ACTIVATIONS:
        raise UserError(f"[algo] activation {cfg.hyper['activation']!r}: choose one of {', '.join(ACTIVATIONS)}")
    FitnessWeights.from_mapping(cfg.weights)
    return cfg


# [algo] keys and the range each must lie in: (low, high, low included); counts are whole numbers >= low
_UNIT = {"gamma": (0.0, 1.0, False), "gae_lambda": (0.0, 1.0, True), "tau": (0.0, 1.0, False),
         "lr_decay": (0.0, 1.0, False), "eps_decay": (0.0, 1.0, False),
         "exploration_initial_eps": (0.0, 1.0, True), "exploration_final_eps": (0.0, 1.0, True)}
# positive / non-negative values and the most each may be: an Adam step above 1 (learning rate) drives the
# networks to NaN within a few updates; actions lie in [-1, 1], so noise of sd 2 drowns them
_POSITIVE = {"learning_rate": 1.0, "lr_min": 1.0, "clip_range": 10.0}
_NON_NEGATIVE = {"ent_coef": 10.0, "action_noise": 2.0}
_COUNTS = {"buffer_size": 1, "learning_starts": 0, "batch_size": 2, "train_freq": 1, "target_update_interval": 1,
           "n_steps": 2, "n_epochs": 1}
# the most a count may be (memory and run time: a replay buffer of 10^7 steps is ~1 GB of observations)
_COUNT_MAX = {"buffer_size": 10_000_000, "learning_starts": 1_000_000_000, "batch_size": 65_536,
              "train_freq": 1_000_000, "target_update_interval": 1_000_000_000, "n_steps": 1_000_000,
              "n_epochs": 1_000}


def _check_ranges(hyper: dict[str, Any]) -> None:
    """UserError naming the first [algo] value outside its range (SB3 would accept some and misbehave)."""
    for key, val in hyper.items():
        if isinstance(val, float) and not math.isfinite(val):
            raise UserError(f"[algo] {key} must be finite, got {val!r}")
        if key in _UNIT:
            lo, hi, lo_in = _UNIT[key]
            if not ((lo <= val if lo_in else lo < val) and val <= hi):
                raise UserError(f"[algo] {key} must be in {'[' if lo_in else '('}{lo:g}, {hi:g}], got {val!r}")
        elif key in _POSITIVE and not 0 < val <= _POSITIVE[key]:
            raise UserError(f"[algo] {key} must be in (0, {_POSITIVE[key]:g}], got {val!r}")
        elif key in _NON_NEGATIVE and not 0 <= val <= _NON_NEGATIVE[key]:
            raise UserError(f"[algo] {key} must be in [0, {_NON_NEGATIVE[key]:g}], got {val!r}")
        elif key in _COUNTS and not _COUNTS[key] <= val <= _COUNT_MAX[key]:
            raise UserError(f"[algo] {key} must be a whole number from {_COUNTS[key]} to {_COUNT_MAX[key]}, "
                            f"got {val!r}")
        elif key == "hidden" and not (val and all(isinstance(n, int) and not isinstance(n, bool)
                                                  and 1 <= n <= MAX_HIDDEN for n in val)):
            raise UserError(f"[algo] hidden must list layer sizes from 1 to {MAX_HIDDEN}, got {val!r}")


def _check_batch(cfg: TrainConfig) -> None:
    """UserError when a minibatch is larger than what it is drawn from (SB3 warns, then trains on less)."""
    hyper = cfg.hyperparameters()
    batch = hyper.get("batch_size")
    if batch is None:
        return
    if "n_steps" in hyper:  # on-policy: minibatches of one rollout (n_steps over all workers, >= 8 each)
        rollout = max(8, int(hyper["n_steps"]) // cfg.workers) * cfg.workers
        if batch > rollout:
            raise UserError(f"[algo] batch_size {batch} is larger than a rollout ({rollout} steps with n_steps "
                            f"{hyper['n_steps']} over {cfg.workers} workers): lower batch_size or raise n_steps")
    elif "buffer_size" in hyper and batch > hyper["buffer_size"]:
        raise UserError(f"[algo] batch_size {batch} is larger than buffer_size {hyper['buffer_size']}: "
                        f"lower batch_size or raise buffer_size")


MAX_HIDDEN = 4096  # units per hidden layer: [100000] * 3 asks torch for 40 GB
