"""Tiny synthetic demonstrations for the recogniser's tests: a blob 'hand' fetches a square 'object'.

idle (no hand in view) → move (the hand enters and travels to the object) → pick (it stays on the
object, jittering) → move (it carries the object out of view) → idle. Drawn with cv2 and written as
mp4 (mp4v) with a `frame,primitive` labels CSV beside, or as a `mimic dataset demos`-like folder.
"""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np

SIZE = (64, 96)  # height, width


def demo_frames(seed: int) -> tuple[list[np.ndarray], list[str]]:
    rng = np.random.default_rng(seed)
    h, w = SIZE
    background = rng.integers(90, 170, 3).tolist()
    obj_colour = rng.integers(0, 255, 3).tolist()
    hand_colour = [int(c) for c in rng.integers(200, 255, 3)]
    obj = np.array([rng.integers(30, w - 20), rng.integers(20, h - 15)], dtype=float)
    start = np.array([w + 8.0, rng.integers(5, h - 5)])
    plan: list[tuple[str, int]] = [
        ("idle", int(rng.integers(5, 9))),
        ("move", int(rng.integers(8, 12))),
        ("pick", int(rng.integers(5, 8))),
        ("move", int(rng.integers(8, 12))),
        ("idle", int(rng.integers(4, 7))),
    ]
    frames, labels = [], []
    hand, carried = start.copy(), False
    exit_to = np.array([-10.0, rng.integers(5, h - 5)])
    for phase, (label, n) in enumerate(plan):
        for k in range(n):
            img = np.full((h, w, 3), background, np.uint8)
            if phase == 1:
                hand = start + (obj - start) * (k + 1) / n
            elif phase == 2:
                hand = obj + rng.normal(0, 0.4, 2)
            elif phase == 3:
                carried = True
                hand = obj + (exit_to - obj) * (k + 1) / n
            o = hand if carried else obj
            if not (carried and phase == 4):
                cv2.rectangle(
                    img, (int(o[0]) - 4, int(o[1]) - 4), (int(o[0]) + 4, int(o[1]) + 4), obj_colour, -1
                )
            if phase in (1, 2, 3):
                cv2.circle(img, (int(hand[0]) + 4, int(hand[1]) - 4), 9, hand_colour, -1)
            frames.append(img)
            labels.append(label)
    return frames, labels


def write_demo(video: Path, seed: int, fps: float = 15.0, labels: Path | None = None) -> list[str]:
    frames, names = demo_frames(seed)
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"mp4v"), fps, (SIZE[1], SIZE[0]))  # type: ignore[attr-defined]
    for rgb in frames:
        writer.write(cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    writer.release()
    labels = labels or video.with_suffix(".labels.csv")
    labels.write_text("frame,primitive\n" + "".join(f"{i},{n}\n" for i, n in enumerate(names)))
    return names


def write_dataset(root: Path, n_train: int = 12, n_val: int = 3, n_test: int = 3) -> Path:
    """A folder laid out as `mimic dataset demos` writes it (manifest.json, train/val/test)."""
    videos = []
    seed = 0
    for split, n in (("train", n_train), ("val", n_val), ("test", n_test)):
        (root / split).mkdir(parents=True, exist_ok=True)
        for _ in range(n):
            vid = f"{seed:05d}"
            names = write_demo(root / split / f"{vid}.mp4", seed)
            videos.append(
                {
                    "id": vid,
                    "split": split,
                    "video": f"{split}/{vid}.mp4",
                    "labels": f"{split}/{vid}.labels.csv",
                    "seed": seed,
                    "frames": len(names),
                }
            )
            seed += 1
    (root / "manifest.json").write_text(json.dumps({"version": 1, "fps": 15, "videos": videos}))
    return root
