"""Headless pictures of a swing: frame capture during a run and a TinyRenderer scene to draw them.

:class:`FrameLog` is a step hook: every ``1 / fps`` s of simulated time it keeps
the world's state (every joint angle by name, swing angle, energy, the rider's
posture and targets). Nothing is drawn while the physics runs, so a long clip
costs memory for numbers only, and two runs can be drawn side by side afterwards.

:class:`Scene` draws one state in its own PyBullet DIRECT client (the physics
world is never touched): the model's URDF with visual-only changes (thicker
limbs and rope, a larger head, one colour per segment, the pendulum's rope
reaching the bob at every length), a ground, and the swing frame's posts behind
the rider. There are no collision shapes anywhere in it.
"""

from __future__ import annotations

import math
import os
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from ._bullet import connect, pb, quiet_native_output
from .world import SwingWorld

LIMB_RADIUS = 0.065  # m, drawn radius of the legs (physics URDF: 0.04)
TORSO_RADIUS = 0.09  # m, drawn radius of the torso / trunk
ARM_RADIUS = 0.05  # m, drawn radius of arms
ROPE_RADIUS = 0.016  # m, drawn radius of rope / chain links
HEAD_RADIUS = 0.11  # m, drawn head radius (at least)
FOV_DEG = 30.0  # vertical field of view of the camera, deg
CHAIN_Y = 0.24  # m, the two drawn chains stand this far either side of the swing's plane
MIN_ROPE_PX = 4.0  # px, narrowest drawn rope
PIECE_M = 0.25  # m, longest drawn cylinder piece (see _split_cylinders)
POST_Y = 0.6  # m, the frame's posts stand this far behind the swing's plane (away from the camera)

# One colour per segment (r, g, b, a): legs blue shades, torso red, arms orange shades, head skin.
COLOURS = {
    "shank": (0.16, 0.35, 0.75, 1), "thigh": (0.35, 0.58, 0.95, 1), "torso": (0.82, 0.22, 0.22, 1),
    "trunk": (0.82, 0.22, 0.22, 1), "head": (0.98, 0.80, 0.62, 1), "upper_arm": (0.95, 0.55, 0.10, 1),
    "forearm": (1.00, 0.78, 0.30, 1), "bob": (0.82, 0.22, 0.22, 1), "flywheel": (0.16, 0.35, 0.75, 1),
    "seat": (0.45, 0.28, 0.12, 1), "pivot": (0.25, 0.25, 0.28, 1),
}
ROPE_COLOUR = (0.15, 0.15, 0.17, 1)
EXTRA_COLOURS = [(0.2, 0.6, 0.3, 1), (0.6, 0.3, 0.7, 1), (0.1, 0.6, 0.7, 1)]
SKY_TOP, SKY_LOW = np.array([170, 200, 235]), np.array([235, 242, 250])  # RGB of the sky, top and horizon
GROUND_COLOUR = (0.55, 0.72, 0.45, 1)
POST_COLOUR = (0.42, 0.42, 0.46, 1)


@dataclass
class FrameState:
    """The world at one video frame."""
    t: float  # s since the episode started
    angles: dict[str, float]  # every non-fixed joint, rad or m
    theta: float  # swing angle, rad
    energy: float  # total mechanical energy, J
    q: np.ndarray  # actuated joint positions (rad or m)
    target: np.ndarray  # their PD targets (nan: torque-driven)


