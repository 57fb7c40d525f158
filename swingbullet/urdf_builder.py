"""URDF files of the swing models, built from parameters.

Conventions (all models): x forward (the rider faces +x), z up, every joint
axis along +-y so every model moves in the x-z plane. Angles are
counter-clockwise positive seen from -y for the swing (``theta > 0``: seat
forward); each body joint's axis sign is chosen so that anatomical flexion is
positive. Every link has an ``<inertial>`` (a link without one silently
weighs 1 kg in PyBullet). There are no collision shapes: contacts play no part.

The default-parameter files are shipped in ``urdf/`` (``swingbullet urdf``
rewrites them); the world writes the file for the current parameters into a
cache (:mod:`.urdf_cache`) and loads it.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

from .bodies import Segment, seated_segments, standing_segments
from .params import Params

AXIS_CCW = "0 -1 0"  # positive angle = counter-clockwise in the x-z picture (x right, z up)
AXIS_CW = "0 1 0"
_SEAT_THICKNESS = 0.04  # m
_ROPE_RADIUS = 0.01  # m, visual only
_LIMB_RADIUS = 0.04  # m, visual only
_POINT_INERTIA = 1e-6  # kg m^2: inertia of a point mass (the pendulum bob)


@dataclass
class ModelGeometry:
    """What the world needs to know besides the URDF itself.

    grip: (forearm link name, point in that link's frame, rope link name, point
    in its frame) of the hand-on-rope loop, or None.
    """
    urdf: str
    rope_links: list[str]
    seat_link: str
    rider_links: list[str]
    body_joints: list[str]
    grip: tuple[str, tuple[float, float, float], str, tuple[float, float, float]] | None = None
    segments: dict[str, Segment] = field(default_factory=dict)
    extra: dict[str, float] = field(default_factory=dict)


class UrdfWriter:
    """Tiny URDF writer: ``link`` (mass, COM, principal inertia, visual) and ``joint``; ``text()``.

    With :func:`cylinder`, :func:`sphere`, :func:`box`, :func:`rod_inertia` and
    :func:`add_swing` it is what a rider's ``build`` uses.
    """

    def __init__(self, name: str) -> None:
        self.root = ET.Element("robot", name=name)

    def link(self, name: str, mass: float, com: tuple[float, float, float],
             inertia: tuple[float, float, float], visual: ET.Element | None = None) -> None:
        link = ET.SubElement(self.root, "link", name=name)
        inertial = ET.SubElement(link, "inertial")
        ET.SubElement(inertial, "origin", xyz=_xyz(com), rpy="0 0 0")
        ET.SubElement(inertial, "mass", value=_f(mass))
        ET.SubElement(inertial, "inertia", ixx=_f(inertia[0]), iyy=_f(inertia[1]), izz=_f(inertia[2]),
                      ixy="0", ixz="0", iyz="0")
        if visual is not None:
            link.append(visual)

    def joint(self, name: str, jtype: str, parent: str, child: str, origin: tuple[float, float, float],
              axis: str = AXIS_CCW, limit: tuple[float, float] | None = None, effort: float = 0.0) -> None:
        j = ET.SubElement(self.root, "joint", name=name, type=jtype)
        ET.SubElement(j, "parent", link=parent)
        ET.SubElement(j, "child", link=child)
        ET.SubElement(j, "origin", xyz=_xyz(origin), rpy="0 0 0")
        if jtype != "fixed":
            ET.SubElement(j, "axis", xyz=axis)
            ET.SubElement(j, "dynamics", damping="0", friction="0")
        if limit is not None:
            ET.SubElement(j, "limit", lower=_f(limit[0]), upper=_f(limit[1]), effort=_f(effort),
                          velocity="10000")
        elif jtype in ("continuous", "revolute"):
            ET.SubElement(j, "limit", effort=_f(effort), velocity="10000")

    def text(self) -> str:
        ET.indent(self.root)
        return '<?xml version="1.0"?>\n' + ET.tostring(self.root, encoding="unicode") + "\n"


def _f(x: float) -> str:
    return f"{x:.9g}"


def _xyz(v: tuple[float, float, float]) -> str:
    return " ".join(_f(c) for c in v)


def _material(rgba: str) -> str:
    """A stable material name for a colour (URDF text must not change between runs)."""
    return "rgba_" + "_".join(f"{float(c):.2f}".replace(".", "") for c in rgba.split())


def cylinder(length: float, radius: float, center: tuple[float, float, float], along_x: bool = False,
              rgba: str = "0.8 0.6 0.4 1") -> ET.Element:
    vis = ET.Element("visual")
    ET.SubElement(vis, "origin", xyz=_xyz(center), rpy=f"0 {_f(math.pi / 2) if along_x else '0'} 0")
    geom = ET.SubElement(vis, "geometry")
    ET.SubElement(geom, "cylinder", length=_f(max(length, 1e-3)), radius=_f(radius))
    mat = ET.SubElement(vis, "material", name=_material(rgba))
    ET.SubElement(mat, "color", rgba=rgba)
    return vis


def sphere(radius: float, rgba: str) -> ET.Element:
    vis = ET.Element("visual")
    ET.SubElement(vis, "origin", xyz="0 0 0", rpy="0 0 0")
    geom = ET.SubElement(vis, "geometry")
    ET.SubElement(geom, "sphere", radius=_f(radius))
    mat = ET.SubElement(vis, "material", name=_material(rgba))
    ET.SubElement(mat, "color", rgba=rgba)
    return vis


def box(size: tuple[float, float, float], center: tuple[float, float, float], rgba: str) -> ET.Element:
    vis = ET.Element("visual")
    ET.SubElement(vis, "origin", xyz=_xyz(center), rpy="0 0 0")
    geom = ET.SubElement(vis, "geometry")
    ET.SubElement(geom, "box", size=_xyz(size))
    mat = ET.SubElement(vis, "material", name=_material(rgba))
    ET.SubElement(mat, "color", rgba=rgba)
    return vis


def rod_inertia(m: float, length: float) -> tuple[float, float, float]:
    """Uniform rod along z: (Ixx, Iyy, Izz) about its COM, kg m^2."""
    it = m * length ** 2 / 12.0
    return (it, it, max(1e-3 * it, 1e-9))


def _limb(u: UrdfWriter, seg: Segment, direction: float, rgba: str, along_x: bool = False) -> None:
    """A uniform rod link from its joint along +z (direction=+1) or -z (-1), or +x when along_x."""
    half = direction * seg.length / 2
    com = (half, 0.0, 0.0) if along_x else (0.0, 0.0, half)
    it, ia = seg.inertia_transverse, seg.inertia_axial
    inertia = (ia, it, it) if along_x else (it, it, ia)
    u.link(seg.name, seg.mass, com, inertia, cylinder(seg.length, _LIMB_RADIUS, com, along_x, rgba))


def _rope_lengths(params: Params, grip_height: float | None) -> list[float]:
    """Lengths of the rope links, top first (m). With a grip, the last link runs from the grip to the seat."""
    sw = params.swing
    if sw.kind == "rod":
        return [sw.length]
    n = sw.links
    if grip_height is None or n == 1:
        return [sw.length / n] * n
    upper = (sw.length - grip_height) / (n - 1)
    return [upper] * (n - 1) + [grip_height]


def add_swing(u: UrdfWriter, params: Params, grip_height: float | None) -> tuple[list[str], list[str], float]:
    """Pivot base, rope links and seat. Returns (rope link names, joint names, seat link name)."""
    sw = params.swing
    lengths = _rope_lengths(params, grip_height)
    u.link("pivot", 0.0, (0, 0, 0), (0, 0, 0), box((0.3, 0.6, 0.05), (0, 0, 0.03), "0.3 0.3 0.3 1"))
    parent, origin = "pivot", (0.0, 0.0, 0.0)
    names, joints = [], []
    for i, length in enumerate(lengths):
        name = "rod" if sw.kind == "rod" else f"rope_{i + 1}"
        m = sw.rope_mass * length / sw.length
        u.link(name, m, (0, 0, -length / 2), rod_inertia(m, length),
               cylinder(length, _ROPE_RADIUS, (0, 0, -length / 2), rgba="0.5 0.5 0.55 1"))
        jname = "pivot" if i == 0 else f"chain_{i + 1}"
        u.joint(jname, "continuous", parent, name, origin)
        names.append(name)
        joints.append(jname)
        parent, origin = name, (0.0, 0.0, -length)
    seat_inertia = (sw.seat_mass * (0.2 ** 2 + _SEAT_THICKNESS ** 2) / 12,
                    sw.seat_mass * (sw.seat_width ** 2 + _SEAT_THICKNESS ** 2) / 12,
                    sw.seat_mass * (sw.seat_width ** 2 + 0.2 ** 2) / 12)
    u.link("seat", sw.seat_mass, (0, 0, -_SEAT_THICKNESS / 2), seat_inertia,
           box((sw.seat_width, 0.2, _SEAT_THICKNESS), (0, 0, -_SEAT_THICKNESS / 2), "0.55 0.35 0.2 1"))
    u.joint("seat_fix", "fixed", parent, "seat", origin)
    return names, joints, lengths


def _rev(limits_on: bool) -> str:
    return "revolute" if limits_on else "continuous"


def _lim(limits_on: bool, lo_deg: float, hi_deg: float) -> tuple[float, float] | None:
    return (math.radians(lo_deg), math.radians(hi_deg)) if limits_on else None


def build_pendulum(params: Params) -> ModelGeometry:
    """The report's variable-length pendulum: rope angle, prismatic length, optional flywheel."""
    p = params.pendulum
    u = UrdfWriter("swingbullet_pendulum")
    u.link("pivot", 0.0, (0, 0, 0), (0, 0, 0), box((0.3, 0.6, 0.05), (0, 0, 0.03), "0.3 0.3 0.3 1"))
    it = p.rope_mass * p.l_stand ** 2 / 12
    u.link("rope", p.rope_mass, (0, 0, -p.l_stand / 2), (it, it, 1e-9),
           cylinder(p.l_stand, _ROPE_RADIUS, (0, 0, -p.l_stand / 2), rgba="0.5 0.5 0.55 1"))
    u.joint("pivot", "continuous", "pivot", "rope", (0, 0, 0))
    u.link("bob", p.mass, (0, 0, 0), (_POINT_INERTIA,) * 3, sphere(0.15, "0.85 0.3 0.25 1"))
    u.joint("length", "prismatic", "rope", "bob", (0, 0, 0), axis="0 0 -1",
            limit=(p.l_stand, p.l_squat), effort=p.length_force)
    joints = ["length"]
    links = ["bob"]
    if p.flywheel:
        i_axis = 0.5 * p.flywheel_mass * p.flywheel_radius ** 2
        i_dia = 0.25 * p.flywheel_mass * p.flywheel_radius ** 2
        vis = cylinder(0.03, p.flywheel_radius, (0, 0, 0), rgba="0.2 0.4 0.8 1")
        vis.find("origin").set("rpy", f"{_f(math.pi / 2)} 0 0")
        u.link("flywheel", p.flywheel_mass, (0, 0, 0), (i_dia, i_axis, i_dia), vis)
        u.joint("flywheel", "continuous", "bob", "flywheel", (0, 0, 0), effort=p.flywheel_torque)
        joints.append("flywheel")
        links.append("flywheel")
    return ModelGeometry(u.text(), ["rope"], "bob", links, joints)


