"""The PyBullet window of ``--gui``: a side view of the swing, the keys on screen, real-time pacing.

PyBullet's GUI client sends every command through its render thread, so each call costs about a
frame; the window therefore shows the 3-D view only (no side panels, no camera previews, no
shadows), which keeps a software-rendered display (Mesa under Xvfb) usable.
"""

from __future__ import annotations

import math
import time
from contextlib import contextmanager
from typing import Callable, Iterator

from ._bullet import pb
from .errors import UserError
from .render import add_scenery, swing_reach

KEYS_HELP = "Up: stand / sit up   Down: squat / lean back   Left, Right: lean   Space: limp   q: stop and save"
TEXT_COLOUR = (0.1, 0.1, 0.1)


GUI_FOV_DEG = 90.0  # vertical field of view of PyBullet's window camera, deg (measured on screenshots of its 1024 x 768 window)
GUI_ASPECT = 4 / 3  # its default window, 1024 x 768 px


def setup_window(world, title: str, keyboard: bool) -> None:
    """Frame the swing from the side (ground to above the beam, the full arc), with the ground and the frame
    drawn (visual shapes only), the panels hidden and the title and keys written at the top."""
    c = world.client
    for flag in (pb.COV_ENABLE_GUI, pb.COV_ENABLE_SHADOWS, pb.COV_ENABLE_RGB_BUFFER_PREVIEW,
                 pb.COV_ENABLE_DEPTH_BUFFER_PREVIEW, pb.COV_ENABLE_SEGMENTATION_MARK_PREVIEW):
        c.configureDebugVisualizer(flag, 0)
    h, r = float(world.pivot_height), swing_reach(world)
    z_lo, z_hi = -0.4, h + r + 0.4  # m: the ground to the top of the circle (a swing may go over the top)
    half_v = 0.5 * max(z_hi - z_lo, 2 * (r + 0.8) / GUI_ASPECT)  # m, half the visible height
    dist = half_v / math.tan(math.radians(GUI_FOV_DEG / 2))
    add_scenery(c, h, r, near_y=-dist)
    c.resetDebugVisualizerCamera(cameraDistance=dist, cameraYaw=0.0, cameraPitch=-5.0,
                                 cameraTargetPosition=[0.0, 0.0, z_hi - half_v])
    # PyBullet draws debug text with its own projection, not quite the scene's: these places were fitted on
    # screenshots (left edge, near the top) for the three models
    left = -0.6 * half_v * GUI_ASPECT
    c.addUserDebugText(title, [left, 0.0, h + 0.8 * r], textColorRGB=TEXT_COLOUR, textSize=1.5)
    if keyboard:
        c.addUserDebugText(KEYS_HELP, [left, 0.0, h + 0.65 * r], textColorRGB=TEXT_COLOUR, textSize=1.1)


def window_closed(world) -> bool:
    """True when the user closed PyBullet's window (Escape), which disconnects the client."""
    try:
        return not world.client.isConnected()
    except pb.error:
        return True


def real_time_pacer(world) -> Callable[[], None]:
    """A per-control-step callback that sleeps just enough for simulated time not to run ahead of the clock."""
    start = time.monotonic()
    steps = [0]

    def pace() -> None:
        steps[0] += 1
        ahead = steps[0] * world.control_dt - (time.monotonic() - start)
        if ahead > 0:
            time.sleep(ahead)
    return pace


@contextmanager
def window_close_is_an_error(world, gui: bool) -> Iterator[None]:
    """Turn PyBullet's error after the window was closed (Escape) into one line saying how to stop instead."""
    try:
        yield
    except pb.error:
        if gui and window_closed(world):
            raise UserError("the PyBullet window was closed (Escape) before the run ended, so nothing was written: "
                            "press q in the window to stop a run and keep its results") from None
        raise
