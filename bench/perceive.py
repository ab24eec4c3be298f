"""Perception speed: `mimic perceive` against the video's own length, beside decode-only.

`python -m bench perceive [--seconds=S] [--video=FILE]` times, on a 30 fps 240 × 360 video (a
demonstration from data/demos when given with --video, else a synthetic one of S seconds, default 20,
drawn with OpenCV: a moving skin-coloured blob over a table), in the same run:
- decode only: `perception.video.read_video` at the model's input size (FFmpeg decode + INTER_AREA);
- perceive: `mimic.perceive.perceive` with the shipped model (decode, resample to the model's 15 fps,
  CNN + LSTM, the default window filter), the whole thing a user waits for, model load included.
Reported: video seconds per wall second (faster than real time when > 1), best of 3 runs.
Target: perceive > 1x real time.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path


def synthetic_video(path: Path, seconds: float, fps: float = 30.0) -> None:
    import cv2
    import numpy as np

    h, w = 240, 360
    n = int(seconds * fps)
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), fps, (w, h))  # type: ignore[attr-defined]
    rng = np.random.default_rng(0)
    table = np.full((h, w, 3), (170, 180, 185), np.uint8)
    cv2.rectangle(table, (90, 60), (270, 200), (200, 205, 210), -1)
    for i in range(n):
        img = table.copy()
        phase = (i / n) * 2 * np.pi
        x, y = int(180 + 120 * np.cos(phase)), int(120 + 60 * np.sin(2 * phase))
        cv2.circle(img, (x, y), 18, (90, 120, 170), -1)
        cv2.rectangle(img, (x, y - 10), (min(w - 1, x + 200), y + 10), (110, 110, 60), -1)
        img = cv2.add(img, rng.integers(0, 6, img.shape, dtype=np.uint8))  # type: ignore[assignment]
        writer.write(img)
    writer.release()


def best_of(runs: int, fn) -> float:  # type: ignore[no-untyped-def]
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(argv: list[str]) -> int:
    seconds, video = 20.0, None
    for arg in argv:
        if arg.startswith("--seconds="):
            seconds = float(arg.split("=", 1)[1])
        elif arg.startswith("--video="):
            video = Path(arg.split("=", 1)[1])
    from mimic.perceive import default_model, load_recognizer, perceive
    from perception.video import read_video

    config = load_recognizer(None).config
    with tempfile.TemporaryDirectory() as tmp:
        if video is None:
            video = Path(tmp) / "bench.mp4"
            synthetic_video(video, seconds)
        clip = read_video(video, size=(config.height, config.width))
        length = clip.seconds
        decode = best_of(3, lambda: read_video(video, size=(config.height, config.width)))
        full = best_of(3, lambda: perceive(video))
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(
        f"perceive benchmark: {video.name if video else ''} {clip.n} frames, {clip.fps:g} fps, "
        f"{clip.source_size[0]}x{clip.source_size[1]}, {length:.1f} s of video; model {default_model().name} "
        f"({config.height}x{config.width} input at {config.fps:g} fps, motion {config.motion}); best of 3"
    )
    print(f"{'stage':34} {'wall s':>8} {'x real time':>12}")
    print(f"{'decode only (baseline)':34} {decode:>8.2f} {length / decode:>11.1f}x")
    print(f"{'perceive (decode + model + filter)':34} {full:>8.2f} {length / full:>11.1f}x")
    print(f"model + filter alone (difference): {max(full - decode, 1e-9):.2f} s; load average {load:.1f}")
    print("target: perceive > 1x real time")
    return 0 if length / full > 1.0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
