"""A virtual X display (Xvfb), key presses (xdotool) and screenshots (xwd) for the GUI test and tools.

Debian: ``apt-get install -y xvfb xdotool`` (Mesa's software OpenGL, libgl1-mesa-dri, comes with
xvfb); screenshots also need ``x11-apps`` (xwd). `.ci/run` installs the first two.
"""

from __future__ import annotations

import os
import re
import shutil
import struct
import subprocess
import threading
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

import numpy as np

GUI_TOOLS = ("Xvfb", "xdotool")
INSTALL_HINT = "apt-get install -y xvfb xdotool (Debian/Ubuntu; Mesa's software OpenGL comes with xvfb)"


def missing_tools(tools: tuple[str, ...] = GUI_TOOLS) -> list[str]:
    """The programs of ``tools`` not on PATH."""
    return [t for t in tools if shutil.which(t) is None]


@contextmanager
def virtual_display(size: str = "1024x768x24", timeout_s: float = 20.0) -> Iterator[str]:
    """Start Xvfb on a free display number; yields the DISPLAY value (":N"), stops it afterwards."""
    r, w = os.pipe()
    proc = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", size, "-nolisten", "tcp"],
                            pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    os.close(w)
    try:
        with os.fdopen(r) as fh:  # Xvfb writes the display number here once it accepts clients
            number = fh.readline().strip()
        if not number:
            err = proc.stderr.read().decode(errors="replace")[-500:] if proc.poll() is not None else ""
            raise RuntimeError(f"Xvfb did not start: {err}")
        yield f":{number}"
    finally:
        proc.terminate()
        try:
            proc.wait(timeout_s)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def find_window(display: str, name: str = "Bullet", timeout_s: float = 60.0, proc: subprocess.Popen | None = None) -> str:
    """The id of the first visible window whose title contains ``name``, polling until ``timeout_s``."""
    env = dict(os.environ, DISPLAY=display)
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if proc is not None and proc.poll() is not None:
            raise RuntimeError(f"the program exited (code {proc.returncode}) before its window appeared")
        out = subprocess.run(["xdotool", "search", "--onlyvisible", "--name", name], env=env,
                             capture_output=True, text=True).stdout.split()
        if out:
            return out[0]
        time.sleep(0.2)
    raise RuntimeError(f"no window named {name!r} on {display} after {timeout_s:g} s")


def hold_key(display: str, window: str, key: str, seconds: float) -> None:
    """Focus ``window``, press ``key`` (an X keysym name: Up, Down, q), hold it ``seconds``, release it.

    The keys go through XTEST to the focused window (real input events, not XSendEvent's synthetic
    ones); a release after the window closed (q, Escape) is not an error.
    """
    env = dict(os.environ, DISPLAY=display)
    subprocess.run(["xdotool", "windowfocus", "--sync", window, "keydown", key], env=env, check=True,
                   capture_output=True)
    time.sleep(seconds)
    subprocess.run(["xdotool", "keyup", key], env=env, capture_output=True)


def read_xwd(data: bytes) -> np.ndarray:
    """(height, width, 3) uint8 RGB of an X window dump (ZPixmap, 24/32 bits per pixel, TrueColor)."""
    (header_size, _version, fmt, depth, width, height, _xoff, byte_order, _unit, _bit_order, _pad, bpp,
     bytes_per_line, _vclass, red_mask, green_mask, blue_mask, _bits_rgb, _cmap, ncolors) = struct.unpack(">20I",
                                                                                                     data[:80])
    if fmt != 2 or bpp not in (24, 32) or depth < 24:
        raise ValueError(f"unsupported XWD image: format {fmt}, {bpp} bits per pixel, depth {depth}")
    start = header_size + 12 * ncolors
    rows = np.frombuffer(data[start:start + height * bytes_per_line], dtype=np.uint8).reshape(height, bytes_per_line)
    step = bpp // 8
    px = rows[:, :width * step].reshape(height, width, step).astype(np.uint32)
    if byte_order == 0:  # LSBFirst
        value = sum(px[:, :, i] << (8 * i) for i in range(step))
    else:
        value = sum(px[:, :, i] << (8 * (step - 1 - i)) for i in range(step))

    def channel(mask: int) -> np.ndarray:
        shift = (mask & -mask).bit_length() - 1
        return ((value & mask) >> shift).astype(np.uint8)
    return np.dstack([channel(red_mask), channel(green_mask), channel(blue_mask)])


def screenshot(display: str, path: str | Path, window: str | None = None) -> np.ndarray:
    """Save the screen (or ``window``) of ``display`` as a PNG at ``path`` (needs xwd); returns its pixels."""
    from PIL import Image
    env = dict(os.environ, DISPLAY=display)
    target = ["-id", window] if window else ["-root"]
    data = subprocess.run(["xwd", "-silent", *target], env=env, capture_output=True, check=True).stdout
    rgb = read_xwd(data)
    Image.fromarray(rgb).save(path, optimize=True)
    return rgb


class StepWatcher:
    """Follows the progress bar on a process's stderr: ``steps`` is the last control-step count shown."""

    def __init__(self, stream) -> None:
        self.steps = -1
        self.tail = ""
        self._thread = threading.Thread(target=self._read, args=(stream,), daemon=True)
        self._thread.start()

    def _read(self, stream) -> None:
        buf = b""
        while chunk := stream.read1(4096) if hasattr(stream, "read1") else stream.read(1):
            buf = (buf + chunk)[-4000:]
            self.tail = buf.decode(errors="replace")
            found = re.findall(rb"(\d+)/\d+ \[", buf)
            if found:
                self.steps = max(self.steps, int(found[-1]))

    def wait_for(self, steps: int, timeout_s: float = 120.0) -> int:
        """Block until the bar shows at least ``steps``; returns the count shown."""
        end = time.monotonic() + timeout_s
        while self.steps < steps:
            if time.monotonic() > end:
                raise AssertionError(f"the GUI run did not reach control step {steps} in {timeout_s:g} s "
                                     f"(last shown {self.steps}); its stderr ends: {self.tail[-600:]}")
            time.sleep(0.05)
        return self.steps
