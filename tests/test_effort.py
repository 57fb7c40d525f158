"""Effort functions against values worked out by hand for simple synthetic motions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swingbullet import effort, segmentation
from swingbullet.constants import G
from swingbullet.recording import Recording

DT = 0.01  # s, control period of the synthetic recordings


def make_recording(t, theta, com_radius=None, joints=None, work=None, tau_sq=None, hand_gap=None) -> Recording:
    """A Recording from a few arrays; ``joints`` maps name -> (T,) position (rad)."""
    t = np.asarray(t, dtype=float)
    n = t.size
    joints = joints or {"hip": np.zeros(n)}
    names = tuple(joints)
    q = np.column_stack([np.asarray(joints[k], dtype=float) for k in names])
    qd = np.gradient(q, t, axis=0)
    J = len(names)
    return Recording(
        t=t, theta=np.asarray(theta, dtype=float), theta_dot=np.gradient(theta, t),
        energy=np.zeros(n), com_radius=np.full(n, 2.0) if com_radius is None else np.asarray(com_radius),
        joint_names=names, joint_units=("rad",) * J, q=q, qd=qd, target=np.full((n, J), np.nan),
        tau=np.zeros((n, J)), work=np.zeros((n, J)) if work is None else np.asarray(work, dtype=float),
        tau_sq=np.zeros((n, J)) if tau_sq is None else np.asarray(tau_sq, dtype=float),
        friction_work=np.zeros(n), action=np.zeros((n, 1)),
        hand_gap=np.zeros(0) if hand_gap is None else np.asarray(hand_gap, dtype=float))


def ramp(t, t0, t1, q0, q1):
    """Piecewise-linear: q0 before t0, q1 after t1, straight in between."""
    return np.interp(t, [t0, t1], [q0, q1])


def assert_total_is_sum(e: effort.Effort):
    assert e.total == pytest.approx(sum(e.terms.values()), rel=1e-12, abs=1e-12)


def test_movements_linear_ramps():
    t = np.arange(0, 4 + DT / 2, DT)
    q = ramp(t, 1.0, 1.5, 0.0, 0.5) + ramp(t, 2.5, 3.25, 0.0, -1.0)
    moves = segmentation.movements(t, q, math.radians(2))
    assert [round(m.delta, 9) for m in moves] == [0.5, -1.0]
    assert [m.duration for m in moves] == pytest.approx([0.5, 0.75], rel=1e-9)


def test_standing_effort_by_hand():
    # m = 60 kg, efficiency 0.15, r_th = 0.2 m, r_a = 0.15 m, samples every 10 ms over 4 s.
    # theta = 0.3 sin(pi t): zero crossings at t = 0, 1, 2, 3, 4.
    # thigh: 0 -> 0.5 rad during 1.0-1.5 s:           0.21*60*0.2^2*(0.5/0.5)^2 = 0.504 J
    # arm: 0 -> -1 rad in 0.25 s (2.0-2.25), back in 0.5 s (3.0-3.5):
    #                                                  0.114*60*0.15^2*(16 + 4) = 3.078 J
    # stand: com radius 2.0 -> 1.6 m during 1.2-1.6 s; previous half period [0, 1] has
    #        theta_max = 0.3:                          60*9.81*(3 - 2 cos 0.3)*0.4
    # squat: 1.6 -> 2.0 m during 2.5-2.9 s, midpoint 2.7 s, theta = 0.3 sin(2.7 pi),
    #        a_s = 4*0.4/0.4^2 = 10 m/s^2:             60*(10 + 9.81 cos theta)*0.4
    # every term / 0.15.
    t = np.arange(0, 4 + DT / 2, DT)
    theta = 0.3 * np.sin(math.pi * t)
    r = 2.0 + ramp(t, 1.2, 1.6, 0.0, -0.4) + ramp(t, 2.5, 2.9, 0.0, 0.4)
    rec = make_recording(t, theta, r, {"hip": ramp(t, 1.0, 1.5, 0, 0.5),
                                       "shoulder": ramp(t, 2.0, 2.25, 0, -1) + ramp(t, 3.0, 3.5, 0, 1)})
    e = effort.standing_effort(rec, mass=60.0, thigh_radius=0.2, arm_radius=0.15, seat_distance=2.6)
    th_sq = 0.3 * math.sin(2.7 * math.pi)
    k = 1 / 0.15
    assert e.terms["thigh_rotation"] == pytest.approx(0.504 * k, rel=1e-6)
    assert e.terms["arm_rotation"] == pytest.approx(3.078 * k, rel=1e-6)
    assert e.terms["stand"] == pytest.approx(60 * G * (3 - 2 * math.cos(0.3)) * 0.4 * k, rel=1e-6)
    assert e.terms["squat"] == pytest.approx(60 * (10 + G * math.cos(th_sq)) * 0.4 * k, rel=1e-6)
    assert set(e.terms) == {"thigh_rotation", "arm_rotation", "stand", "squat", "balance"}
    assert_total_is_sum(e)


def test_standing_balance_by_hand():
    # Centre of mass fixed 0.6 m above the feet (seat 2.6 m, radius 2.0 m), theta = 0.3 sin(pi t)
    # over one period: four quarter swings, each |D cos| = 1 - cos 0.3 (the extremes are samples).
    # balance = 60*9.81*0.6*4*(1 - cos 0.3)/0.15; no movements, no stands.
    t = np.arange(0, 2 + DT / 2, DT)
    rec = make_recording(t, 0.3 * np.sin(math.pi * t), None, {"hip": np.zeros(t.size), "shoulder": np.zeros(t.size)})
    e = effort.standing_effort(rec, mass=60.0, thigh_radius=0.2, arm_radius=0.15, seat_distance=2.6)
    assert e.terms["balance"] == pytest.approx(60 * G * 0.6 * 4 * (1 - math.cos(0.3)) / 0.15, rel=1e-9)
    assert e.terms["stand"] == e.terms["squat"] == e.terms["thigh_rotation"] == 0.0
    # efficiency is a parameter: 30 % halves the metabolic cost of 15 %
    e30 = effort.standing_effort(rec, mass=60.0, thigh_radius=0.2, arm_radius=0.15, seat_distance=2.6,
                                 efficiency=0.30)
    assert e30.total == pytest.approx(e.total / 2)


def _zigzag(t):
    """theta: 0 -> 0.1 (0-0.5 s) -> -0.2 (0.5-1.5 s) -> 0.3 (1.5-2.5 s); turning points at 0.5, 1.5."""
    return np.interp(t, [0, 0.5, 1.5, 2.5], [0, 0.1, -0.2, 0.3])


def test_seated_effort_by_hand():
    # legs: m = 8 kg, r = 0.25 m, 0 -> 1.2 rad during 0.6-1.2 s: rotation 8*0.25^2*(1.2/0.6)^2 = 2.0 J.
    # half periods between turning points [0, .5], [.5, 1.5], [1.5, 2.5]; cos(q + theta) at the ends:
    # cos 0, cos 0.1, cos(1.2 - 0.2), cos(1.2 + 0.3):
    # gravity = 8*9.81*0.25*((1 - cos .1) + |cos .1 - cos 1| + |cos 1 - cos 1.5|)
    t = np.arange(0, 2.5 + DT / 2, DT)
    rec = make_recording(t, _zigzag(t), None, {"knee": ramp(t, 0.6, 1.2, 0, 1.2)})
    e = effort.seated_effort(rec, [effort.Limb("legs", "knee", 8.0, 0.25)])
    grav = 8 * G * 0.25 * ((1 - math.cos(0.1)) + abs(math.cos(0.1) - math.cos(1.0))
                           + abs(math.cos(1.0) - math.cos(1.5)))
    assert e.terms["legs_rotation"] == pytest.approx(2.0, rel=1e-6)
    assert e.terms["legs_gravity"] == pytest.approx(grav, rel=1e-9)
    assert_total_is_sum(e)


def test_barbell_effort_by_hand():
    # m = 10 kg, a = 0.4 m, alpha 0 -> pi/2 in 0.5 s: rotation 2*10*0.4^2*(pi/2/0.5)^2 = 3.2 pi^2 J;
    # gravity 2*10*9.81*0.4*(1 - cos 0.3) over the zigzag (|D cos| telescopes to 1 - cos 0.3).
    t = np.arange(0, 2.5 + DT / 2, DT)
    e = effort.barbell_effort(t, _zigzag(t), ramp(t, 1.0, 1.5, 0, math.pi / 2), end_mass=10.0, arm=0.4)
    assert e.terms["rotation"] == pytest.approx(3.2 * math.pi ** 2, rel=1e-6)
    assert e.terms["gravity"] == pytest.approx(2 * 10 * G * 0.4 * (1 - math.cos(0.3)), rel=1e-9)
    assert_total_is_sum(e)


def test_step_effort_by_hand():
    # knee rate 2 rad/s on rows 1..10, else 0: sum qd^2 = 10*4 = 40; backward-difference
    # accelerations +-200 rad/s^2 on rows 1 and 11: sum = 2*200^2 = 80000.
    # B = 0.5, C = 1e-4: terms 20 and 8.
    t = np.arange(0, 0.3, DT)
    rec = make_recording(t, np.zeros(t.size), None, {"knee": np.zeros(t.size), "hip": np.zeros(t.size)})
    rec.qd[:, 0] = 0.0
    rec.qd[1:11, 0] = 2.0
    rec.qd[:, 1] = 0.0
    e = effort.step_effort(rec, {"knee": 0.5, "hip": 3.0}, {"knee": 1e-4})
    assert e.terms["B_knee"] == pytest.approx(20.0)
    assert e.terms["C_knee"] == pytest.approx(8.0)
    assert e.terms["B_hip"] == 0.0
    assert_total_is_sum(e)
    with pytest.raises(ValueError):
        effort.step_effort(rec, {"elbow": 1.0}, {})


def test_hand_foot_penalty():
    t = np.arange(0, 0.03, DT)
    rec = make_recording(t, np.zeros(3), hand_gap=[0.01, -0.02, 0.03])
    assert effort.hand_foot_penalty(rec, weight=10.0) == pytest.approx(0.6)
    assert effort.hand_foot_penalty(make_recording(t, np.zeros(3))) == 0.0


def test_work_metabolic_and_torque_squared():
    # work rows: positive 1 + 3 + 0.5 = 4.5 J, negative -2 - 1 = -3 J;
    # metabolic 4.5/0.15 + 3/1.2 = 30 + 2.5 = 32.5 J; tau^2 integrals per joint 6 and 1.
    t = np.arange(0, 0.04, DT)
    work = [[0, 0], [1, -2], [3, 0.5], [-1, 0]]
    tsq = [[0, 0], [1, 0.5], [2, 0.5], [3, 0]]
    rec = make_recording(t, np.zeros(4), joints={"hip": np.zeros(4), "knee": np.zeros(4)}, work=work, tau_sq=tsq)
    w = effort.mechanical_work(rec)
    assert w.terms["positive"] == pytest.approx(4.5) and w.terms["negative"] == pytest.approx(-3.0)
    assert w.total == pytest.approx(1.5)
    m = effort.metabolic_energy(rec)
    assert m.total == pytest.approx(32.5)
    assert effort.metabolic_energy(rec, efficiency=0.25).terms["positive"] == pytest.approx(18.0)
    ts = effort.torque_squared(rec)
    assert ts.terms == {"hip": 6.0, "knee": 1.0}
    for e in (w, m, ts):
        assert_total_is_sum(e)


def test_effort_terms_read_only():
    e = effort.Effort.of({"a": 1.0, "b": 2.0})
    with pytest.raises(TypeError):
        e.terms["a"] = 5.0  # type: ignore[index]
    assert e.total == 3.0
