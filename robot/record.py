"""Record a trial as a video: frames from the top or the side camera, saved as mp4 (OpenCV) or gif (Pillow).

The recorder hangs on the executor's step hook and grabs a frame every 1/fps simulated seconds,
so the video runs at real time whatever the wall-clock speed of the simulation.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from robot.errors import RobotInputError

if TYPE_CHECKING:  # robot.world imports pybullet: check_output must not (it runs before any trial)
    from robot.world import Camera, World

FORMATS = (".mp4", ".gif")


class RecordError(RobotInputError, ValueError):
    """The output cannot be written (unknown format, unwritable folder)."""


def check_output(path: Path) -> None:
    """Fail before a trial, not after it, when the video could not be saved."""
    if path.suffix.lower() not in FORMATS:
        raise RecordError(f"cannot record to {path}: use a .mp4 or .gif file name")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise RecordError(f"cannot record to {path}: folder {folder} does not exist")
    if path.is_dir():
        raise RecordError(f"cannot record to {path}: it is a folder")
    if path.exists() and not os.access(path, os.W_OK):
        raise RecordError(f"cannot record to {path}: the file is not writable")
    # Writability of the folder is tried, not inferred from mode bits (root, ACLs, read-only mounts).
    try:
        fd, probe = tempfile.mkstemp(prefix=".mimic-record-", dir=folder)
    except OSError as exc:
        raise RecordError(
            f"cannot record to {path}: folder {folder} is not writable ({exc.strerror})"
        ) from None
    os.close(fd)
    os.unlink(probe)


class Recorder:
    def __init__(self, camera: Camera, fps: int = 12) -> None:
        from robot.world import PHYSICS_HZ

        self.camera = camera
        self.fps = fps
        self.every = max(1, PHYSICS_HZ // fps)
        self.frames: list[np.ndarray] = []
        self._count = 0

    def hook(self, world: World) -> None:
        self._count += 1
        if self._count % self.every == 0:
            self.capture(world)

    def capture(self, world: World) -> None:
        self.frames.append(world.render(self.camera))

    def save(self, path: Path) -> Path:
        check_output(path)
        if not self.frames:
            raise RecordError("no frames were recorded")
        try:
            return self._write(path)
        except OSError as exc:  # a disk that filled during the trial
            raise RecordError(f"cannot record to {path}: {exc.strerror or exc}") from None

    def _write(self, path: Path) -> Path:
        if path.suffix.lower() == ".gif":
            from PIL import Image

            images = [Image.fromarray(f).convert("P", palette=Image.Palette.ADAPTIVE) for f in self.frames]
            images[0].save(
                path, save_all=True, append_images=images[1:], duration=int(1000 / self.fps), loop=0
            )
        else:
            import cv2

            h, w = self.frames[0].shape[:2]
            writer = cv2.VideoWriter(str(path), cv2.VideoWriter.fourcc(*"mp4v"), self.fps, (w, h))
            if not writer.isOpened():
                raise RecordError(f"OpenCV cannot write {path}")
            for frame in self.frames:
                writer.write(np.ascontiguousarray(frame[:, :, ::-1]))
            writer.release()
        return path
