"""The riders: one module per swing model, and the registry the rest of the package asks.

``RIDERS`` maps a name (the CLI's ``--model``) to a :class:`~.base.Rider`;
:func:`register` adds one defined elsewhere (a plug-in or a test), and
:func:`get_rider` looks one up with a one-line error for an unknown name.
"""

from __future__ import annotations

from ..errors import UserError
from .base import (Channel, EpisodeDefaults, Friction, MuscleGains, PhaseStatement, RateAction, Rider, ServoConstants,
                   SwingRider)
from .pendulum import PendulumRider
from .seated import SeatedRider
from .standing import StandingRider

RIDERS: dict[str, Rider] = {}


def register(rider: Rider, replace: bool = False) -> Rider:
    """Add ``rider`` under ``rider.name``; refuses to shadow another rider unless ``replace``."""
    if not rider.name or "sim" not in rider.sections:
        raise ValueError(f"{rider!r}: a rider needs a name and a 'sim' parameter section")
    if rider.name in RIDERS and not replace and RIDERS[rider.name] is not rider:
        raise ValueError(f"a rider named {rider.name!r} is already registered")
    RIDERS[rider.name] = rider
    return rider


def unregister(name: str) -> None:
    """Remove a rider (tests that registered one clean up with this)."""
    RIDERS.pop(name, None)


def get_rider(name: str) -> Rider:
    """The registered rider ``name``; UserError naming the known ones otherwise."""
    try:
        return RIDERS[name]
    except KeyError:
        raise UserError(f"unknown model {name!r}: choose one of {', '.join(RIDERS)}") from None


def rider_names() -> tuple[str, ...]:
    """Names of the registered riders, in registration order (the CLI's --model choices)."""
    return tuple(RIDERS)


def model_help(prefix: str = "the rider") -> str:
    """``--model`` help text: one clause per registered rider."""
    return f"{prefix}: " + "; ".join(f"{r.name}: {r.description}" for r in RIDERS.values())


for _rider in (PendulumRider(), StandingRider(), SeatedRider()):
    register(_rider)

__all__ = ["RIDERS", "Channel", "EpisodeDefaults", "Friction", "MuscleGains", "PhaseStatement", "RateAction", "Rider",
           "ServoConstants", "SwingRider", "get_rider", "register", "model_help", "rider_names", "unregister"]
