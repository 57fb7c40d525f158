"""How many length changes a best genome makes, and how many until it first reaches 90 deg.

The counting rule (one for the sweep's ``table.md``, ``inspect`` and the README): every
length change the rider makes, **including the move from the start posture** to its first
action, is counted (:func:`swingbullet.recording.count_length_moves`). The pendulum starts
standing, at rest, at 10 deg; a rider whose first action is to squat has made one length change
before eq. 70/71's n (:func:`swingbullet.recording.count_pumps`, the changes between control
steps) sees any. The exact half-cycle map counts the same way (Wirkus, Rand & Ruina 1998,
:func:`swingbullet.analytic.pumps_to_reach`: the first act is the squat at the start, then a
stand and a squat per half cycle), which is where "10 length changes from 10 to 90 deg with
2.5 / 3.5 m" comes from; so no rider can need fewer than 10 by this count. Eq. 70/71's n keeps
the report's definition (so the fitness, and Table 4, compare like with like); by this rule a
rider makes n or n + 1 length changes in its episode.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

TARGET_DEG = 90.0  # deg: the amplitude the report's runs aimed at (pi/2)


@dataclass(frozen=True)
class LengthChanges:
    """A replayed episode's length changes, counted with the move from the start posture.

    Attributes:
        in_episode: every length change over the whole episode (eq. 71's n, plus 1 if the first
            action left the start posture).
        first_move: True if the first action left the start posture (that move is counted).
        to_target: length changes until the swing angle first reached ``target_deg``
            (NaN if it never did).
        target_deg: the amplitude aimed at, deg.
    """
    in_episode: int
    first_move: bool
    to_target: float
    target_deg: float


def replay_length_changes(doc: Mapping[str, Any], target_deg: float = TARGET_DEG) -> LengthChanges:
    """Replay best.json ``doc`` (a :class:`~swingbullet.evolution.best_doc.BestDocument` or its dict)
    over its evolution episode and count its length changes (see the module docstring)."""
    from ..episode import run_episode
    from ..evolution.genome_io import controller_from_best
    from ..params import load_params
    from ..recording import count_length_moves, count_pumps
    from ..world import SwingWorld
    d = doc.to_dict() if hasattr(doc, "to_dict") else doc
    overrides = dict(d.get("param_overrides", {}), **{"sim.duration": d["episode_s"]})
    with SwingWorld(load_params(d["model"], overrides=overrides)) as world:
        world.reset(math.radians(d["theta0_deg"]))
        start = world.start_action
        rec = run_episode(world, controller_from_best(d), d["episode_s"], energy=False)
    total = count_length_moves(rec.action, start)
    hit = np.nonzero(np.abs(np.degrees(rec.theta)) >= target_deg)[0]
    to = float(count_length_moves(rec.action[: hit[0] + 1], start)) if hit.size else math.nan
    return LengthChanges(total, total > count_pumps(rec.action), to, target_deg)


def run_length_changes(run_dir: Path, target_deg: float = TARGET_DEG) -> LengthChanges | None:
    """:func:`replay_length_changes` of ``run_dir/best.json``; None if the run has none yet."""
    from ..evolution.genome_io import read_best
    path = Path(run_dir) / "best.json"
    if not path.is_file():
        return None
    return replay_length_changes(read_best(path), target_deg)
