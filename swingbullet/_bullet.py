"""PyBullet import and connection, without the C library's banner on stdout.

pybullet prints "pybullet build time ..." on import and "argv[0]=" on connect
straight to file descriptor 1; that would pollute ``--json`` output and pipes.
"""

from __future__ import annotations

import os
import sys
from contextlib import contextmanager
from typing import Iterator


@contextmanager
def _quiet(stream=sys.stdout) -> Iterator[None]:
    """Send a standard stream's file descriptor to /dev/null for the duration."""
    try:
        fd = stream.fileno()
    except (AttributeError, OSError, ValueError):  # stream replaced (pytest capture, notebooks)
        yield
        return
    stream.flush()
    saved = os.dup(fd)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
        yield
    finally:
        os.dup2(saved, fd)
        os.close(saved)
        os.close(devnull)


@contextmanager
def quiet_native_output() -> Iterator[None]:
    """Silence what the C library writes to stdout and stderr (banners, URDF warnings)."""
    with _quiet(sys.stdout), _quiet(sys.stderr):
        yield


with quiet_native_output():
    import pybullet as pb  # noqa: E402
    from pybullet_utils.bullet_client import BulletClient  # noqa: E402


def connect(gui: bool = False) -> BulletClient:
    """A new physics client: DIRECT (headless) or GUI.

    PyBullet allows one GUI connection per process: a second one is a UserError
    (and the half-made client is left with no connection for its ``__del__`` to trip on).
    Opening a new window after closing one in the same process is not offered as the remedy:
    measured under Xvfb, 1 reopen in 8 ended the process with exit code 1 from PyBullet's C side.
    """
    client = BulletClient.__new__(BulletClient)
    client._client = -1  # BulletClient.__del__ reads it; a failed connect would leave it unset
    with quiet_native_output():
        try:
            BulletClient.__init__(client, connection_mode=pb.GUI if gui else pb.DIRECT)
        except pb.error:
            if not gui:
                raise
            from .errors import UserError
            raise UserError("PyBullet opens one GUI window per process and one is already open: use "
                            "render_mode='rgb_array' (or no --gui) for the others, or give each window its own "
                            "process") from None
    return client


__all__ = ["pb", "BulletClient", "connect", "quiet_native_output"]