def build_standing(params: Params) -> ModelGeometry:
    """Standing stickman on the seat, hands on the rope (a point-to-point loop)."""
    s = params.standing
    lim = params.sim.limits
    seg = standing_segments(s.height, s.mass)
    u = UrdfWriter("swingbullet_standing")
    ropes, _, lengths = add_swing(u, params, s.grip_height)
    skin, cloth = "0.9 0.75 0.6 1", "0.2 0.45 0.7 1"
    _limb(u, seg["shank"], +1, cloth)
    u.joint("ankle", _rev(lim), "seat", "shank", (0, 0, 0), AXIS_CW, _lim(lim, s.ankle_min_deg, s.ankle_max_deg),
            s.ankle_torque)
    _limb(u, seg["thigh"], +1, cloth)
    u.joint("knee", _rev(lim), "shank", "thigh", (0, 0, seg["shank"].length), AXIS_CCW,
            _lim(lim, s.knee_min_deg, s.knee_max_deg), s.knee_torque)
    _limb(u, seg["torso"], +1, "0.8 0.3 0.3 1")
    u.joint("hip", _rev(lim), "thigh", "torso", (0, 0, seg["thigh"].length), AXIS_CW,
            _lim(lim, s.hip_min_deg, s.hip_max_deg), s.hip_torque)
    head = seg["head"]
    u.link("head", head.mass, (0, 0, 0), (head.inertia_transverse,) * 3, sphere(head.radius, skin))
    u.joint("neck", "fixed", "torso", "head", (0, 0, seg["torso"].length + head.radius))
    _limb(u, seg["upper_arm"], -1, skin)
    u.joint("shoulder", _rev(lim), "torso", "upper_arm", (0, 0, seg["torso"].length), AXIS_CCW,
            _lim(lim, s.shoulder_min_deg, s.shoulder_max_deg), s.shoulder_torque)
    _limb(u, seg["forearm"], -1, skin)
    u.joint("elbow", _rev(lim), "upper_arm", "forearm", (0, 0, -seg["upper_arm"].length), AXIS_CCW,
            _lim(lim, s.elbow_min_deg, s.elbow_max_deg), s.elbow_torque)
    # Grip point on the lowest rope link, in that link's frame (its joint at the top).
    grip_z = -(lengths[-1] - s.grip_height)
    grip = ("forearm", (0.0, 0.0, -seg["forearm"].length), ropes[-1], (0.0, 0.0, grip_z))
    return ModelGeometry(u.text(), ropes, "seat",
                         ["shank", "thigh", "torso", "head", "upper_arm", "forearm"],
                         ["ankle", "knee", "hip", "shoulder", "elbow"], grip, seg,
                         {"grip_height": s.grip_height})


