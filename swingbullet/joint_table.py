"""A world's actuated-joint table: which joints the controller sees, and where the muscles read them.

Part of the physics layer (it holds PyBullet joint indices, from :class:`~.bullet_body.BulletBody`'s
by-name lookup). Owns the bookkeeping between the rider's named joints and those indices: the actuated
joints (:class:`JointInfo`: range, torque cap, unit), a joint's range (URDF stops or the rider's
configured range), which joints are torque-driven, the dry-friction joints, and the order in which the
muscle loop reads joint states (:class:`~.pd_muscles.MuscleLayout`). Set-up only: built once per
:class:`~.world.SwingWorld`; nothing here runs per step.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .pd_muscles import MuscleLayout

if TYPE_CHECKING:
    from .bullet_body import BulletBody
    from .params import Params
    from .riders import Rider
    from .urdf_builder import ModelGeometry


@dataclass(frozen=True)
class JointInfo:
    """One actuated body joint as the controller sees it."""
    name: str
    lower: float  # rad (or m for the pendulum length)
    upper: float
    max_effort: float  # N m (or N)
    unit: str  # "rad" or "m"
    torque_only: bool  # driven by torque even in target mode (the flywheel)
    limited: bool = True  # the URDF has stops (False: continuous; lower / upper are the configured range)


@dataclass(frozen=True)
class JointTable:
    """The actuated joints of one body and the muscle loop's indices (PyBullet joint indices).

    joints / names: the actuated joints in controller order; jidx: their PyBullet indices;
    lower / upper: (nj,) their ranges, rad (m); torque_mask: (nj,) True where the action is a torque
    fraction (torque mode, or a torque-only joint); pivot: the pivot joint's index; read: the joints
    whose state the muscle loop reads (actuated, then the pivot, then friction joints, then, for the
    servo muscles, every movable joint); pivot_pos: the pivot's position in ``read``; muscles: the
    layout both muscle models are built from.
    """
    joints: list[JointInfo]
    names: tuple[str, ...]
    jidx: list[int]
    lower: np.ndarray
    upper: np.ndarray
    torque_mask: np.ndarray
    pivot: int
    read: list[int]
    pivot_pos: int
    muscles: MuscleLayout


def joint_range(body: "BulletBody", rider: "Rider", params: "Params", name: str) -> tuple[float, float]:
    """(lower, upper) of a body joint: its URDF limits, or the rider's configured range, rad (m)."""
    lo, hi, _ = body.joint_limits(name)
    return (lo, hi) if lo <= hi else rider.configured_range(params, name)


def build_joint_table(params: "Params", rider: "Rider", geometry: "ModelGeometry", body: "BulletBody",
                      dt: float, implicit: bool) -> JointTable:
    """The joint table of ``body`` (``dt``: the physics step, s; ``implicit``: PyBullet's servo muscles,
    which read every movable joint for the planar kinematics)."""
    p = params
    caps = rider.joint_caps(p)
    torque_only = rider.torque_only(p)
    joints: list[JointInfo] = []
    for name in [n for n in geometry.body_joints if n in caps]:
        lo, hi = joint_range(body, rider, p, name)
        file_lo, file_hi, prismatic = body.joint_limits(name)
        joints.append(JointInfo(name, lo, hi, caps[name], "m" if prismatic else "rad", name in torque_only,
                                file_lo <= file_hi))
    names = tuple(j.name for j in joints)
    index = body.joint_index
    jidx = [index[n] for n in names]
    lo_a = np.array([j.lower for j in joints])
    hi_a = np.array([j.upper for j in joints])
    gains = rider.gains(p, names)
    # PD targets span the joint range (the pendulum's length targets reach past its stops).
    over = np.array(gains.overdrive, dtype=float)
    torque_mask = np.array([p.sim.control_mode == "torque" or j.torque_only for j in joints])
    # Ragdoll (the report's ragdollEnabled): the rider's limp muscles off.
    limp = [bool(p.sim.ragdoll) and lp for lp in gains.limp]
    pivot = index["pivot"]
    fr = rider.friction(p)
    # Dry friction: a velocity motor with target 0 and the friction torque as its cap.
    fric_joints = [(pivot, fr.pivot_coulomb)] if fr.pivot_coulomb > 0 else []
    if fr.joint > 0:
        fric_joints += [(index[n], fr.joint) for n in geometry.body_joints]
    # Joints whose state the hot loop reads: actuated, then the pivot, then friction joints.
    read = list(dict.fromkeys(jidx + [pivot] + [j for j, _ in fric_joints]))
    if implicit:  # the servo reads every movable joint (for the planar kinematics)
        read = list(dict.fromkeys(read + body.movable_joints()))
    pos = {j: k for k, j in enumerate(read)}
    layout = MuscleLayout(
        jidx=jidx, read=read, pivot=pivot, pivot_pos=pos[pivot], fric=fric_joints,
        fric_pos=[pos[j] for j, _ in fric_joints], viscous=fr.pivot_viscous, kp=[float(x) for x in gains.kp],
        kd=[float(x) for x in gains.kd], cap=[j.max_effort for j in joints],
        ref_step=[s * dt for s in gains.max_speed],
        pd_joint=[not (bool(t) or lp) for t, lp in zip(torque_mask, limp)], limp=limp,
        tlo=lo_a - over, thi=hi_a + over)
    return JointTable(joints, names, jidx, lo_a, hi_a, torque_mask, pivot, read, pos[pivot], layout)
