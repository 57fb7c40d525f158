"""scipy models of the report's modelling section (2.4-2.10), SI units.

``MODELS`` maps a name to a :class:`~swingbullet.theory.base.ModelSpec`
(params dataclass with units, run function, plot function); ``swingbullet model``
lists and runs them. The validator calls the run functions directly, in
particular :func:`run_length_history` and :func:`run_body_history`, which take
recorded arrays.
"""

from __future__ import annotations

from .base import ModelSpec, Trajectory, build_params, describe_params
from .hinged import HingedParams, run_hinged
from .pendulum import (AdaptivePendulumParams, DampedPendulumParams, LengthHistoryParams, SinePendulumParams,
                       SquarePendulumParams, run_adaptive_pendulum, run_damped_pendulum, run_length_history,
                       run_length_history_cli, run_sine_pendulum, run_square_pendulum)
from .plots import plot_trajectory
from .seated import (BarbellParams, BodyHistoryParams, SeedSeatedParams, run_barbell, run_body_history,
                     run_body_history_cli, run_seed_seated)

_SPECS = (
    ModelSpec("damped_pendulum", "damped simple pendulum (report 2.6.1, fig. 7)",
              DampedPendulumParams, run_damped_pendulum, plot_trajectory),
    ModelSpec("pendulum_sine", "pendulum with sinusoidal length (report 2.6.2, figs 8-9)",
              SinePendulumParams, run_sine_pendulum, plot_trajectory),
    ModelSpec("pendulum_square", "pendulum with the smooth square-wave length of eq. 18 (report 2.6.3-2.6.4, "
              "figs 11-14; delta = 0.01 / 0.1 / 0.5)", SquarePendulumParams, run_square_pendulum, plot_trajectory),
    ModelSpec("pendulum_adaptive", "pendulum switching length on its turning points and zero crossings "
              "(report 2.6.5, fig. 15)", AdaptivePendulumParams, run_adaptive_pendulum, plot_trajectory),
    ModelSpec("pendulum_history", "pendulum driven by a recorded length history (CSV)",
              LengthHistoryParams, run_length_history_cli, plot_trajectory),
    ModelSpec("hinged_standing", "hinged double-pendulum standing model, driven lower length "
              "(report 2.5, 2.6.6, figs 16-17; derived afresh)", HingedParams, run_hinged, plot_trajectory),
    ModelSpec("barbell", "seated barbell, eq. 58, driven by sine / square body rotation (report 2.10, figs 21-25)",
              BarbellParams, run_barbell, plot_trajectory),
    ModelSpec("body_history", "seated rigid body, eq. 58, driven by a recorded body angle (CSV)",
              BodyHistoryParams, run_body_history_cli, plot_trajectory),
    ModelSpec("seated_seed_lagrangian", "the report's seated Lagrangian model (2.8, eq. 36/47 corrected)",
              SeedSeatedParams, run_seed_seated, plot_trajectory),
)

MODELS: dict[str, ModelSpec] = {s.name: s for s in _SPECS}

__all__ = ["MODELS", "ModelSpec", "Trajectory", "build_params", "describe_params", "plot_trajectory",
           "run_adaptive_pendulum", "run_barbell", "run_body_history", "run_damped_pendulum", "run_hinged",
           "run_length_history", "run_seed_seated", "run_sine_pendulum", "run_square_pendulum",
           "AdaptivePendulumParams", "BarbellParams", "BodyHistoryParams", "DampedPendulumParams", "HingedParams",
           "LengthHistoryParams", "SeedSeatedParams", "SinePendulumParams", "SquarePendulumParams"]