@dataclass
class FrameLog:
    """Step hook that keeps a :class:`FrameState` every ``1 / fps`` s of simulated time.

    Frames fall on control steps; when ``fps`` divides the control rate (30 fps at 60 Hz) they are
    exactly ``1 / fps`` s apart, otherwise the nearest control step is taken (jitter < one step).
    """
    world: SwingWorld
    fps: float = 30.0
    label: str = ""
    frames: list[FrameState] = field(default_factory=list)
    joint_names: tuple[str, ...] = ()
    joint_units: tuple[str, ...] = ()
    joint_lower: np.ndarray = field(default_factory=lambda: np.zeros(0))
    joint_upper: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self) -> None:
        self._steps = 0
        self._next = 1.0 / self.fps  # frame k shows t = k / fps, k = 1, 2, ...
        w = self.world
        self.joint_names = tuple(w.joint_names)
        self.joint_units = tuple(j.unit for j in w.joints)
        self.joint_lower = np.array([j.lower for j in w.joints])
        self.joint_upper = np.array([j.upper for j in w.joints])

    def __call__(self, n: int = 1) -> None:
        """Called after every control step (``n`` steps): keep a frame when one is due."""
        self._steps += n
        t = self._steps * self.world.control_dt
        if t + 1e-9 >= self._next:
            self.grab(t)
            self._next += 1.0 / self.fps
            while self._next <= t + 1e-9:  # a hook called with n > 1 skips frames, not time
                self._next += 1.0 / self.fps

    def grab(self, t: float) -> None:
        w = self.world
        self.frames.append(FrameState(t, w.all_joint_angles(), w.swing_angle()[0], w.energy(),
                                      w.joint_positions(), w.target))


def _set_rgba(visual: ET.Element, rgba: tuple[float, ...]) -> None:
    mat = visual.find("material")
    if mat is None:
        mat = ET.SubElement(visual, "material")
    mat.set("name", "c_" + "_".join(f"{int(c * 100):03d}" for c in rgba))
    for child in list(mat):
        mat.remove(child)
    ET.SubElement(mat, "color", rgba=" ".join(f"{c:.3f}" for c in rgba))


def _beside(link: ET.Element, vis: ET.Element) -> None:
    """Move ``vis`` to y = -CHAIN_Y and add a copy at +CHAIN_Y (the two chains of a real swing)."""
    import copy
    origin = vis.find("origin")
    if origin is None:
        origin = ET.SubElement(vis, "origin", xyz="0 0 0", rpy="0 0 0")
    x, _, z = origin.get("xyz", "0 0 0").split()
    far = copy.deepcopy(vis)
    origin.set("xyz", f"{x} {-CHAIN_Y} {z}")
    far.find("origin").set("xyz", f"{x} {CHAIN_Y} {z}")
    link.append(far)


def _split_cylinders(link: ET.Element) -> None:
    """Replace each long cylinder visual by a stack of short ones of at most PIECE_M each.

    TinyRenderer scans every triangle's screen bounding box; a long cylinder at an angle is made
    of long thin triangles whose boxes cover most of the picture. Short pieces look the same and
    cost a fraction.
    """
    import copy
    for vis in link.findall("visual"):
        g = vis.find("geometry")
        cyl = g.find("cylinder") if g is not None else None
        origin = vis.find("origin")
        if cyl is None or origin is None or origin.get("rpy", "0 0 0").split() != ["0", "0", "0"]:
            continue
        length = float(cyl.get("length"))
        n = int(math.ceil(length / PIECE_M))
        if n <= 1:
            continue
        x, y, z = (float(v) for v in origin.get("xyz", "0 0 0").split())
        link.remove(vis)
        for k in range(n):
            piece = copy.deepcopy(vis)
            piece.find("geometry").find("cylinder").set("length", f"{length / n:.6f}")
            piece.find("origin").set("xyz", f"{x} {y} {z - length / 2 + (k + 0.5) * length / n:.6f}")
            link.append(piece)


