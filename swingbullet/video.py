"""Videos of recorded runs: overlays drawn with Pillow, MP4 through imageio-ffmpeg, GIF through Pillow.

A clip is made from one or more :class:`~swingbullet.render.FrameLog` s (one
panel each, side by side, two per row): each frame is drawn by its
:class:`~swingbullet.render.Scene` and gets overlays: model and controller,
time, swing angle and the amplitude so far, the rider's posture (each actuated
joint's position within its range, its target as a tick) and an energy bar
(energy gained since the start, on the scale of the largest gain of the clip).

MP4 needs the ``video`` extra (``pip install 'swingbullet[video]'``: imageio and
imageio-ffmpeg, which bundles an ffmpeg binary of about 165 MB installed); GIF
needs only Pillow. GIF frame delays are whole centiseconds, so a GIF plays at
the right speed only at 10, 20, 25 or 50 fps: other rates are refused.
"""

from __future__ import annotations

import logging
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable, Iterator, Sequence

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from .errors import UserError
from .render import FrameLog, FrameState, Scene

log = logging.getLogger(__name__)

SIZE = (960, 540)  # px, default panel size
FPS = {".mp4": 30.0, ".gif": 20.0}  # default frames per second of simulated time (= of playback)
GIF_SIZE = (640, 360)  # px, default GIF panel size (a GIF keeps every frame in memory)
GIF_RATES = (10.0, 20.0, 25.0, 50.0)  # fps whose frame delay is a whole number of centiseconds
FORMATS = tuple(FPS)


def check_video_path(path: str | Path, fps: float | None = None) -> tuple[Path, float]:
    """(path, fps) after checking the format (and, for MP4, that imageio-ffmpeg is installed).

    Messages name ``--video`` / ``--video-fps``, and the Python API's ``video=`` for the path (its
    ``video=`` has no rate: the default one of the format, which passes)."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in FORMATS:  # the Python API's video= has the command line's --video checks
        raise UserError(f"--video {p}: the file must end in .mp4 or .gif",
                        api=f"video={str(p)!r}: the file must end in .mp4 or .gif")
    if p.exists() and p.is_dir():
        said = " is a directory: give a file name ending in .mp4 or .gif"
        raise UserError(f"--video {p}{said}", api=f"video={str(p)!r}{said}")
    fps = float(fps) if fps is not None else FPS[suffix]
    if not 1.0 <= fps <= 120.0:
        raise UserError(f"--video-fps {fps:g}: give a rate between 1 and 120 frames per second")
    if suffix == ".gif" and fps not in GIF_RATES:
        raise UserError(f"--video-fps {fps:g}: a GIF plays at the right speed only at "
                        f"{', '.join(f'{r:g}' for r in GIF_RATES)} fps (frame delays are whole centiseconds)")
    if suffix == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise UserError("MP4 video needs imageio and imageio-ffmpeg: pip install 'swingbullet[video]', "
                            "or write a .gif") from None
    return p, fps


def parse_size(text: str) -> tuple[int, int]:
    """'960x540' -> (960, 540); even numbers between 160 and 3840 (H.264 needs even sizes)."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise UserError(f"--video-size {text!r}: give WIDTHxHEIGHT in pixels, e.g. 960x540") from None
    if not (160 <= w <= 3840 and 90 <= h <= 2160) or w % 2 or h % 2:
        raise UserError(f"--video-size {text}: width 160-3840 and height 90-2160 px, both even")
    return w, h


def _font(size: int) -> ImageFont.ImageFont:
    try:
        from matplotlib import font_manager
        return ImageFont.truetype(font_manager.findfont("DejaVu Sans"), size)
    except (ImportError, OSError, ValueError):
        return ImageFont.load_default(size=size)


