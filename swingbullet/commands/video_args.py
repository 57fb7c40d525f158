"""The video options simulate, replay and compare share: --video FILE, --video-size, --video-fps, --gif."""

from __future__ import annotations

import argparse
from pathlib import Path
from ..errors import UserError
from ..video import Clip


def add_video_arguments(p: argparse.ArgumentParser, gif: bool = True, what: str = "the run") -> None:
    p.add_argument("--video", metavar="FILE", help=f"also write a video of {what}: FILE.mp4 (H.264, needs the video "
                   "extra) or FILE.gif; 960x540 at 30 fps for MP4, 640x360 at 20 fps for GIF, in simulated time")
    p.add_argument("--video-size", metavar="WxH", help="video panel size in pixels (default 960x540 MP4, 640x360 GIF)")
    p.add_argument("--video-fps", type=float, metavar="FPS", help="video frames per simulated second (default 30 "
                   "MP4, 20 GIF; a GIF only at 10, 20, 25 or 50)")
    if gif:
        p.add_argument("--gif", action="store_true", help="also write animation.gif into the output directory "
                       "(the same as --video DIR/animation.gif)")


def clips_from_args(args: argparse.Namespace, out: Path | None = None) -> list[Clip]:
    """The clips asked for, checked before anything runs (bad names, formats, sizes: UserError)."""
    from ..video import check_video_path, parse_size
    size = parse_size(args.video_size) if args.video_size else None
    if args.video_size is None and args.video_fps is None:
        pass
    elif not args.video and not getattr(args, "gif", False):
        raise UserError("--video-size and --video-fps need --video FILE (or --gif)")
    clips = []
    if args.video:
        from ..rundir import check_file_writable
        path, fps = check_video_path(args.video, args.video_fps)
        if path.parent.exists() and not path.parent.is_dir():
            raise UserError(f"--video {path}: {path.parent} is a file, not a directory")
        check_file_writable(path, "--video", getattr(args, "overwrite", False))
        clips.append(Clip(path, fps, size))
    if getattr(args, "gif", False) and out is not None:
        path, fps = check_video_path(out / "animation.gif", args.video_fps if not args.video else None)
        clips.append(Clip(path, fps, size if not args.video else None))
    return clips
