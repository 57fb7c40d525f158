"""A screenshot of ``swingbullet simulate --gui`` under a virtual display, for the README.

    apt-get install -y xvfb xdotool x11-apps      (Debian: the virtual display, xdotool, xwd)
    python tools/gui_screenshot.py --model standing --controller heuristic --at 400 --out docs/gui.png

Starts Xvfb, runs the command with the window, waits until the progress bar shows control step
``--at``, dumps the window (xwd) and writes it as a PNG, then stops the run.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from xvfb_helpers import INSTALL_HINT, StepWatcher, find_window, missing_tools, screenshot, virtual_display  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", default="standing")
    ap.add_argument("--controller", default="heuristic")
    ap.add_argument("--at", type=int, default=400, help="control step to take the picture at (default 400)")
    ap.add_argument("--size", default="1024x768", help="screen size WxH (default 1024x768)")
    ap.add_argument("--out", type=Path, required=True, help="PNG file")
    args = ap.parse_args(argv)
    missing = missing_tools(("Xvfb", "xdotool", "xwd"))
    if missing:
        print(f"gui_screenshot: needs {', '.join(missing)}: {INSTALL_HINT}, x11-apps for xwd", file=sys.stderr)
        return 2
    with virtual_display(f"{args.size}x24") as display, tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, DISPLAY=display, SWINGBULLET_PROGRESS="1")
        proc = subprocess.Popen([sys.executable, "-m", "swingbullet", "simulate", "--model", args.model,
                                 "--controller", args.controller, "--gui", "--duration", "600",
                                 "--out", str(Path(tmp) / "run")], env=env, stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE)
        try:
            watch = StepWatcher(proc.stderr)
            window = find_window(display, proc=proc)
            watch.wait_for(args.at, timeout_s=600)
            rgb = screenshot(display, args.out, window)
        finally:
            proc.kill()
            proc.wait()
    print(f"wrote {args.out}: {rgb.shape[1]} x {rgb.shape[0]} px, at control step {args.at}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
