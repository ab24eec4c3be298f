"""The catalog's shapes and sizes as checks on the segmenter's detections.

- joined_fragments: two detections of one class that touch, each too short for the class and
  together its size, are one object the network split (two centre peaks on a long spoon or carrot,
  a large box's two halves).
- checked_class: a ball or a cube, told apart by the outline.
- seen_whole: a container's or the hand's mask with what lies in or on it added back, for its pose
  (an apple in the box hides part of it: the visible pixels' mean moves away from the apple).

The segmenter hesitates between a red block and an apple: both red, both about 1,200 pixels from the
top camera (the block's sides show in perspective). Their outlines differ. A ball's outline is a
disc from any side, filling about 0.9 of its smallest enclosing circle; a cube's is a square or a
hexagon, filling 2/pi = 0.64 at most. The network's masks round the corners and a neighbour may
hide part of a ball, so the outline's convex hull is measured and a band between the kinds is no
verdict: on the segmenter's own masks of the 250 validation images the hull fill of red blocks is
0.70-0.79 (q10-q90), of apples 0.85-0.95, of tomatoes 0.80-0.94. When the network's first class is
one kind, the outline shows the other and one of the network's other candidates is of that kind,
the candidate is taken.

Only those two kinds are judged by outline: a cylinder, a bottle or a bowl shows its side in perspective and
its outline depends on where it stands; everything with a main axis is left to the network.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from perception.detectors import ClassInfo, Detection

CUBE_BELOW, BALL_ABOVE = 0.79, 0.83  # hull fill: a cube's outline below, a ball's above; between, no verdict
MIN_SHARE = 0.1  # a candidate the network gives less than this share of the pixels is no candidate
PART_SHORT = 0.75  # a fragment's long side is under this share of the class's length
WHOLE_LONG = 1.3  # the joined outline's long side within this share of it (tops look bigger)
WHOLE_SHORT = 1.5  # and its short side within this share of the class's width
RECEIVER_SHAPES = frozenset({"bowl", "open-box", "plate", "zone"})  # others lie in or on them


def footprint_kind(info: ClassInfo) -> str | None:
    """'ball', 'cube' or None (not judged by shape)."""
    if info.shape == "sphere":
        return "ball"
    if info.shape == "box" and not info.has_axis and math.isclose(info.size[0], info.size[2], rel_tol=0.1):
        return "cube"
    return None


def circle_fill(mask: np.ndarray) -> float | None:
    """The convex hull of the mask's largest outline: its area over its smallest enclosing circle's;
    None when too small."""
    import cv2

    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return None
    outline = cv2.convexHull(max(contours, key=cv2.contourArea))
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
    seen = "cube" if fill < CUBE_BELOW else "ball" if fill > BALL_ABOVE else None
    if seen is None or footprint_kind(info) == seen:
        return det.cls
    shares: dict[str, float] = det.extra.get("classes", {})
    others = [
        (share, cls)
        for cls, share in shares.items()
        if share >= MIN_SHARE and cls in classes and footprint_kind(classes[cls]) == seen
    ]
    return max(others)[1] if others else det.cls


def extent(mask: np.ndarray) -> tuple[float, float]:
    """The (long, short) sides, in pixels, of the mask's smallest rotated rectangle."""
    import cv2

    vs, us = np.nonzero(mask)
    if us.size < 3:
        return float(us.size), float(us.size)
    (_, _), (a, b), _ = cv2.minAreaRect(np.stack([us, vs], 1).astype(np.float32))
    return float(max(a, b)) + 1.0, float(min(a, b)) + 1.0


