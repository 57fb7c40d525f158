"""Headless frames with PyBullet's TinyRenderer, and GIF writing (Pillow)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from ._bullet import pb
from .world import SwingWorld

WIDTH, HEIGHT = 320, 240  # px
GIF_FPS = 15.0  # frames per second of simulated time


class GifRecorder:
    """Grabs a frame every ``1/GIF_FPS`` s of simulated time from a world's side view."""

    def __init__(self, world: SwingWorld) -> None:
        self.world = world
        c = world.client
        reach = world.pivot_height
        target = [0.0, 0.0, world.pivot_height * 0.55]
        self._view = c.computeViewMatrix(cameraEyePosition=[0.0, -2.2 * reach, target[2]],
                                         cameraTargetPosition=target, cameraUpVector=[0, 0, 1])
        self._proj = c.computeProjectionMatrixFOV(fov=45, aspect=WIDTH / HEIGHT, nearVal=0.1, farVal=50)
        self.frames: list[np.ndarray] = []
        self._every = max(1, int(round(1.0 / (GIF_FPS * world.control_dt))))
        self._count = 0

    def __call__(self, _n: int = 1) -> None:
        """Step hook: grab a frame when due."""
        if self._count % self._every == 0:
            self.grab()
        self._count += 1

    def grab(self) -> None:
        img = self.world.client.getCameraImage(WIDTH, HEIGHT, self._view, self._proj,
                                               renderer=pb.ER_TINY_RENDERER)
        rgba = np.reshape(np.asarray(img[2], dtype=np.uint8), (HEIGHT, WIDTH, 4))
        self.frames.append(rgba[:, :, :3].copy())

    def save(self, path: str | Path) -> None:
        from PIL import Image
        if not self.frames:
            self.grab()
        images = [Image.fromarray(f) for f in self.frames]
        images[0].save(path, save_all=True, append_images=images[1:], loop=0,
                       duration=int(1000 / GIF_FPS), optimize=False)
