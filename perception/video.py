"""Reading a demonstration video: any file OpenCV decodes (mp4, avi, ...) or a folder of frames.

    video = read_video(path, size=(64, 96))   # frames downsampled (cv2.INTER_AREA) as they are read
    video.frames   # uint8 array (n, height, width, 3), RGB
    video.fps      # the file's frame rate; a folder of frames has none, so `folder_fps` (default 15)

A folder of frames is its .png/.jpg/.jpeg files sorted by name (all the same size). Every bad input
is a PerceptionInputError (exit 2) naming the path: not found, not a video OpenCV can read, no frames,
an unreadable frame file, frames of different sizes, and a video of a single frame — a demonstration
needs at least two (motion is the difference between frames; one frame shows no action).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from perception.errors import PerceptionInputError

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg")
MIN_FRAMES = 2
DEFAULT_FOLDER_FPS = 15.0


@dataclass(frozen=True)
class Video:
    path: Path
    frames: Any  # numpy uint8 (n, h, w, 3), RGB
    fps: float
    source_size: tuple[int, int]  # (height, width) before any downsampling

    @property
    def n(self) -> int:
        return int(self.frames.shape[0])

    @property
    def seconds(self) -> float:
        return self.n / self.fps


def read_video(path: Path, size: tuple[int, int] | None = None, folder_fps: float | None = None) -> Video:
    """Decode every frame (RGB), resized to `size` = (height, width) when given."""
    path = Path(path)
    if not path.exists():
        raise PerceptionInputError(
            "video not found", hint="give an existing video file or frame folder", where=str(path)
        )
    if path.is_dir():
        frames, fps, source = _read_folder(path, size, folder_fps or DEFAULT_FOLDER_FPS)
    else:
        frames, fps, source = _read_file(path, size)
    if len(frames) < MIN_FRAMES:
        raise PerceptionInputError(
            "the video has one frame; a demonstration needs at least two",
            hint="record the demonstration as a video (or a folder of its frames)",
            where=str(path),
        )
    import numpy as np

    return Video(path, np.stack(frames), fps, source)


def _resize(rgb: Any, size: tuple[int, int] | None) -> Any:
    import cv2

    if size is None or rgb.shape[:2] == size:
        return rgb
    return cv2.resize(rgb, (size[1], size[0]), interpolation=cv2.INTER_AREA)


def _read_file(path: Path, size: tuple[int, int] | None) -> tuple[list[Any], float, tuple[int, int]]:
    import os

    import cv2

    # FFmpeg's own complaints ("moov atom not found") would precede our error; a user may turn them
    # back on by setting the variable.
    os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")
    cap = cv2.VideoCapture(str(path))
    try:
        if not cap.isOpened():
            raise PerceptionInputError(
                "not a video OpenCV can read",
                hint="give an mp4/avi (or any format your OpenCV decodes) or a folder of .png/.jpg frames",
                where=str(path),
            )
        fps = float(cap.get(cv2.CAP_PROP_FPS) or 0.0)
        frames: list[Any] = []
        source = (0, 0)
        while True:
            ok, bgr = cap.read()
            if not ok or bgr is None:
                break
            source = (int(bgr.shape[0]), int(bgr.shape[1]))
            frames.append(_resize(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), size))
    finally:
        cap.release()
    if not frames:
        raise PerceptionInputError(
            "the video has no frames (or none OpenCV can decode)",
            hint="check that the file plays and is not truncated",
            where=str(path),
        )
    if not 0 < fps < 1000:
        raise PerceptionInputError(
            f"the video gives no usable frame rate ({fps:g})",
            hint="re-encode it with a frame rate, or give its frames as a folder",
            where=str(path),
        )
    return frames, fps, source


def _read_folder(
    path: Path, size: tuple[int, int] | None, fps: float
) -> tuple[list[Any], float, tuple[int, int]]:
    import cv2

    files = sorted(p for p in path.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES and p.is_file())
    if not files:
        raise PerceptionInputError(
            "the folder has no frames (.png, .jpg or .jpeg files)",
            hint="put the video's frames in the folder, named so that they sort in order",
            where=str(path),
        )
    frames: list[Any] = []
    source: tuple[int, int] | None = None
    for f in files:
        bgr = cv2.imread(str(f), cv2.IMREAD_COLOR)
        if bgr is None:
            raise PerceptionInputError(
                "cannot read this frame image", hint="replace or remove it", where=str(f)
            )
        shape = (int(bgr.shape[0]), int(bgr.shape[1]))
        if source is None:
            source = shape
        elif shape != source:
            raise PerceptionInputError(
                f"frame is {shape[1]}x{shape[0]} but the first frame is {source[1]}x{source[0]}",
                hint="every frame of a video must have the same size",
                where=str(f),
            )
        frames.append(_resize(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), size))
    assert source is not None
    return frames, fps, source
