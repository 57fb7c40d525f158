"""Planar kinematics of the riders in the seat frame, and loop-closing postures.

Pure geometry (no PyBullet): joint angles -> segment end points and centre of
mass, and the solver that finds the ankle, shoulder and elbow angles that put
the hands on the rope with the centre of mass over the feet. Angles in rad,
lengths in m, positions ``(x, z)`` in the seat frame (origin at the seat top
centre, x forward, z up). Sign conventions match ``urdf_builder``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares

from .bodies import Segment


def _dir(alpha: float) -> np.ndarray:
    """Unit vector at ``alpha`` rad counter-clockwise from +z, as (x, z)."""
    return np.array([-math.sin(alpha), math.cos(alpha)])


def standing_points(seg: dict[str, Segment], q: dict[str, float]) -> dict[str, np.ndarray]:
    """Joint positions and COM of the standing stickman for angles ``q`` (rad)."""
    a_shank = -q["ankle"]
    a_thigh = a_shank + q["knee"]
    a_torso = a_thigh - q["hip"]
    a_ua = a_torso + math.pi + q["shoulder"]
    a_fa = a_ua + q["elbow"]
    p = {"ankle": np.zeros(2)}
    p["knee"] = p["ankle"] + seg["shank"].length * _dir(a_shank)
    p["hip"] = p["knee"] + seg["thigh"].length * _dir(a_thigh)
    p["shoulder"] = p["hip"] + seg["torso"].length * _dir(a_torso)
    p["elbow"] = p["shoulder"] + seg["upper_arm"].length * _dir(a_ua)
    p["hand"] = p["elbow"] + seg["forearm"].length * _dir(a_fa)
    head = p["shoulder"] + seg["head"].radius * _dir(a_torso)
    coms = {"shank": (p["ankle"] + p["knee"]) / 2, "thigh": (p["knee"] + p["hip"]) / 2,
            "torso": (p["hip"] + p["shoulder"]) / 2, "upper_arm": (p["shoulder"] + p["elbow"]) / 2,
            "forearm": (p["elbow"] + p["hand"]) / 2, "head": head}
    total = sum(seg[n].mass for n in coms)
    p["com"] = sum(seg[n].mass * c for n, c in coms.items()) / total
    return p


def solve_standing(seg: dict[str, Segment], grip_height: float, knee: float, hip: float,
                   limits: dict[str, tuple[float, float]]) -> dict[str, float]:
    """Ankle, shoulder and elbow angles (rad) closing the hand loop with the COM over the ankle.

    Raises ValueError when no posture within the joint limits closes the loop.
    """
    grip = np.array([0.0, grip_height])
    names = ("ankle", "shoulder", "elbow")

    def residual(x: np.ndarray) -> np.ndarray:
        q = {"knee": knee, "hip": hip, **dict(zip(names, x))}
        p = standing_points(seg, q)
        return np.concatenate([p["hand"] - grip, [p["com"][0]]])

    lo = [limits[n][0] for n in names]
    hi = [limits[n][1] for n in names]
    best = None
    for elbow0 in (0.5, 1.5, 2.3):
        x0 = np.clip([0.0, 2.0, elbow0], np.add(lo, 1e-6), np.subtract(hi, 1e-6))
        sol = least_squares(residual, x0, bounds=(lo, hi), xtol=1e-14, ftol=1e-14, gtol=1e-14)
        if best is None or sol.cost < best.cost:
            best = sol
    if best.cost > 1e-10:
        raise ValueError(f"no standing posture closes the hand loop for knee {math.degrees(knee):.0f} deg, "
                         f"hip {math.degrees(hip):.0f} deg (residual {math.sqrt(2 * best.cost):.3f} m)")
    return {"knee": knee, "hip": hip, **dict(zip(names, (float(v) for v in best.x)))}


def seated_points(seg: dict[str, Segment], q: dict[str, float], hip_xz: tuple[float, float],
                  shoulder_z: float) -> dict[str, np.ndarray]:
    """Shoulder, elbow and hand positions of the seated rider's arms."""
    a_trunk = -q["hip"]
    hip = np.array(hip_xz)
    p = {"hip": hip, "shoulder": hip + shoulder_z * _dir(a_trunk)}
    a_ua = a_trunk + math.pi + q["shoulder"]
    p["elbow"] = p["shoulder"] + seg["upper_arm"].length * _dir(a_ua)
    p["hand"] = p["elbow"] + seg["forearm"].length * _dir(a_ua + q["elbow"])
    return p


def solve_seated_arms(seg: dict[str, Segment], grip_height: float, hip: float, hip_xz: tuple[float, float],
                      shoulder_z: float, limits: dict[str, tuple[float, float]]) -> dict[str, float]:
    """Shoulder and elbow angles (rad) that put the seated rider's hands on the rope at ``grip_height``."""
    grip = np.array([0.0, grip_height])

    def residual(x: np.ndarray) -> np.ndarray:
        p = seated_points(seg, {"hip": hip, "shoulder": x[0], "elbow": x[1]}, hip_xz, shoulder_z)
        return p["hand"] - grip

    lo = [limits["shoulder"][0], limits["elbow"][0]]
    hi = [limits["shoulder"][1], limits["elbow"][1]]
    best = None
    for x0 in ((1.5, 0.3), (2.5, 1.0), (1.0, 1.5)):
        sol = least_squares(residual, np.clip(x0, np.add(lo, 1e-6), np.subtract(hi, 1e-6)),
                            bounds=(lo, hi), xtol=1e-14, ftol=1e-14, gtol=1e-14)
        if best is None or sol.cost < best.cost:
            best = sol
    if best.cost > 1e-10:
        raise ValueError(f"the seated rider's hands cannot reach the rope at {grip_height:.2f} m "
                         f"(residual {math.sqrt(2 * best.cost):.3f} m)")
    return {"shoulder": float(best.x[0]), "elbow": float(best.x[1])}
