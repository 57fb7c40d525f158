"""Is there a display for ``--gui``? (PyBullet's GUI needs an X server or Wayland on Linux.)"""

from __future__ import annotations

import os
import sys

from .errors import UserError


NO_DISPLAY_FIX = ("run without --gui and add --gif for an animation, or start under a virtual display "
                  "(xvfb-run swingbullet ...)")
API_NO_DISPLAY_FIX = ("drop gui=True and pass video='run.gif' for an animation, or start Python under a virtual "
                      "display (xvfb-run python ...)")  # the Python API's words (gui=True, video=)


def check_display(what: str = "--gui", fix: str = NO_DISPLAY_FIX, api_what: str | None = None,
                  api_fix: str | None = None) -> None:
    """UserError naming the alternatives when no display is available for a PyBullet window.

    ``what``: the option that asked for the window; ``fix``: what to do instead. ``api_what``, ``api_fix``:
    the same in the Python API's words (``gui=True``, :data:`API_NO_DISPLAY_FIX`); None: one wording.
    """
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        said = "needs a display, and there is none (DISPLAY is not set)"
        raise UserError(f"{what} {said}: {fix}",
                        api=None if api_what is None else f"{api_what} {said}: {api_fix or fix}")