SEATED_HIP_X = -0.12  # m, hip joint behind the seat centre (the rope line)
SEATED_GRIP_FRACTION = 0.55  # grip height above the seat as a fraction of rider height


def build_seated(params: Params) -> ModelGeometry:
    """Seated rider: thigh on the seat, trunk on the hip, shank on the knee; arms optional."""
    s = params.seated
    lim = params.sim.limits
    seg = seated_segments(s.height, s.mass, s.arms)
    grip_height = SEATED_GRIP_FRACTION * s.height if s.arms else None
    if grip_height is not None and grip_height >= params.swing.length:
        grip_height = 0.5 * params.swing.length
    u = UrdfWriter("swingbullet_seated")
    ropes, _, lengths = add_swing(u, params, grip_height)
    cloth = "0.2 0.45 0.7 1"
    _limb(u, seg["thigh"], +1, cloth, along_x=True)
    u.joint("seat_thigh", "fixed", "seat", "thigh", (SEATED_HIP_X, 0, 0.05))
    _limb(u, seg["trunk"], +1, "0.8 0.3 0.3 1")
    u.joint("hip", _rev(lim), "thigh", "trunk", (0, 0, 0), AXIS_CW,
            _lim(lim, s.hip_min_deg, s.hip_max_deg), s.hip_torque)
    _limb(u, seg["shank"], +1, cloth, along_x=True)
    u.joint("knee", _rev(lim), "thigh", "shank", (seg["thigh"].length, 0, 0), AXIS_CW,
            _lim(lim, s.knee_min_deg, s.knee_max_deg), s.knee_torque)
    links = ["thigh", "trunk", "shank"]
    joints = ["hip", "knee"]
    grip = None
    if s.arms:
        skin = "0.9 0.75 0.6 1"
        shoulder_z = 0.8 * seg["trunk"].length
        _limb(u, seg["upper_arm"], -1, skin)
        u.joint("shoulder", _rev(lim), "trunk", "upper_arm", (0, 0, shoulder_z), AXIS_CCW,
                _lim(lim, s.shoulder_min_deg, s.shoulder_max_deg), s.shoulder_torque)
        _limb(u, seg["forearm"], -1, skin)
        u.joint("elbow", _rev(lim), "upper_arm", "forearm", (0, 0, -seg["upper_arm"].length), AXIS_CCW,
                _lim(lim, s.elbow_min_deg, s.elbow_max_deg), s.elbow_torque)
        links += ["upper_arm", "forearm"]
        joints += ["shoulder", "elbow"]
        grip = ("forearm", (0.0, 0.0, -seg["forearm"].length), ropes[-1], (0.0, 0.0, -(lengths[-1] - grip_height)))
    extra = {"hip_x": SEATED_HIP_X, "hip_z": 0.05}
    if grip_height is not None:
        extra["grip_height"] = grip_height
        extra["shoulder_z"] = 0.8 * seg["trunk"].length
    return ModelGeometry(u.text(), ropes, "seat", links, joints, grip, seg, extra)