def render_urdf(world: SwingWorld, pixels_per_m: float = 150.0) -> str:
    """The world's URDF with visual-only changes for legible pictures (see the module docstring).

    ``pixels_per_m``: the picture's scale; the rope is drawn at least MIN_ROPE_PX wide.
    """
    rope_r = max(ROPE_RADIUS, 0.5 * MIN_ROPE_PX / pixels_per_m)
    root = ET.fromstring(Path(world.urdf_path).read_text())
    geo = world.geometry
    ropes, riders = set(geo.rope_links), set(geo.rider_links)
    extra = iter(EXTRA_COLOURS * 10)
    two_ropes = world.rider.two_ropes
    visual_ropes = world.rider.visual_ropes(world.params)
    for link in root.iter("link"):
        name = link.get("name", "")
        for vis in link.findall("visual"):
            g = vis.find("geometry")
            cyl, sph = g.find("cylinder") if g is not None else None, g.find("sphere") if g is not None else None
            if name in ropes:
                if cyl is not None:
                    cyl.set("radius", f"{rope_r:.4f}")
                _set_rgba(vis, ROPE_COLOUR)
                if two_ropes:  # two chains, either side of the rider: the near one in front
                    _beside(link, vis)
                continue
            if name == geo.seat_link and g is not None and g.find("box") is not None and two_ropes:
                sx, _, sz = g.find("box").get("size").split()
                g.find("box").set("size", f"{sx} {2 * CHAIN_Y + 0.06:.3f} {sz}")
            if name in riders and cyl is not None:
                radius = ARM_RADIUS if "arm" in name else TORSO_RADIUS if name in ("torso", "trunk") else LIMB_RADIUS
                cyl.set("radius", str(radius))
            if name == "head" and sph is not None:
                sph.set("radius", str(max(float(sph.get("radius", 0)), HEAD_RADIUS)))
            _set_rgba(vis, COLOURS.get(name) or next(extra))
        if name == "trunk":  # the seated rider's trunk carries the head: draw one at its top
            cyl_vis = next((v for v in link.findall("visual") if v.find("geometry/cylinder") is not None), None)
            if cyl_vis is not None and cyl_vis.find("origin") is not None:
                x, y, z = (float(v) for v in cyl_vis.find("origin").get("xyz").split())
                top = z + float(cyl_vis.find("geometry/cylinder").get("length")) / 2
                head = ET.SubElement(link, "visual")
                ET.SubElement(head, "origin", xyz=f"{x} {y} {top + 0.3 * HEAD_RADIUS:.6f}", rpy="0 0 0")
                ET.SubElement(ET.SubElement(head, "geometry"), "sphere", radius=str(HEAD_RADIUS))
                _set_rgba(head, COLOURS["head"])
        if name in visual_ropes:  # e.g. the pendulum's rope from the bob up to the short rope's end
            span = visual_ropes[name]
            vis = ET.SubElement(link, "visual")
            ET.SubElement(vis, "origin", xyz=f"0 0 {span / 2:.6f}", rpy="0 0 0")
            ET.SubElement(ET.SubElement(vis, "geometry"), "cylinder", length=f"{span:.6f}", radius=f"{rope_r:.4f}")
            _set_rgba(vis, ROPE_COLOUR)
        _split_cylinders(link)
    return ET.tostring(root, encoding="unicode")


def swing_reach(world: SwingWorld) -> float:
    """Pivot to seat (or longest pivot to bob) distance, m: how far the swing reaches sideways."""
    return world.rider.reach(world.params)


def _box(c, half: tuple[float, float, float], pos: tuple[float, float, float], rgba: tuple[float, ...],
         pitch: float = 0.0) -> None:
    vis = c.createVisualShape(pb.GEOM_BOX, halfExtents=list(half), rgbaColor=list(rgba))
    c.createMultiBody(baseMass=0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=vis, basePosition=list(pos),
                      baseOrientation=c.getQuaternionFromEuler([0, pitch, 0]))


def add_scenery(c, pivot_height: float, reach: float, near_y: float = -1.0) -> None:
    """A ground (from ``near_y``, m, towards the camera, to 4 m behind the swing) and the frame (two slanted
    posts and the beam, behind the swing) in client ``c``: visual shapes only, no collision, so nothing in
    them can touch the physics."""
    h, r = pivot_height, reach
    half_y = 0.5 * (4.0 - near_y)
    _box(c, (2 * r + 3 - near_y, half_y, 0.05), (0, 4.0 - half_y, -0.05), GROUND_COLOUR)  # never behind the camera
    spread = max(0.45 * h, 1.0)  # m: each post's foot this far from the pivot's vertical
    length = math.hypot(spread, h)
    tilt = math.atan2(spread, h)
    for side in (-1, 1):
        _box(c, (0.05, 0.05, length / 2), (side * spread / 2, POST_Y, h / 2), POST_COLOUR, pitch=-side * tilt)
    _box(c, (0.06, POST_Y + 0.05, 0.06), (0, POST_Y / 2, h + 0.06), POST_COLOUR)  # beam, pivot to posts


