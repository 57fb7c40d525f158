"""Is there a display for ``--gui``? (PyBullet's GUI needs an X server or Wayland on Linux.)"""

from __future__ import annotations

import os
import sys

from .errors import UserError


NO_DISPLAY_FIX = ("run without --gui and add --gif for an animation, or start under a virtual display "
                  "(xvfb-run swingbullet ...)")


def check_display(what: str = "--gui", fix: str = NO_DISPLAY_FIX) -> None:
    """UserError naming the alternatives when no display is available for a PyBullet window.

    ``what``: the option that asked for the window; ``fix``: what to do instead.
    """
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise UserError(f"{what} needs a display, and there is none (DISPLAY is not set): {fix}")
