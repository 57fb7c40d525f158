"""Servo references that agree with the standing rider's closed hand loop (``standing.arm_targets = loop``).

With its feet on the seat and its hands on the rope the standing stickman is a closed planar loop of
six hinges (ankle, knee, hip, shoulder, elbow and the hand on the rope) and five links: three degrees
of freedom. Five position servos, each chasing its own target at its own speed, over-determine it:
whenever the five references disagree with the loop (every posture change, since each joint's
reference reaches its target at a different time), the servos push against one another at their
torque caps and the loop's constraint force takes up the difference. Such internal torques do no net
work (sum_j tau_j qdot_j = 0 for torques the loop absorbs), so one joint's positive work is another's
negative work: work *passed between joints*, which a per-joint metabolic estimate bills twice.

Here the legs lead and the arms follow:

- the ankle, knee and hip references move in step: each joint's speed is scaled by its share of the
  largest remaining distance, so all three arrive together on the straight line in joint space
  (the synchronised point-to-point move of industrial robot arms; Craig 2005, *Introduction to
  Robotics*, 3rd ed., sec. 7.3) instead of one after another;
- the shoulder and elbow references are the two-link inverse kinematics (law of cosines) from the
  shoulder, where the legs' references put it, to the grip: the posture the loop allows. The arm
  outputs of a controller are not used.

So the five references are one posture of the loop at every control step. Pure geometry (angles in
rad, lengths in m, the seat frame and signs of :mod:`swingbullet.posture`); valid on the rigid rod,
where the grip is fixed in the seat frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

from .bodies import Segment

LEADERS = ("ankle", "knee", "hip")
FOLLOWERS = ("shoulder", "elbow")


@dataclass(frozen=True)
class LoopCoupling:
    """The standing rider's hand loop as the servos need it.

    leaders: positions (in the actuated-joint order) of ankle, knee, hip, which move in step;
    followers: positions of shoulder and elbow, whose references :meth:`follow` computes;
    lengths: shank, thigh, torso, upper arm, forearm, m; grip_height: hands above the ankle, m;
    shoulder_range, elbow_range: (lower, upper) the follower references are kept in, rad.
    """
    leaders: tuple[int, int, int]
    followers: tuple[int, int]
    lengths: tuple[float, float, float, float, float]
    grip_height: float
    shoulder_range: tuple[float, float]
    elbow_range: tuple[float, float]

    def arms(self, ankle: float, knee: float, hip: float) -> tuple[float, float]:
        """(shoulder, elbow) that put the hand on the grip for these leg angles, rad.

        Out of reach (the grip farther than the outstretched arm, or nearer than the folded one)
        the elbow is clamped to its range and the arm points at the grip.
        """
        l_sh, l_th, l_to, l1, l2 = self.lengths
        a_shank = -ankle
        a_thigh = a_shank + knee
        a_torso = a_thigh - hip
        # shoulder position; _dir(a) = (-sin a, cos a) as in posture.py
        sx = -(l_sh * math.sin(a_shank) + l_th * math.sin(a_thigh) + l_to * math.sin(a_torso))
        sz = l_sh * math.cos(a_shank) + l_th * math.cos(a_thigh) + l_to * math.cos(a_torso)
        dx, dz = -sx, self.grip_height - sz
        d2 = dx * dx + dz * dz
        c = (d2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
        elbow = math.acos(1.0 if c > 1.0 else (-1.0 if c < -1.0 else c))
        lo, hi = self.elbow_range
        elbow = lo if elbow < lo else (hi if elbow > hi else elbow)
        beta = math.atan2(-dx, dz)  # direction shoulder -> grip
        gamma = math.atan2(l2 * math.sin(elbow), l1 + l2 * math.cos(elbow))  # of shoulder -> hand, in the arm
        shoulder = beta - gamma - a_torso - math.pi
        slo, shi = self.shoulder_range
        mid = 0.5 * (slo + shi)
        shoulder = mid + math.remainder(shoulder - mid, 2.0 * math.pi)  # the turn nearest the range
        shoulder = slo if shoulder < slo else (shi if shoulder > shi else shoulder)
        return shoulder, elbow

    def follow(self, ref: list[float]) -> tuple[float, float]:
        """The followers' references for the actuated-joint reference vector ``ref``, rad."""
        a, k, h = self.leaders
        return self.arms(ref[a], ref[k], ref[h])


def loop_coupling(segments: Mapping[str, Segment], grip_height: float, joints: tuple[str, ...],
                  ranges: Mapping[str, tuple[float, float]]) -> LoopCoupling:
    """The coupling of a standing rider with actuated ``joints`` (names) and follower ``ranges``, rad."""
    pos = {n: joints.index(n) for n in LEADERS + FOLLOWERS}
    lengths = tuple(float(segments[n].length) for n in ("shank", "thigh", "torso", "upper_arm", "forearm"))
    return LoopCoupling(tuple(pos[n] for n in LEADERS), tuple(pos[n] for n in FOLLOWERS), lengths,
                        float(grip_height), tuple(ranges["shoulder"]), tuple(ranges["elbow"]))