class Scene:
    """Draws states of ``world``'s model, headless (TinyRenderer), ground and frame behind it.

    The scenery never moves, so it is drawn once (colour and depth); each frame draws only the
    swing and rider, in a window around them (an off-axis projection of the same camera), and
    lays the result over the scenery by depth. TinyRenderer's cost grows with the screen area of
    each triangle's bounding box, so this is several times faster than drawing everything.
    """

    def __init__(self, world: SwingWorld, width: int, height: int, max_angle: float = math.pi / 2) -> None:
        """``max_angle``: the largest swing angle to keep in the picture, rad (framing)."""
        self.width, self.height = int(width), int(height)
        self.max_angle = min(abs(float(max_angle)) * 1.1 + math.radians(5), math.pi)
        self.pivot_height = float(world.pivot_height)
        self.reach = swing_reach(world)
        self.model = world.model
        self.client = connect(gui=False)
        c = self.client
        self._camera()
        fd, tmp = tempfile.mkstemp(suffix=".urdf", prefix="swingbullet-render-")
        try:
            with os.fdopen(fd, "w") as fh:
                fh.write(render_urdf(world, self.pixels_per_m))
            with quiet_native_output():
                self.body = c.loadURDF(tmp, basePosition=[0, 0, self.pivot_height], useFixedBase=True)
        finally:
            os.unlink(tmp)
        self._joints = {c.getJointInfo(self.body, j)[1].decode(): j for j in range(c.getNumJoints(self.body))}
        bg = connect(gui=False)
        try:
            self._scenery(bg)
            self._bg_rgb, self._bg_depth = self._shot(bg, self.width, self.height, self._proj)
            sky = self._bg_depth >= 1.0 - 1e-6  # nothing drawn there: a pale sky, lighter towards the ground
            fade = np.linspace(0.0, 1.0, self.height)[:, None, None]
            self._bg_rgb = np.where(sky[:, :, None], (SKY_TOP * (1 - fade) + SKY_LOW * fade).astype(np.uint8),
                                    self._bg_rgb)
        finally:
            bg.disconnect()

    def _scenery(self, c) -> None:
        add_scenery(c, self.pivot_height, self.reach)

    def _camera(self) -> None:
        c = self.client
        h, r = self.pivot_height, self.reach
        aspect = self.width / self.height
        a = self.max_angle
        z_lo = -0.3
        z_hi = h + 0.45 + max(0.0, -r * math.cos(a) + 0.3)  # over the pivot when the swing goes past 90 deg
        half_w = r * math.sin(min(a, math.pi / 2)) + 0.8
        span_v = max(z_hi - z_lo, 2 * half_w / aspect)  # m visible vertically
        dist = span_v / (2 * math.tan(math.radians(FOV_DEG / 2)))
        zc = z_hi - 0.5 * span_v
        self._view = c.computeViewMatrix(cameraEyePosition=[0, -dist, zc], cameraTargetPosition=[0, 0, zc],
                                         cameraUpVector=[0, 0, 1])
        self._proj = c.computeProjectionMatrixFOV(fov=FOV_DEG, aspect=aspect, nearVal=0.5, farVal=dist + 20)
        self._vp = (np.array(self._proj).reshape(4, 4).T @ np.array(self._view).reshape(4, 4).T)
        self.pixels_per_m = self.height / span_v

    def _shot(self, c, w: int, h: int, proj) -> tuple[np.ndarray, np.ndarray]:
        img = c.getCameraImage(w, h, self._view, proj, renderer=pb.ER_TINY_RENDERER, shadow=0,
                               lightDirection=[-0.4, -1.0, 1.2], flags=pb.ER_NO_SEGMENTATION_MASK)
        rgb = np.reshape(np.asarray(img[2], dtype=np.uint8), (h, w, 4))[:, :, :3]
        depth = np.reshape(np.asarray(img[3], dtype=np.float32), (h, w))
        return rgb, depth

    def _pixels(self, pts: np.ndarray) -> np.ndarray:
        """(N, 2) pixel (column, row) of (N, 3) world points."""
        clip = np.c_[pts, np.ones(len(pts))] @ self._vp.T
        ndc = clip[:, :2] / clip[:, 3:4]
        return np.c_[(ndc[:, 0] + 1) * 0.5 * self.width, (1 - ndc[:, 1]) * 0.5 * self.height]

    def _window(self) -> tuple[int, int, int, int] | None:
        """(x0, y0, x1, y1) pixels around the swing and rider as posed now (None: off screen)."""
        c = self.client
        pts = [c.getBasePositionAndOrientation(self.body)[0]]
        for j in self._joints.values():
            ls = c.getLinkState(self.body, j, computeForwardKinematics=1)
            com, frame = np.array(ls[0]), np.array(ls[4])
            pts += [com, frame, 2 * com - frame]  # both ends of a limb along its axis
        px = self._pixels(np.array(pts))
        m = (0.3 + HEAD_RADIUS) * self.pixels_per_m  # margin: limb radii, the head, the seat
        x0, y0 = np.floor(px.min(axis=0) - m).astype(int)
        x1, y1 = np.ceil(px.max(axis=0) + m).astype(int)
        x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, self.width), min(y1, self.height)
        if x1 - x0 < 2 or y1 - y0 < 2:
            return None
        return int(x0), int(y0), int(x1), int(y1)

    def draw(self, state: FrameState) -> np.ndarray:
        """(height, width, 3) uint8 picture of ``state``."""
        c = self.client
        for name, val in state.angles.items():
            j = self._joints.get(name)
            if j is not None:
                c.resetJointState(self.body, j, val)
        out = self._bg_rgb.copy()
        win = self._window()
        if win is None:
            return out
        x0, y0, x1, y1 = win
        w, h = x1 - x0, y1 - y0
        a, b = 2 * x0 / self.width - 1, 2 * x1 / self.width - 1  # NDC x of the window
        lo, hi = 1 - 2 * y1 / self.height, 1 - 2 * y0 / self.height  # NDC y
        crop = np.array([[2 / (b - a), 0, 0, -(a + b) / (b - a)], [0, 2 / (hi - lo), 0, -(lo + hi) / (hi - lo)],
                         [0, 0, 1, 0], [0, 0, 0, 1]])
        proj = crop @ np.array(self._proj).reshape(4, 4).T
        rgb, depth = self._shot(c, w, h, proj.T.flatten().tolist())
        near = depth < self._bg_depth[y0:y1, x0:x1]
        out[y0:y1, x0:x1][near] = rgb[near]
        return out

    def close(self) -> None:
        try:
            self.client.disconnect()
        except pb.error:  # already closed
            pass


class Camera:
    """Pictures of a live world on demand: ``grab()`` appends the current one to ``frames``.

    For callers that want a frame now rather than a clip afterwards (Gymnasium's ``render()``).
    """

    def __init__(self, world: SwingWorld, width: int = 320, height: int = 240) -> None:
        self.world = world
        self._log = FrameLog(world)
        self._scene = Scene(world, width, height)
        self.frames: list[np.ndarray] = []

    def grab(self) -> None:
        self._log.grab(self.world.time)
        self.frames.append(self._scene.draw(self._log.frames.pop()))

    def close(self) -> None:
        self._scene.close()


GifRecorder = Camera  # the name swingbullet.envs uses
