"""The length-change count of the sweep's table and ``inspect``: every move, the first from the start posture included,
as the exact half-cycle map counts (10 from 10 to 90 deg with 2.5 / 3.5 m)."""

from __future__ import annotations

import math

import numpy as np
import pytest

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


def rising_anticipating_pump(spec, gain: float = 40.0) -> np.ndarray:
    """Weights of the GA's MLP ``spec`` (``inputs = rising``, sign output) for a hand-written pump that anticipates the
    bottom: stand while rising; while falling, stand once |theta_dot| / pi + max|theta| / (pi/2) > 1 (that is, before
    the bottom, earlier the larger the swing has been), and for good once the swing has reached 90 deg. One neuron
    per layer: the first takes rising + |theta_dot|/pi + max/(pi/2) (inputs 0, 2, 3; |theta| unused), the others pass
    its sign on."""
    w = np.zeros(spec.n_weights)
    k = 0
    for layer, (a, b) in enumerate(zip(spec.sizes[:-1], spec.sizes[1:])):
        m = w[k:k + a * b].reshape(a, b)  # a view
        if layer == 0:
            m[0, 0] = m[2, 0] = m[3, 0] = gain
        else:  # pass neuron 0 on, centred: sigmoid(0.5) offsets cancelled by the bias
            m[0, 0] = gain
            w[k + a * b] = -0.5 * gain
        k += a * b + b
    return w


def test_a_rising_network_that_anticipates_reaches_90_deg_in_fewer_changes_than_bangbang():
    """The target "median length changes to 90 deg at most 11" is reachable in the ``inputs = rising`` representation
    (the shipped ga_pendulum_rising.ini's network: 4 rising inputs, 25 x 25 sigmoid, tanh sign output): a hand-set
    network of it that stands before the bottom reaches 90 deg in 10 length changes, every move counted (bang-bang,
    which stands exactly at the bottom, needs 12 here: its servo's 0.2-0.3 s move starts late), and then stops."""
    from swingbullet.episode import run_episode
    from swingbullet.evolution.fitness import FitnessWeights, eq71
    from swingbullet.evolution.network import MLP
    from swingbullet.evolution.representation import RepresentedController, RisingFeatures
    from swingbullet.evolution.run_config import load_run_config
    from swingbullet.params import load_params
    from swingbullet.world import SwingWorld
    from pathlib import Path
    rc = load_run_config(Path(__file__).resolve().parents[1] / "neat_configs" / "ga_pendulum_rising.ini")
    assert (rc.ga.inputs, rc.ga.output, rc.ga.binary_read) == ("rising", "binary", "sign")
    spec = rc.ga.mlp(4, 1)
    net = MLP(spec, rising_anticipating_pump(spec))
    with SwingWorld(load_params("pendulum", overrides={"sim.duration": 14.0})) as w:
        w.reset(math.radians(10.0))
        start = w.start_action
        high, low = (w.action_for(w.posture(p)) for p in w.rider.postures)
        rec = run_episode(w, RepresentedController(net, RisingFeatures(), 1, "binary_sign", (high, low)), 14.0,
                          energy=False)
    hit = np.nonzero(np.abs(np.degrees(rec.theta)) >= 90.0)[0]
    assert hit.size
    to_90 = count_length_moves(rec.action[: hit[0] + 1], start)
    assert to_90 <= 11
    assert count_length_moves(rec.action, start) == to_90  # no change after 90 deg
    n = count_pumps(rec.action)
    assert eq71(rec, FitnessWeights()).total == pytest.approx(80.0 ** 2 / math.sqrt(n))  # 10 -> 90 deg
    assert 6400 / math.sqrt(n) > 6400 / math.sqrt(11)  # above bang-bang-with-a-stop's best eq. 71 (1929.7)
