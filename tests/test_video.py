"""Videos: MP4 and GIF from simulate, their size and frame timing, bad input, and physics untouched."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from swingbullet.cli import main


def _mp4(path):
    import imageio.v2 as imageio
    with imageio.get_reader(path) as r:
        meta = r.get_meta_data()
        frames = [f for f in r]
    return meta, frames


def test_simulate_mp4_default_size_and_rate(tmp_path):
    video = tmp_path / "clip.mp4"
    assert main(["simulate", "--model", "standing", "--duration", "1.0", "--out", str(tmp_path / "o"),
                 "--video", str(video)]) == 0
    meta, frames = _mp4(video)
    assert meta["fps"] == 30.0 and meta["size"] == (960, 540)
    assert len(frames) == 30  # one frame per 1/30 s of simulated time: plays in real time
    f = frames[-1].astype(int)
    assert f.shape == (540, 960, 3) and f.std() > 20  # a picture, not a blank
    # the rider's colours are there: torso red and leg blue (render.COLOURS), not only scenery
    red = (f[:, :, 0] > 150) & (f[:, :, 1] < 90) & (f[:, :, 2] < 90)
    blue = (f[:, :, 2] > 140) & (f[:, :, 0] < 110)
    assert red.sum() > 500 and blue.sum() > 500


def test_gif_timing_and_physics_untouched(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    base = ["simulate", "--model", "pendulum", "--controller", "bangbang", "--duration", "2.0"]
    assert main(base + ["--out", str(a), "--gif"]) == 0
    assert main(base + ["--out", str(b)]) == 0
    assert (a / "trajectory.csv").read_bytes() == (b / "trajectory.csv").read_bytes()
    with Image.open(a / "animation.gif") as im:
        assert im.size == (640, 360) and im.n_frames == 40  # 20 fps x 2 s
        assert im.info["duration"] == 50  # ms: 20 fps exactly (GIF delays are whole centiseconds)
        im.seek(39)
        assert np.asarray(im.convert("RGB")).std() > 20


@pytest.mark.parametrize("extra, message", [
    (["--video", "x.avi"], "must end in .mp4 or .gif"),
    (["--video", "x.gif", "--video-fps", "30"], "GIF plays at the right speed only"),
    (["--video", "x.mp4", "--video-size", "961x540"], "both even"),
    (["--video-size", "640x360"], "need --video"),
])
def test_bad_video_input_is_one_line_exit_2(tmp_path, capsys, extra, message, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "o"
    assert main(["simulate", "--model", "pendulum", "--duration", "1", "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]
    assert not out.exists() and not list(tmp_path.iterdir())
