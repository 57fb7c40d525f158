"""One URDF body in a PyBullet client, looked up by name (part of the physics layer).

Loads the file (inertia from the URDF), indexes links and joints by name
(PyBullet numbers links depth-first, not in URDF order), checks the names the
rider needs, switches off what PyBullet adds by default (link damping, velocity
motors, soft joint limits, the 100 rad/s speed cap) and closes the hand-on-rope
loop with a point-to-point constraint.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ._bullet import BulletClient, pb, quiet_native_output
from .errors import UserError
from .urdf_builder import ModelGeometry

_GRIP_MAX_FORCE = 1e6  # N, hand-on-rope constraint strength (effectively unbreakable)
_LIMIT_FORCE = 1e7  # N or N m: joint stops that hold whatever a muscle does
_MAX_JOINT_SPEED = 1e4  # rad/s or m/s: PyBullet's default cap (100) silently clamps a flywheel


class BulletBody:
    """The loaded body: ``joint_index`` / ``link_index`` by name, link masses, inertias, the grip."""

    def __init__(self, client: BulletClient, path: Path, base_height: float, geometry: ModelGeometry,
                 rider: str) -> None:
        self._client = client
        self.path = path
        try:
            with quiet_native_output():
                self.id = client.loadURDF(str(path), basePosition=[0, 0, base_height], useFixedBase=True,
                                          flags=pb.URDF_USE_INERTIA_FROM_FILE)
        except pb.error:
            raise UserError(f"URDF {path} could not be loaded by PyBullet: check that it exists and is valid "
                            f"URDF") from None
        self._index_names(geometry, rider)
        self._configure_dynamics()
        self.grip_constraint = None
        self.grip_points: tuple | None = None  # (hand link, point on it, rope link, point on it), link frames
        if geometry.grip is not None:
            self._add_grip(geometry.grip)

    def _index_names(self, geometry: ModelGeometry, rider: str) -> None:
        c, body = self._client, self.id
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {"pivot": -1}
        for j in range(c.getNumJoints(body)):
            info = c.getJointInfo(body, j)
            self.joint_index[info[1].decode()] = j
            self.link_index[info[12].decode()] = j
        for name in geometry.rope_links + [geometry.seat_link] + geometry.rider_links:
            if name not in self.link_index:
                raise UserError(f"URDF {self.path} has no link named {name!r}, which the {rider} model needs")
        for name in geometry.body_joints:
            if name not in self.joint_index:
                raise UserError(f"URDF {self.path} has no joint named {name!r}, which the {rider} model needs")
        self.links = list(range(c.getNumJoints(body)))
        self.mass = np.array([c.getDynamicsInfo(body, j)[0] for j in self.links])
        self.inertia = np.array([c.getDynamicsInfo(body, j)[2] for j in self.links])
        names = {i: n for n, i in self.link_index.items()}
        rider_links = set(geometry.rider_links)
        self.rider_mask = np.array([names[j] in rider_links for j in self.links])

    def _configure_dynamics(self) -> None:
        c, body = self._client, self.id
        for j in [-1] + self.links:
            c.changeDynamics(body, j, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0)
        for j in self.links:
            # The default joint-limit impulse cap lets a fast limb run 0.3 m or 20 deg into its stop.
            c.changeDynamics(body, j, jointLimitForce=_LIMIT_FORCE)
            c.changeDynamics(body, j, maxJointVelocity=_MAX_JOINT_SPEED)
        n = c.getNumJoints(body)
        # Default velocity motors off (otherwise every joint is a brake).
        c.setJointMotorControlArray(body, list(range(n)), pb.VELOCITY_CONTROL,
                                    targetVelocities=[0.0] * n, forces=[0.0] * n)

    def _add_grip(self, grip: tuple) -> None:
        c, body = self._client, self.id
        hand_link, hand_pt, rope_link, rope_pt = grip
        hi, ri = self.link_index[hand_link], self.link_index[rope_link]
        # Constraint pivots are in each link's centre-of-mass frame.
        hand_com = np.array(c.getDynamicsInfo(body, hi)[3])
        rope_com = np.array(c.getDynamicsInfo(body, ri)[3])
        self.grip_points = (hi, np.array(hand_pt), ri, np.array(rope_pt))
        self.grip_constraint = c.createConstraint(
            body, hi, body, ri, pb.JOINT_POINT2POINT, [0, 0, 0],
            (np.array(hand_pt) - hand_com).tolist(), (np.array(rope_pt) - rope_com).tolist())
        c.changeConstraint(self.grip_constraint, maxForce=_GRIP_MAX_FORCE)

    def movable_joints(self) -> list[int]:
        """Indices of every joint that is not fixed, in URDF order."""
        c = self._client
        return [j for j in range(c.getNumJoints(self.id)) if c.getJointInfo(self.id, j)[2] != pb.JOINT_FIXED]

    def joint_limits(self, name: str) -> tuple[float, float, bool]:
        """(lower, upper, prismatic) of a joint as the URDF gives it (lower > upper: no limit)."""
        info = self._client.getJointInfo(self.id, self.joint_index[name])
        return float(info[8]), float(info[9]), info[2] == pb.JOINT_PRISMATIC

    def hand_gap(self) -> float:
        """Distance between the hand and its grip point on the rope, m (0 without a grip)."""
        if self.grip_constraint is None:
            return 0.0
        hi, hp, ri, rp = self.grip_points
        c = self._client
        hs = c.getLinkState(self.id, hi, computeForwardKinematics=1)
        rs = c.getLinkState(self.id, ri, computeForwardKinematics=1)
        ph = np.array(hs[4]) + np.array(c.getMatrixFromQuaternion(hs[5])).reshape(3, 3) @ hp
        pr = np.array(rs[4]) + np.array(c.getMatrixFromQuaternion(rs[5])).reshape(3, 3) @ rp
        return float(np.linalg.norm(ph - pr))