class Overlay:
    """Text and bars for one panel, scaled to the panel's height."""

    def __init__(self, flog: FrameLog, title: str, size: tuple[int, int]) -> None:
        self.flog, self.title = flog, title
        self.w, self.h = size
        self.u = self.h / 540.0  # scale unit: 1 at 540 px
        self.font = _font(max(10, int(18 * self.u)))
        self.small = _font(max(9, int(14 * self.u)))
        e = np.array([f.energy for f in flog.frames]) if flog.frames else np.zeros(1)
        gain = e - e[0]
        self.e0 = float(e[0])
        self.e_scale = _nice(max(float(np.max(np.abs(gain))), 1.0))
        self.amp = np.maximum.accumulate(np.abs([f.theta for f in flog.frames])) if flog.frames else np.zeros(1)

    def draw(self, img: Image.Image, k: int) -> None:
        st = self.flog.frames[k]
        d = ImageDraw.Draw(img, "RGBA")
        u, pad = self.u, int(10 * self.u)
        lines = [self.title, f"t = {st.t:6.2f} s",
                 f"swing angle {math.degrees(st.theta):+6.1f} deg",
                 f"amplitude so far {math.degrees(self.amp[k]):5.1f} deg"]
        lh = int(24 * u)
        d.rectangle([pad // 2, pad // 2, pad + int(330 * u), pad + lh * len(lines)], fill=(255, 255, 255, 200))
        for i, text in enumerate(lines):
            d.text((pad, pad + i * lh), text, fill=(0, 0, 0), font=self.font if i else self.font)
        self._posture(d, st)
        self._energy(d, st)

    def _posture(self, d: ImageDraw.ImageDraw, st: FrameState) -> None:
        fl, u = self.flog, self.u
        n = len(fl.joint_names)
        if n == 0:
            return
        bw, row = int(190 * u), int(22 * u)
        x0 = self.w - bw - int(12 * u)
        y0 = int(12 * u)
        d.rectangle([x0 - int(100 * u), y0 - int(6 * u), self.w - int(4 * u), y0 + row * (n + 1)],
                    fill=(255, 255, 255, 200))
        d.text((x0 - int(94 * u), y0 - int(4 * u)), "posture (target |)", fill=(0, 0, 0), font=self.small)
        for j, name in enumerate(fl.joint_names):
            y = y0 + row * (j + 1)
            lo, hi = float(fl.joint_lower[j]), float(fl.joint_upper[j])
            span = hi - lo if hi > lo else 1.0
            d.text((x0 - int(94 * u), y), name, fill=(0, 0, 0), font=self.small)
            top, bot = y + int(4 * u), y + row - int(4 * u)
            d.rectangle([x0, top, x0 + bw, bot], outline=(90, 90, 90), fill=(225, 225, 225))
            frac = min(max((float(st.q[j]) - lo) / span, 0.0), 1.0)
            d.rectangle([x0, top, x0 + int(frac * bw), bot], fill=(60, 110, 200))
            tgt = float(st.target[j]) if j < len(st.target) else math.nan
            if math.isfinite(tgt):
                tx = x0 + int(min(max((tgt - lo) / span, 0.0), 1.0) * bw)
                d.line([tx, top - int(3 * u), tx, bot + int(3 * u)], fill=(200, 30, 30), width=max(2, int(3 * u)))

    def _energy(self, d: ImageDraw.ImageDraw, st: FrameState) -> None:
        u = self.u
        gain = st.energy - self.e0
        x0, y1 = int(14 * u), self.h - int(14 * u)
        bw, bh = int(300 * u), int(18 * u)
        y0 = y1 - bh
        d.rectangle([x0 - int(6 * u), y0 - int(28 * u), x0 + int(370 * u), y1 + int(6 * u)],
                    fill=(255, 255, 255, 200))
        d.text((x0, y0 - int(25 * u)), f"energy gained {gain:+8.1f} J  (scale +-{self.e_scale:g} J)",
               fill=(0, 0, 0), font=self.small)
        mid = x0 + bw // 2
        d.rectangle([x0, y0, x0 + bw, y1], outline=(90, 90, 90), fill=(225, 225, 225))
        end = mid + int(max(-1.0, min(1.0, gain / self.e_scale)) * bw / 2)
        d.rectangle([min(mid, end), y0, max(mid, end), y1], fill=(40, 160, 60) if gain >= 0 else (200, 50, 50))
        d.line([mid, y0, mid, y1], fill=(0, 0, 0), width=1)


def _nice(x: float) -> float:
    """The smallest 1, 2 or 5 x 10^k >= x."""
    k = 10.0 ** math.floor(math.log10(x))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * k >= x:
            return m * k
    return 10.0 * k


def frames(panels: Sequence[tuple[FrameLog, Scene, str]]) -> Iterator[np.ndarray]:
    """The clip's frames: every panel drawn and overlaid, two panels per row, the shorter runs held."""
    overlays = [Overlay(fl, title, (sc.width, sc.height)) for fl, sc, title in panels]
    n = max(len(fl.frames) for fl, _, _ in panels)
    cols = 1 if len(panels) == 1 else 2
    rows = math.ceil(len(panels) / cols)
    w, h = panels[0][1].width, panels[0][1].height
    for k in range(n):
        canvas = np.full((rows * h, cols * w, 3), 255, dtype=np.uint8)
        for i, ((fl, sc, _), ov) in enumerate(zip(panels, overlays)):
            if not fl.frames:
                continue
            kk = min(k, len(fl.frames) - 1)
            img = Image.fromarray(sc.draw(fl.frames[kk]))
            ov.draw(img, kk)
            r, c = divmod(i, cols)
            canvas[r * h:(r + 1) * h, c * w:(c + 1) * w] = np.asarray(img)
        yield canvas


def write(path: str | Path, images: Iterable[np.ndarray], fps: float) -> int:
    """Write ``images`` to ``path`` (.mp4 or .gif) at ``fps``, atomically; returns the frame count."""
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    count = 0
    try:
        if path.suffix.lower() == ".mp4":
            import imageio.v2 as imageio
            with imageio.get_writer(tmp, format="FFMPEG", fps=fps, codec="libx264", quality=7,
                                    macro_block_size=2, ffmpeg_log_level="error", pixelformat="yuv420p") as wr:
                for im in images:
                    wr.append_data(im)
                    count += 1
        else:
            pics = []
            for im in images:  # one palette per frame, stored 1 byte per pixel
                pics.append(Image.fromarray(im).quantize(colors=128, method=Image.Quantize.FASTOCTREE))
                count += 1
            if pics:
                pics[0].save(tmp, format="GIF", save_all=True, append_images=pics[1:], loop=0,
                             duration=int(round(1000.0 / fps)), optimize=False, disposal=1)
        if count:
            os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return count


def render_clip(path: str | Path, logs: Sequence[tuple[FrameLog, str]], fps: float,
                size: tuple[int, int] | None = None) -> int:
    """Draw ``logs`` ((FrameLog, title) each, one panel each) into the clip ``path``; returns frames written."""
    path = Path(path)
    if size is None:
        size = GIF_SIZE if path.suffix.lower() == ".gif" else SIZE
    # the world's model only (it may be closed); framed to keep the largest swing angle in the picture
    scenes = [Scene(fl.world, *size, max_angle=max((abs(f.theta) for f in fl.frames), default=0.5))
              for fl, _ in logs]
    try:
        n = write(path, frames([(fl, sc, title) for (fl, title), sc in zip(logs, scenes)]), fps)
    finally:
        for sc in scenes:
            sc.close()
    log.info("wrote %s: %d frames at %g fps, %d x %d px per panel", path, n, fps, *size)
    return n


@dataclass(frozen=True)
class Clip:
    """One requested clip: where, at what rate (frames per simulated second) and panel size (px; None: default)."""
    path: Path
    fps: float
    size: tuple[int, int] | None = None


def frame_logs(world, clips: Sequence[Clip]) -> dict[float, FrameLog]:
    """One FrameLog per distinct frame rate of ``clips``."""
    return {fps: FrameLog(world, fps) for fps in dict.fromkeys(c.fps for c in clips)}


def hook_all(logs: dict[float, FrameLog]) -> Callable[[int], None] | None:
    """One per-control-step hook feeding every FrameLog (None when there is none)."""
    if not logs:
        return None

    def hook(n: int) -> None:
        for fl in logs.values():
            fl(n)
    return hook


def write_clips(clips: Sequence[Clip], logs: dict[float, FrameLog], title: str) -> None:
    """Draw every clip from its FrameLog (after the run; the world may be closed)."""
    for c in clips:
        c.path.parent.mkdir(parents=True, exist_ok=True)
        render_clip(c.path, [(logs[c.fps], title)], c.fps, c.size)
