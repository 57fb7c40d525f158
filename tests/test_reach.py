"""The length-change count of the sweep's table and ``inspect``: every move, the first from the start posture included,
as the exact half-cycle map counts (10 from 10 to 90 deg with 2.5 / 3.5 m)."""

from __future__ import annotations

import math

import numpy as np

from swingbullet.analytic import pumps_to_reach, standing_half_cycle
from swingbullet.recording import count_length_moves, count_pumps

STAND, SQUAT = -1.0, 1.0  # the pendulum's length action: -1 short (stand), +1 long (squat)


def test_the_first_move_from_the_start_posture_is_counted():
    acts = np.array([[SQUAT], [SQUAT], [STAND], [STAND], [SQUAT]])
    assert count_pumps(acts) == 2  # eq. 71's n: changes between control steps
    assert count_length_moves(acts, np.array([STAND])) == 3  # + the squat out of the start posture
    assert count_length_moves(acts, np.array([SQUAT])) == 2  # started where it first aims: no move
    assert count_length_moves(np.zeros((0, 1)), np.array([STAND])) == 0
    assert count_length_moves(np.array([[STAND, 0.3]]), np.array([STAND, 0.0])) == 0  # first channel only


def test_the_exact_map_policy_counts_as_the_map_does():
    """The map's policy from rest, standing, at 10 deg: squat at each turning point, stand at each bottom. Counted
    this way it makes pumps_to_reach's 10 length changes to 90 deg; eq. 71's n sees 9 of them."""
    lq, ls = 3.5, 2.5
    need = pumps_to_reach(math.radians(10.0), math.radians(90.0), lq, ls)
    assert (need.half_cycles, need.length_changes) == (5, 10)
    th, acts = math.radians(10.0), []
    for _ in range(need.half_cycles):  # one control row per decision: squat at the turning point, stand at the bottom
        acts += [[SQUAT], [STAND]]
        th = standing_half_cycle(th, lq, ls)
    assert th >= math.radians(90.0)
    acts = np.array(acts)
    assert count_length_moves(acts, np.array([STAND])) == need.length_changes == 10
    assert count_pumps(acts) == 9


def test_bangbang_in_the_world_needs_more_than_the_map():
    """PyBullet's pendulum under bang-bang (stand while rising) from 10 deg: its length changes to 90 deg, every move
    counted, are at least the exact map's 10 (the servo's finite speed loses a little each half cycle)."""
    from swingbullet.controllers import make_controller
    from swingbullet.episode import run_episode
    from swingbullet.params import load_params
    from swingbullet.world import SwingWorld
    with SwingWorld(load_params("pendulum", overrides={"sim.duration": 14.0})) as w:
        w.reset(math.radians(10.0))
        start = w.start_action
        rec = run_episode(w, make_controller("bangbang", w), 14.0, energy=False)
    assert start[0] == STAND  # the pendulum starts standing
    hit = np.nonzero(np.abs(np.degrees(rec.theta)) >= 90.0)[0]
    assert hit.size
    moves = count_length_moves(rec.action[: hit[0] + 1], start)
    assert moves == count_pumps(rec.action[: hit[0] + 1]) + 1  # its first act is the squat
    assert 10 <= moves <= 13
