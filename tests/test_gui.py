"""``--gui`` under a virtual display: the window opens, the keyboard rider follows the keys, q stops and saves.

Needs Xvfb and xdotool (`.ci/run` installs them). Without them the test fails and says what to
install: it is never skipped.
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys

import pytest

from xvfb_helpers import INSTALL_HINT, StepWatcher, find_window, hold_key, missing_tools, virtual_display

STAND_M, SQUAT_M = 2.5, 3.5  # m: the pendulum's rope at its two postures (pendulum.l_stand, l_squat)
GAP = 90  # control steps (1.5 s at 60 Hz) after a key press, counted from the progress bar, before the check


def _crossings(q: list[float], level: float) -> tuple[int, int]:
    """(upward, downward) crossings of ``level`` by ``q``."""
    above = [x > level for x in q]
    up = sum(1 for a, b in zip(above, above[1:]) if b and not a)
    down = sum(1 for a, b in zip(above, above[1:]) if a and not b)
    return up, down


def _drive_keyboard_gui(out, press):
    """Run the keyboard pendulum with ``--gui`` under a virtual display; ``press(display, window, watch)``
    sends the keys and returns its marks. Returns (exit code, marks, watcher of stderr)."""
    missing = missing_tools()
    if missing:
        pytest.fail(f"the GUI test needs {' and '.join(missing)} on PATH: {INSTALL_HINT}")
    with virtual_display() as display:
        env = dict(os.environ, DISPLAY=display, SWINGBULLET_PROGRESS="1")
        proc = subprocess.Popen([sys.executable, "-m", "swingbullet", "simulate", "--model", "pendulum",
                                 "--controller", "keyboard", "--gui", "--duration", "600", "--out", str(out)],
                                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        watch = StepWatcher(proc.stderr)
        try:
            window = find_window(display, proc=proc, timeout_s=120)
            marks = press(display, window, watch)
            rc = proc.wait(timeout=120)
        except (subprocess.SubprocessError, RuntimeError) as exc:
            raise AssertionError(f"{exc}; the GUI run's exit code {proc.poll()}, its stderr ends: "
                                 f"{watch.tail[-800:]}") from exc
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    return rc, marks, watch


def test_gui_keyboard_rider_follows_the_keys(tmp_path):
    out = tmp_path / "run"

    def press(display, window, watch):
        marks = [watch.wait_for(10)]  # the episode is running; no key pressed yet
        for key in ("Down", "Up", "Down"):
            hold_key(display, window, key, 0.3)  # lands at or after the previous mark
            # the bar lags the run by at most 0.5 s (30 steps): the key landed before steps + 30
            marks.append(watch.wait_for(watch.steps + GAP))
        hold_key(display, window, "q", 0.3)  # the run stops and the window closes
        return marks

    rc, marks, watch = _drive_keyboard_gui(out, press)
    assert rc == 0, watch.tail[-600:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and "q pressed" in summary["status"], summary.get("status")
    with open(out / "trajectory.csv", newline="") as fh:
        q = [float(r["length_q_m"]) for r in csv.DictReader(fh)]
    assert len(q) > marks[-1], (len(q), marks)  # q ended the run, after the last key
    start, after_down, after_up, after_down2 = marks
    assert max(abs(x - STAND_M) for x in q[:start]) < 0.01  # before any key: the start posture (stand) holds
    assert q[after_down] > SQUAT_M - 0.1, q[after_down]  # Down: squat, the rope at its long stop
    assert q[after_up] < STAND_M + 0.1, q[after_up]  # Up: stand again
    assert q[after_down2] > SQUAT_M - 0.1, q[after_down2]
    assert _crossings(q, 0.5 * (STAND_M + SQUAT_M)) == (2, 1)  # two squats and one stand: the keys, nothing else


def test_gui_escape_closes_the_window_with_one_line(tmp_path):
    out = tmp_path / "run"

    def press(display, window, watch):
        watch.wait_for(10)
        hold_key(display, window, "Escape", 0.3)
        return []

    rc, _, watch = _drive_keyboard_gui(out, press)
    assert rc == 2
    errors = [ln for ln in watch.tail.splitlines() if ln.startswith("swingbullet: error:")]
    assert len(errors) == 1 and "window was closed" in errors[0] and "press q" in errors[0], watch.tail[-600:]
    assert "Traceback" not in watch.tail
    assert not out.exists()  # nothing written
