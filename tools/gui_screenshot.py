"""A screenshot of ``swingbullet simulate --gui`` under a virtual display, for the README.

    apt-get install -y xvfb xdotool x11-apps      (Debian: the virtual display, xdotool, xwd)
    python tools/gui_screenshot.py --model standing --controller heuristic --at 400 --out docs/gui.png

Starts Xvfb, runs the command with the window, waits until the progress bar shows control step
``--at``, dumps the window (xwd) and writes it as a PNG, then stops the run.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

_HERE = Path(__file__).resolve().parent
for _d in (str(_HERE), str(_HERE.parent / "tests")):  # tools/toolargs.py and tests/xvfb_helpers.py
    if _d not in sys.path:
        sys.path.insert(0, _d)
from toolargs import ToolParser, check_output, returns_code, whole  # noqa: E402
from xvfb_helpers import INSTALL_HINT, StepWatcher, find_window, missing_tools, screenshot, virtual_display  # noqa: E402

DURATION_S = 600  # s: the GUI run's length; --at must fall inside it
CONTROL_HZ = 60  # Hz: the default control rate (--at counts control steps)


def _size(text: str) -> str:
    """argparse type of --size: WxH, each 16 ... 8192 pixels."""
    m = re.fullmatch(r"\s*(\d+)\s*x\s*(\d+)\s*", text)
    if not m or not all(16 <= int(v) <= 8192 for v in m.groups()):
        raise argparse.ArgumentTypeError(f"must be WIDTHxHEIGHT in pixels, each 16 to 8192, e.g. 1024x768, "
                                         f"got {text!r}")
    return f"{int(m[1])}x{int(m[2])}"


def _child_error(tail: str) -> str:
    """The last line of the GUI run's stderr that says what went wrong (its one ``error:`` line if any)."""
    lines = [ln.strip() for ln in re.split(r"[\r\n]+", tail) if ln.strip()]
    errors = [ln for ln in lines if "error:" in ln]
    return (errors or lines or ["(nothing on its stderr)"])[-1]


@returns_code
def main(argv: list[str] | None = None) -> int:
    from swingbullet.cli import report_error
    from swingbullet.controllers import NAMES
    from swingbullet.errors import UserError
    from swingbullet.riders import rider_names
    ap = ToolParser("gui_screenshot", __doc__)
    ap.add_argument("--model", default="standing", choices=rider_names(),
                    help=f"the rider to show, one of {', '.join(rider_names())} (default standing)")
    ap.add_argument("--controller", default="heuristic", choices=[n for n in NAMES if n != "keyboard"],
                    help="its controller, as swingbullet simulate --controller (default heuristic)")
    ap.add_argument("--at", type=whole(0, DURATION_S * CONTROL_HZ - 1), default=400,
                    help=f"control step (1/{CONTROL_HZ} s) to take the picture at, 0 to "
                         f"{DURATION_S * CONTROL_HZ - 1} (default 400)")
    ap.add_argument("--size", type=_size, default="1024x768", help="screen size WxH, pixels (default 1024x768)")
    ap.add_argument("--out", type=Path, required=True, help="the PNG file to write (an existing one is replaced)")
    args = ap.parse_args(argv)
    try:
        if args.out.suffix.lower() != ".png":
            raise UserError(f"--out {args.out} is not a .png file name: give e.g. docs/gui.png")
        check_output(args.out, "--out")
    except UserError as exc:
        return report_error("gui_screenshot", exc)
    missing = missing_tools(("Xvfb", "xdotool", "xwd"))
    if missing:
        print(f"gui_screenshot: error: needs {', '.join(missing)}: {INSTALL_HINT}, x11-apps for xwd", file=sys.stderr)
        return 2
    args.out.parent.mkdir(parents=True, exist_ok=True)
    try:
        with virtual_display(f"{args.size}x24") as display, tempfile.TemporaryDirectory() as tmp:
            env = dict(os.environ, DISPLAY=display, SWINGBULLET_PROGRESS="1")
            proc = subprocess.Popen([sys.executable, "-m", "swingbullet", "simulate", "--model", args.model,
                                     "--controller", args.controller, "--gui", "--duration", str(DURATION_S),
                                     "--out", str(Path(tmp) / "run")], env=env, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.PIPE)
            watch = StepWatcher(proc.stderr)
            try:
                window = find_window(display, proc=proc)
                watch.wait_for(args.at, timeout_s=600)
                rgb = screenshot(display, args.out, window)
            except (RuntimeError, AssertionError) as exc:
                proc.kill()
                proc.wait()
                watch._thread.join(2)  # the child's last stderr read in
                raise RuntimeError(f"{exc}; the GUI run says: {_child_error(watch.tail)}") from None
            finally:
                proc.kill()
                proc.wait()
    except RuntimeError as exc:
        print(f"gui_screenshot: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    print(f"wrote {args.out}: {rgb.shape[1]} x {rgb.shape[0]} px, at control step {args.at}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