def joined_fragments(
    detections: list[Detection], classes: Mapping[str, ClassInfo], pixels_per_metre: float
) -> list[Detection]:
    """The detections with each pair of fragments of one object joined (greedily, the largest first).

    Fragments: same class, touching (within 2 px), each one's long side under PART_SHORT of the
    class's length in the image, and the two together no longer than WHOLE_LONG of it and no wider
    than WHOLE_SHORT of its width. Two whole objects lying end to end are each long enough alone.
    A container (RECEIVER_SHAPES) is cut by what lies in it: its pieces may touch through the
    detections lying on them (a grape across a box leaves its end apart), and one piece may be most
    of it; the joined size alone keeps two whole boxes apart."""
    out = list(detections)
    longs = [extent(d.mask)[0] for d in out]  # each mask's extent once; a joined one's anew
    while (pair := _fragment_pair(out, longs, classes, pixels_per_metre)) is not None:
        a_i, b_i = pair
        out[a_i] = _join(out[a_i], out[b_i])
        longs[a_i] = extent(out[a_i].mask)[0]
        del out[b_i], longs[b_i]
    return out


def _fragment_pair(
    out: list[Detection], longs: list[float], classes: Mapping[str, ClassInfo], pixels_per_metre: float
) -> tuple[int, int] | None:
    """The first pair (a, b) of `out`, each in order of decreasing size, that joined_fragments
    joins, or None."""
    import cv2

    grow = np.ones((5, 5), np.uint8)
    order = sorted(range(len(out)), key=lambda i: -int(out[i].mask.sum()))
    for a_i in order:
        a = out[a_i]
        info = classes.get(a.cls)
        if info is None:
            continue
        length = max(info.size[0], info.size[1]) * pixels_per_metre
        width = min(info.size[0], info.size[1]) * pixels_per_metre
        receiver = info.shape in RECEIVER_SHAPES
        if longs[a_i] >= PART_SHORT * length and not receiver:
            continue
        near = cv2.dilate(a.mask.astype(np.uint8), grow) > 0
        if receiver:  # through what lies on it: the other classes' detections that touch it
            lying = [d.mask for d in out if d.cls != a.cls and (near & d.mask).any()]
            if lying:
                near = cv2.dilate((a.mask | np.logical_or.reduce(lying)).astype(np.uint8), grow) > 0
        for b_i in order:
            b = out[b_i]
            if b_i == a_i or b.cls != a.cls or not (near & b.mask).any():
                continue
            if longs[b_i] >= PART_SHORT * length and (longs[a_i] >= PART_SHORT * length or not receiver):
                continue
            long_side, short_side = extent(a.mask | b.mask)
            if long_side <= WHOLE_LONG * length and short_side <= WHOLE_SHORT * width:
                return a_i, b_i
    return None


def _join(a: Detection, b: Detection) -> Detection:
    na, nb = float(a.mask.sum()), float(b.mask.sum())
    wa, wb = na / (na + nb), nb / (na + nb)
    shares: dict[str, float] = {}
    for det, w in ((a, wa), (b, wb)):
        for cls, share in det.extra.get("classes", {det.cls: 1.0}).items():
            shares[cls] = shares.get(cls, 0.0) + w * share
    extra = {**a.extra, "classes": shares, "joined": 2, "cut": bool(a.extra.get("cut") or b.extra.get("cut"))}
    return Detection(a.cls, a.mask | b.mask, round(wa * a.score + wb * b.score, 4), extra)


def seen_whole(mask: np.ndarray, detected: np.ndarray, info: ClassInfo) -> np.ndarray:
    """For a shape others lie in or on (RECEIVER_SHAPES), the mask with the detected pixels
    (`detected`: every detection's, this one's among them, one boolean image) that lie within its
    outline's convex hull: what hides part of it. Their footprints are convex from above, so the
    hull is their outline. Any other shape's mask is returned as it is."""
    import cv2

    if info.shape not in RECEIVER_SHAPES:
        return mask
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    if not contours:
        return mask
    hull = np.zeros(mask.shape, np.uint8)
    cv2.fillConvexPoly(hull, cv2.convexHull(np.concatenate(contours)), 1)
    return mask | (hull.astype(bool) & detected)
