"""The catalog's footprint shapes as a check on the segmenter's class: a ball or a cube.

The segmenter hesitates between a red block and an apple: both red, both about 1,200 pixels from the
top camera (the block's sides show in perspective). Their outlines differ. A ball's outline is a
disc from any side, filling about 0.9 of its smallest enclosing circle; a cube's is a square or a
hexagon, filling about 2/pi = 0.64 (truth masks of 250 validation images, q10-q90: red block
0.59-0.66, apple 0.86-0.93, tomato 0.84-0.92). So when the network's first class is one kind and
one of its other candidates is the kind the outline shows, the candidate is taken.

Only those two kinds are judged: a cylinder, a bottle or a bowl shows its side in perspective and
its outline depends on where it stands; everything with a main axis is left to the network.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from perception.detectors import ClassInfo, Detection

BALL_FILL, CUBE_FILL = 0.9, 0.64
SPLIT_FILL = 0.5 * (BALL_FILL + CUBE_FILL)
MIN_SHARE = 0.1  # a candidate the network gives less than this share of the pixels is no candidate


def footprint_kind(info: ClassInfo) -> str | None:
    """'ball', 'cube' or None (not judged by shape)."""
    if info.shape == "sphere":
        return "ball"
    if info.shape == "box" and not info.has_axis and math.isclose(info.size[0], info.size[2], rel_tol=0.1):
        return "cube"
    return None


def circle_fill(mask: np.ndarray) -> float | None:
    """The mask's largest outline's area over its smallest enclosing circle's; None when too small."""
    import cv2

    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return None
    outline = max(contours, key=cv2.contourArea)
    area = cv2.contourArea(outline)
    _, radius = cv2.minEnclosingCircle(outline)
    if area < 30 or radius <= 0:
        return None
    return float(area / (math.pi * radius * radius))


def checked_class(det: Detection, classes: Mapping[str, ClassInfo]) -> str:
    """The detection's class after the shape check (its own when the check has nothing to say)."""
    info = classes.get(det.cls)
    if info is None or footprint_kind(info) is None:
        return det.cls
    fill = circle_fill(det.mask)
    if fill is None:
        return det.cls
    seen = "cube" if fill < SPLIT_FILL else "ball"
    if footprint_kind(info) == seen:
        return det.cls
    shares: dict[str, float] = det.extra.get("classes", {})
    others = [
        (share, cls)
        for cls, share in shares.items()
        if share >= MIN_SHARE and cls in classes and footprint_kind(classes[cls]) == seen
    ]
    return max(others)[1] if others else det.cls
