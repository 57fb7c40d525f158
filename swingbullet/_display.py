"""Is there a display for ``--gui``? (PyBullet's GUI needs an X server or Wayland on Linux.)"""

from __future__ import annotations

import os
import sys

from .errors import UserError


def check_display() -> None:
    """UserError naming the alternatives when no display is available for a PyBullet window."""
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise UserError("--gui needs a display, and there is none (DISPLAY is not set): run without --gui and "
                        "add --gif for an animation, or start under a virtual display (xvfb-run swingbullet ...)")
