"""Which object each key primitive of a demonstration acted on, from the video's own frames.

    objects = find_objects(background, classes, scale)       # the opening idle frame: blobs + classes
    roles = assign_roles(frames, segments, objects)          # one Role per segment

The opening idle frames show the scene without the hand (DESIGN.md), so their median is the
background: objects are the blobs that stand out from the table there, each given the catalog class
whose colour (up to the light's gain) and apparent size fit best. Every later frame's difference
from the background is the person's arm plus whatever it moved; the arm enters from the image
border, so its far end (the tip) is the fingers, or what they hold. Then, per acting segment:

- pick / push / rotate: the object the tip comes closest to, weighted for pick and push by how much
  of the object's place is still changed after the segment (a picked or pushed object has left it;
  one the arm only passed in front of shows again);
- place / tilt: the held object is the one last picked (the grammar), the target the object under
  the tip at the segment's end (place) or middle (tilt), `table` for a place or push on no object.

Only shapes that can play a role are considered (a place goes onto a container, only a bottle is
tilted or turned). A role whose score falls below MIN_SCORE is None: unsure, a person must check.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from perception.detectors import ClassInfo

TABLE = "table"
ACTING = ("pick", "place", "push", "tilt", "rotate")
CONTAINER_SHAPES = ("open-box", "plate", "bowl", "zone")
WALLED_SHAPES = ("open-box", "bowl")  # containers whose walls can hide what was put in them
BOTTLE_SHAPES = ("bottle",)
SMOOTH_SHAPES = ("sphere", "ellipsoid", "capsule")
ROUND_SHAPES = ("sphere", "cylinder", "bottle", "plate", "bowl", "ellipsoid", "capsule")
L_WEIGHT = 0.4  # shading and shadows change lightness more than hue: weigh L less
STAND_L_WEIGHT = 0.4  # finding objects in the background frame
CHANGE_L_WEIGHT = 0.4  # finding the arm: a dark hand on a dark table differs mostly in lightness
CHANGE = 14.0  # weighted Lab units: a pixel this far from the background has changed
STAND_OUT = 12.0  # weighted Lab units from every background colour: an object pixel
BACKGROUND_SHARE = 0.06  # a colour cluster holding this share of the frame is background
MIN_BLOB = 25  # pixels: smaller blobs are noise
ARM_GAP = 5  # half-size pixels: gaps in the arm's changed pixels closed before its tip is sought
HAND_GAP = 9  # half-size pixels: gaps closed between the sleeve's end and pieces of a faint hand
PRESENCE = 12  # pixels: how far a background colour reaches from its own regions
LARGE = 0.03  # share of the frame: a background colour's own regions are at least this big
SPLIT = 18.0  # weighted Lab units between the two colours of a blob that is two objects
LINE_HALF = 2.6  # pixels: a blob thinner than twice this everywhere is a painted line
NEAR = 25.0  # pixels: the tip this close to an object is on it
HAND_FRAMES, HAND_RADIUS = 6, 6  # frames before the first pick, and pixels round the tip: the empty hand
HAND_LENGTH = 30.0  # pixels: from the sleeve's end to the finger tips, about 18 cm at the table
MIN_SCORE = 0.3
FAR = 0.05  # an object this unlikely (far from the tip, not moved) is not what the hand acted on
HELD_COLOUR = 12.0  # weighted Lab units: a pixel this close to the held object's colour is of it
HELD_REACH = 45.0  # pixels from the arm's tip: where the held object can be
HELD_SHOWS = 0.3  # share of its own area: less of the held object in view is hidden (in a box)
ON_ABOVE = 4.0  # pixels: a bottom this far above a container's outline still rests on it
REST_FRAMES = 3  # the last frames of a place: the object rests where it was put
ON_MIN = 0.4  # a place's mean fit below this: on the table
ON_SCALE = 4.0  # pixels outside the container's outline that cost a place's fit a factor e
MIN_CLASS_SCORE = 0.3  # a blob no class fits this well is not an object (a mark, a shadow)
REFRESH_MARGIN = 4  # pixels round a region the background is brought up to date in
PUT_ABOVE, PUT_BELOW, PUT_SIDE = 8, 30, 18  # pixels round the tip where a place's object came to rest
SIDE_ELEVATION = math.radians(30.0)  # the side camera looks down at about this angle


class SegmentLike(Protocol):
    """A key primitive's frames (perception.window_filter.Segment), end exclusive."""

    @property
    def primitive(self) -> str: ...
    @property
    def start(self) -> int: ...
    @property
    def end(self) -> int: ...


@dataclass
class SceneObject:
    """One blob of the background frame and the class it was given."""

    cls: str
    score: float
    mask: np.ndarray  # (H, W) bool
    alternatives: list[tuple[str, float]] = field(default_factory=list)  # the next classes, best first

    @property
    def box(self) -> tuple[int, int, int, int]:
        vs, us = np.nonzero(self.mask)
        return int(us.min()), int(vs.min()), int(us.max()), int(vs.max())


@dataclass(frozen=True)
class Role:
    """The object (and target) of one segment; None where unsure or where the primitive has none.

    A score is how sure the choice of blob is (for a place or tilt's object: the pick's) times how
    well its class fits the blob; `table`'s score is how clearly no container took the object.
    """

    object: str | None = None
    target: str | None = None
    object_score: float = 0.0
    target_score: float = 0.0


# --- colour ---------------------------------------------------------------------------------------


def to_lab(image: np.ndarray, l_weight: float = L_WEIGHT) -> np.ndarray:
    """uint8 RGB (..., 3) → float Lab with L weighted by `l_weight`."""
    import cv2

    lab = cv2.cvtColor(image.astype(np.float32) / 255.0, cv2.COLOR_RGB2LAB)
    return lab * np.array([l_weight, 1.0, 1.0], np.float32)


def background_of(frames: np.ndarray, segments: Sequence[SegmentLike]) -> np.ndarray:
    """The median of the opening idle frames (the first frame when the video opens with the hand)."""
    first = segments[0] if segments else None
    end = first.end if first is not None and first.primitive == "idle" else 1
    return np.median(frames[: max(1, end)], axis=0).astype(np.uint8)


# --- objects in the background ----------------------------------------------------------------------


def find_objects(
    background: np.ndarray,
    classes: Sequence[ClassInfo],
    scale: Callable[[float], float] | None = None,
) -> list[SceneObject]:
    """The blobs that stand out from the table's colours, each with its best-fitting class.

    `scale(v)` is the pixels per metre on the table at image row v (None: colour alone decides).
    """
    import cv2

    lab = to_lab(background, STAND_L_WEIGHT)
    h, w = lab.shape[:2]
    fg = stand_out(lab)
    n, comp, stats, _ = cv2.connectedComponentsWithStats(fg, connectivity=8)
    out = []
    for j in range(1, n):
        x0, y0, bw, bh, area = (int(v) for v in stats[j])
        if area < MIN_BLOB or x0 == 0 or y0 == 0 or x0 + bw == w:
            continue  # noise, or cut by a side (the robot's base, the room beyond the table); the
            # bottom edge is the table's near side, where the person's hand zone may run out of view
        for mask in split_by_colour(comp == j, lab):
            if is_line(mask):
                continue  # the hand zone's painted outline, not a body
            ranked = rank_classes(background, mask, classes, scale)
            if ranked and ranked[0][1] >= MIN_CLASS_SCORE:
                out.append(SceneObject(ranked[0][0], ranked[0][1], mask, ranked[1:4]))
    return out


def stand_out(lab: np.ndarray) -> np.ndarray:
    """(H, W) uint8: the pixels far from every background colour present near them.

    Background colours are the big k-means clusters; each counts only within PRESENCE pixels of its
    own large regions, so the white wall behind the table does not hide a white plate on it.
    """
    import cv2

    h, w = lab.shape[:2]
    flat = lab.reshape(-1, 3)
    sample = flat[:: max(1, flat.shape[0] // 8000)].astype(np.float32)
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 0.2)
    cv2.setRNGSeed(0)
    k = 6
    _, labels, centres = cv2.kmeans(sample, k, None, criteria, 3, cv2.KMEANS_PP_CENTERS)
    share = np.bincount(labels.ravel(), minlength=k) / labels.size
    big = centres[share >= BACKGROUND_SHARE]
    dists = np.linalg.norm(flat[:, None, :] - big[None, :, :], axis=2).reshape(h, w, -1)
    nearest = dists.argmin(axis=2)
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * PRESENCE + 1, 2 * PRESENCE + 1))
    best = np.full((h, w), np.inf, np.float32)
    for c in range(len(big)):
        n, comp, stats, _ = cv2.connectedComponentsWithStats((nearest == c).astype(np.uint8), connectivity=4)
        large = np.isin(comp, [i for i in range(1, n) if stats[i, 4] >= LARGE * h * w])
        near = cv2.dilate(large.astype(np.uint8), kernel).astype(bool)
        best = np.where(near, np.minimum(best, dists[:, :, c]), best)
    fg = (best > STAND_OUT).astype(np.uint8)
    small = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
    return cv2.morphologyEx(fg, cv2.MORPH_OPEN, small)


def split_by_colour(mask: np.ndarray, lab: np.ndarray, depth: int = 2) -> list[np.ndarray]:
    """A blob of touching objects (a bottle beside a box) split where its colours differ."""
    import cv2

    if depth == 0 or mask.sum() < 2 * MIN_BLOB:
        return [mask]
    pixels = lab[mask].astype(np.float32)
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 20, 0.2)
    cv2.setRNGSeed(0)
    _, labels, centres = cv2.kmeans(pixels, 2, None, criteria, 2, cv2.KMEANS_PP_CENTERS)
    counts = np.bincount(labels.ravel(), minlength=2)
    if float(np.linalg.norm(centres[0] - centres[1])) < SPLIT or counts.min() < MIN_BLOB:
        return [mask]
    part = np.zeros(mask.shape, np.int32)
    part[mask] = labels.ravel() + 1
    out = []
    small = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
    for c in (1, 2):
        piece = cv2.morphologyEx((part == c).astype(np.uint8), cv2.MORPH_OPEN, small)
        n, comp, stats, _ = cv2.connectedComponentsWithStats(piece, connectivity=8)
        for i in range(1, n):
            if stats[i, 4] >= MIN_BLOB:
                out += split_by_colour(comp == i, lab, depth - 1)
    return out or [mask]


def is_line(mask: np.ndarray) -> bool:
    """A thin stroke or outline (the hand zone's paint): no pixel of it lies LINE_HALF from its edge."""
    import cv2

    inside = cv2.distanceTransform(np.pad(mask, 1).astype(np.uint8), cv2.DIST_L2, 3)
    return float(inside.max()) < LINE_HALF


def rank_classes(
    image: np.ndarray,
    mask: np.ndarray,
    classes: Sequence[ClassInfo],
    scale: Callable[[float], float] | None,
) -> list[tuple[str, float]]:
    """Classes by fit to the blob (score 0..1, best first): colour up to a gain, then apparent area."""
    pixels = image[mask].astype(np.float64) / 255.0
    colour = np.median(pixels, axis=0)
    vs, _ = np.nonzero(mask)
    area = float(mask.sum())
    scored = []
    for c in classes:
        ref = np.array(c.colour, float)
        gain = float(np.clip(colour @ ref / max(ref @ ref, 1e-6), 0.35, 1.5))
        # colour mismatch after the best gain (the light's brightness), and a cost for a strange gain
        mismatch = float(np.linalg.norm(colour - gain * ref)) / 0.08 + abs(math.log(gain / 0.9)) * 1.5
        cost = mismatch
        if scale is not None:
            expected = apparent_area(c, scale(float(vs.max())))
            cost += 0.7 * abs(math.log(area / expected))
        scored.append((c.name, math.exp(-0.5 * cost)))
    scored.sort(key=lambda s: -s[1])
    return [(n, round(s, 4)) for n, s in scored]


def apparent_area(c: ClassInfo, ppm: float) -> float:
    """Pixels a class covers seen obliquely from the side camera: its width times its seen height."""
    sx, sy, sz = c.size
    width = math.sqrt(sx * sy)
    up, down = sz * math.cos(SIDE_ELEVATION), width * math.sin(SIDE_ELEVATION)
    # a box's front and top faces add up; a smooth body's outline is an ellipse's
    seen = math.hypot(up, down) if c.shape in SMOOTH_SHAPES else up + down
    fill = math.pi / 4 if c.shape in ROUND_SHAPES else 1.0
    return max(4.0, width * seen * fill * ppm * ppm)


# --- the arm in each frame ----------------------------------------------------------------------------


def changed(frame_lab: np.ndarray, background_lab: np.ndarray) -> np.ndarray:
    """(H, W) bool: the pixels that differ from the background (the arm and what it moved)."""
    return bool_mask(np.linalg.norm(frame_lab - background_lab, axis=2) > CHANGE)


def bool_mask(mask: np.ndarray) -> np.ndarray:
    import cv2

    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
    return cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_OPEN, kernel).astype(bool)


def arm_tip(change: np.ndarray) -> tuple[float, float] | None:
    """The far end (u, v) of the changed region that enters from the image border; None: no arm.

    Far along the arm, not as the crow flies: the arm bends at the elbow, and its straight-line far
    end is then the elbow. The geodesic distance from where it enters is grown by dilation within the
    arm's pixels at half size; the last pixels reached are the finger tips (or what they hold). A
    hand little different from the table shows only in pieces beyond the sleeve's end: pieces within
    a hand's length of that end are bridged to it, and the far end sought again.
    """
    import cv2

    size = (change.shape[1] // 2, change.shape[0] // 2)
    raw = cv2.resize(change.astype(np.uint8), size, interpolation=cv2.INTER_NEAREST)
    # a sleeve the colour of the table shows in pieces: close the gaps between them
    gap = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (ARM_GAP, ARM_GAP))
    half = cv2.morphologyEx(raw, cv2.MORPH_CLOSE, gap)
    found = _arm_far_end(half)
    if found is None:
        return None
    arm, (u, v) = found
    reach = np.zeros_like(raw)
    cv2.circle(reach, (int(round(u)), int(round(v))), int(HAND_LENGTH / 2), 1, -1)
    wide = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (HAND_GAP, HAND_GAP))
    pieces = cv2.morphologyEx(cv2.bitwise_and(raw, reach) | arm, cv2.MORPH_CLOSE, wide)
    bridged = _arm_far_end(cv2.bitwise_or(half, cv2.bitwise_and(pieces, reach)))
    if bridged is not None:
        u, v = bridged[1]
    return float(2 * u + 0.5), float(2 * v + 0.5)


def _arm_far_end(half: np.ndarray) -> tuple[np.ndarray, tuple[float, float]] | None:
    """(the arm's pixels, the (u, v) its geodesic far end reaches) in a half-size changed mask."""
    import cv2

    small = arm_of(half).astype(np.uint8)
    if not small.any():
        return None
    # it enters where it crosses the border widest (the upper arm); the hand touching the bottom
    # edge while it works near the person must not count as a second way in
    every = slice(None)
    sides: list[tuple[int | slice, int | slice]] = [(0, every), (-1, every), (every, 0), (every, -1)]
    widest = max(sides, key=lambda side: int(small[side].sum()))
    edge = np.zeros_like(small)
    edge[widest] = 1
    reached: np.ndarray = cv2.bitwise_and(small, edge)
    if not reached.any():
        return None
    kernel = np.ones((3, 3), np.uint8)
    front = reached
    for _ in range(small.shape[0] * small.shape[1]):
        grown: np.ndarray = cv2.bitwise_and(cv2.dilate(reached, kernel), small)
        new: np.ndarray = cv2.bitwise_and(grown, 1 - reached)
        if not new.any():
            break
        front, reached = new, grown
    vs, us = np.nonzero(front)
    return small, (float(us.mean()), float(vs.mean()))


# --- roles ----------------------------------------------------------------------------------------


class _Track:
    """Per frame, computed when first asked: the pixels changed from the background, and the arm's tip.

    The background is brought up to date after a pick or a place (`refresh`): an item put into a box
    otherwise stays "changed" for the rest of the video, joins the arm whenever the hand comes near
    the box, and the arm's far end is then sought beyond the hand, in the box.
    """

    def __init__(self, frames: np.ndarray, background: np.ndarray) -> None:
        self.frames = frames
        self._versions: list[tuple[int, np.ndarray]] = [(0, to_lab(background, CHANGE_L_WEIGHT))]
        self._change: dict[int, np.ndarray] = {}
        self._tips: dict[int, tuple[float, float] | None] = {}
        self.skin: np.ndarray | None = None  # the hand's colour (Lab, L_WEIGHT), once it is known

    def _background(self, t: int) -> np.ndarray:
        return next(bg for start, bg in reversed(self._versions) if start <= t)

    def change(self, t: int) -> np.ndarray:
        if t not in self._change:
            self._change[t] = changed(to_lab(self.frames[t], CHANGE_L_WEIGHT), self._background(t))
        return self._change[t]

    def tip(self, t: int) -> tuple[float, float] | None:
        if not 0 <= t < len(self.frames):
            return None
        if t not in self._tips:
            self._tips[t] = arm_tip(self.change(t))
        return self._tips[t]

    def tips(self, frames: range) -> list[tuple[float, float]]:
        return [tp for t in frames if (tp := self.tip(t)) is not None]

    def refresh(self, region: np.ndarray, frames: range) -> None:
        """From frames.start on, the background within `region` (bool (H, W)) is what the last frame of
        `frames` with the least of the arm in it shows there."""
        if not len(frames) or not region.any():
            return
        source = min(reversed(frames), key=lambda t: int((arm_of(self.change(t)) & region).sum()))
        bg = self._background(frames.start).copy()
        bg[region] = to_lab(self.frames[source], CHANGE_L_WEIGHT)[region]
        self._versions.append((frames.start, bg))
        for cache in (self._change, self._tips):
            for t in [t for t in cache if t >= frames.start]:
                del cache[t]


def arm_of(change: np.ndarray) -> np.ndarray:
    """(H, W) bool: the changed pixels joined to the image border (the arm, and what it holds)."""
    import cv2

    n, comp = cv2.connectedComponents(change.astype(np.uint8), connectivity=8)
    border = np.concatenate([comp[0], comp[-1], comp[:, 0], comp[:, -1]])
    touching = np.unique(border[border > 0])
    return np.isin(comp, touching)


def distance_to(obj: SceneObject, point: tuple[float, float]) -> float:
    """Pixels from a point to the nearest pixel of the object's blob (0 inside)."""
    vs, us = np.nonzero(obj.mask)
    return float(np.min(np.hypot(us - point[0], vs - point[1])))


def vacated(obj: SceneObject, track: _Track, frames: range) -> float:
    """The median share of the object's blob changed over these frames (1: it has left; an arm that
    only passed in front of it changes it for a few frames)."""
    area = max(1, int(obj.mask.sum()))
    shares = [float((track.change(t) & obj.mask).sum()) / area for t in frames]
    return float(np.median(shares)) if shares else 0.0


def assign_roles(
    frames: np.ndarray,
    segments: Sequence[SegmentLike],
    objects: Sequence[SceneObject],
    classes: Sequence[ClassInfo],
    background: np.ndarray | None = None,
) -> list[Role]:
    """One Role per segment (empty for idle and move), in order."""
    shapes = {c.name: c.shape for c in classes}
    bg = background if background is not None else background_of(frames, segments)
    track = _Track(frames, bg)
    track.skin = _hand_colour(frames, track, segments)
    n = len(frames)
    h, w = frames.shape[1:3]
    roles: list[Role] = []
    held: int | None = None  # index into objects of what the hand holds
    held_score = 0.0  # how sure the pick was that it took that one
    gone: set[int] = set()  # objects that left their place in the background
    for i, seg in enumerate(segments):
        if seg.primitive not in ACTING:
            roles.append(Role())
            continue
        after_end = next((s.end for s in segments[i + 1 :] if s.primitive in ACTING), n)
        after = range(min(seg.end, n - 1), min(after_end, n))
        next_start = next((s.start for s in segments[i + 1 :] if s.primitive in ACTING), n)
        between = range(min(seg.end, n), max(min(seg.end, n), next_start))
        if seg.primitive in ("pick", "push", "rotate"):
            allowed = _allowed(seg.primitive, objects, shapes, gone)
            k, score = _acted_on(seg, objects, track, allowed, after, seg.primitive != "rotate")
            if k is None:
                roles.append(Role())
                continue
            obj = objects[k]
            name, sure = _sure(obj.cls, score), round(score * obj.score, 4)
            if seg.primitive == "pick":
                held, held_score = k, score
                taken = [k, *_pieces_of(objects, k)]
                gone.update(taken)
                track.refresh(_grown(np.any([objects[j].mask for j in taken], axis=0)), between)
            if seg.primitive == "push":
                gone.add(k)
                roles.append(Role(name, TABLE, sure, 0.5))
            else:
                roles.append(Role(name, None, sure))
            continue
        # place / tilt: the held object (the one last picked), and the container it goes to
        obj_name = objects[held].cls if held is not None else None
        obj_score = round(held_score * objects[held].score, 4) if held is not None else 0.0
        allowed = [
            j
            for j, o in enumerate(objects)
            if j != held and j not in gone and shapes.get(o.cls) in CONTAINER_SHAPES
        ]
        frames_of = range(seg.start, seg.end)
        if seg.primitive == "place":
            walled = [j for j in allowed if shapes.get(objects[j].cls) in WALLED_SHAPES]
            target, fit = _placed_on(frames, track, seg, objects, held, allowed, walled, bg)
            track.refresh(_put_region((h, w), track.tip(seg.end - 1), objects, target), between)
            held = None
        else:  # a pour lasts: the container under the held vessel over the whole tilt
            target, fit = _container_over(frames, track, frames_of, objects, held, allowed, bg, _under_score)
        target_score = fit if target in (None, TABLE) else round(fit * _class_score(objects, target), 4)
        roles.append(Role(obj_name, _sure(target, fit), obj_score, target_score))
    return roles


def _hand_colour(frames: np.ndarray, track: _Track, segments: Sequence[SegmentLike]) -> np.ndarray | None:
    """The hand's colour: changed pixels round the tip over the frames before the first acting
    segment, where the hand holds nothing yet (None: it was never seen empty)."""
    first = next((s for s in segments if s.primitive in ACTING), None)
    if first is None:
        return None
    pixels = []
    for t in range(max(0, first.start - HAND_FRAMES), first.start):
        tip = track.tip(t)
        if tip is None:
            continue
        u, v, r = int(round(tip[0])), int(round(tip[1])), HAND_RADIUS
        near = np.zeros(track.change(t).shape, bool)
        near[max(0, v - r) : v + r + 1, max(0, u - r) : u + r + 1] = True
        pixels.append(to_lab(frames[t])[near & track.change(t)])
    if not pixels or sum(len(p) for p in pixels) < MIN_BLOB:
        return None
    return np.median(np.concatenate(pixels), axis=0)


def _pieces_of(objects: Sequence[SceneObject], k: int) -> list[int]:
    """Other blobs of k's class touching it: one object split in two by its shading."""
    u0, v0, u1, v1 = objects[k].box
    out = []
    for j, o in enumerate(objects):
        a0, b0, a1, b1 = o.box
        if (
            j != k
            and o.cls == objects[k].cls
            and a0 <= u1 + 2
            and u0 <= a1 + 2
            and b0 <= v1 + 2
            and v0 <= b1 + 2
        ):
            out.append(j)
    return out


def _grown(mask: np.ndarray, by: int = REFRESH_MARGIN) -> np.ndarray:
    import cv2

    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * by + 1, 2 * by + 1))
    return cv2.dilate(mask.astype(np.uint8), kernel).astype(bool)


def _put_region(
    shape: tuple[int, int],
    tip: tuple[float, float] | None,
    objects: Sequence[SceneObject],
    target: str | None,
) -> np.ndarray:
    """Where a place changed the scene: the container it went into, and below the hand's last tip
    (the object hangs below the fingers)."""
    region = np.zeros(shape, bool)
    for o in objects:
        if o.cls == target:
            region |= o.mask
    if tip is not None:
        u, v = int(round(tip[0])), int(round(tip[1]))
        region[max(0, v - PUT_ABOVE) : v + PUT_BELOW, max(0, u - PUT_SIDE) : u + PUT_SIDE] = True
    return _grown(region)


def _class_score(objects: Sequence[SceneObject], name: str) -> float:
    return max((o.score for o in objects if o.cls == name), default=0.0)


def _sure(name: str | None, score: float) -> str | None:
    return name if name is not None and score >= MIN_SCORE else None


def _allowed(
    primitive: str, objects: Sequence[SceneObject], shapes: dict[str, str], gone: set[int]
) -> list[int]:
    out = []
    for j, o in enumerate(objects):
        shape = shapes.get(o.cls)
        if shape == "zone" or (primitive == "rotate" and shape not in BOTTLE_SHAPES):
            continue
        if j in gone:
            continue  # it left its place: its blob in the background is stale
        out.append(j)
    return out or [j for j in range(len(objects)) if shapes.get(objects[j].cls) != "zone"]


def _acted_on(
    seg: SegmentLike,
    objects: Sequence[SceneObject],
    track: _Track,
    allowed: Sequence[int],
    after: range,
    moves: bool,
) -> tuple[int | None, float]:
    """The allowed object the tip stays closest to during the segment (and that then left its place)."""
    tips = track.tips(range(seg.start, seg.end))
    if not tips or not allowed:
        return None, 0.0
    # the first half: the hand closes on (or touches) the object before it moves away with it
    tips = tips[: max(1, (len(tips) + 1) // 2)]
    raw = {}
    for j in allowed:
        d = float(np.median([distance_to(objects[j], tp) for tp in tips]))
        raw[j] = math.exp(-d / NEAR)
        if moves:
            raw[j] *= 0.25 + 0.75 * vacated(objects[j], track, after)
    best = max(raw, key=lambda j: raw[j])
    if raw[best] < FAR:
        return None, 0.0
    # sure when it stands out from the others (and is near at all): its share of all the evidence
    return best, round(raw[best] / (sum(raw.values()) + FAR), 4)


def _held_at(
    frames: np.ndarray,
    track: _Track,
    t: int,
    obj: SceneObject,
    background: np.ndarray,
    near_point: tuple[float, float] | None = None,
) -> tuple[float, float] | None:
    """The bottom centre (u, v) of the held object at frame t: changed pixels of its colour by the
    arm's tip (a sleeve may share its colour), or by `near_point` (where it was let go); None where
    it is hidden (in a box) or out of reach."""
    import cv2

    tip = near_point if near_point is not None else track.tip(t)
    if tip is None:
        return None
    h, w = track.change(t).shape
    vv, uu = np.mgrid[0:h, 0:w]
    reach = np.hypot(uu - tip[0], vv - tip[1]) < HELD_REACH
    colour = np.median(to_lab(background)[obj.mask], axis=0)
    lab = to_lab(frames[t])
    off = np.linalg.norm(lab - colour, axis=2)
    near = off < HELD_COLOUR
    if track.skin is not None:  # a pixel nearer the hand's own colour is the hand's, not the object's
        near &= off < np.linalg.norm(lab - track.skin, axis=2)
    mask = bool_mask(near & track.change(t) & reach)
    n, comp, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    if n < 2:
        return None
    j = 1 + int(np.argmax(stats[1:, 4]))
    if stats[j, 4] < HELD_SHOWS * obj.mask.sum():
        return None
    vs, us = np.nonzero(comp == j)
    return float(us.mean()), float(vs.max())


def _placed_on(
    frames: np.ndarray,
    track: _Track,
    seg: SegmentLike,
    objects: Sequence[SceneObject],
    held: int | None,
    allowed: Sequence[int],
    walled: Sequence[int],
    background: np.ndarray,
) -> tuple[str | None, float]:
    """Where a place put the held object: what its bottom rests on when it still shows at the end
    (a plate, the person's hand, the table), else (hidden: in a box) the container it went down over,
    else the walled container the hand went down nearest to."""
    last = range(max(seg.start, seg.end - REST_FRAMES), seg.end)
    resting = []
    if held is not None:
        obj = objects[held]
        resting = [p for t in last if (p := _held_at(frames, track, t, obj, background))]
        let_go = None if resting else _last_held(frames, track, range(seg.start, last.start), obj, background)
        if let_go is not None:  # the hand already rising away at the end: it rests where it was let go
            resting = [p for t in last if (p := _held_at(frames, track, t, obj, background, let_go))]
    if resting:
        bottom = (float(np.median([p[0] for p in resting])), float(np.median([p[1] for p in resting])))
        fits = {j: _on_score(bottom, objects[j]) for j in allowed}
        best = max(fits, key=lambda j: fits[j]) if fits else None
        if best is not None and fits[best] >= ON_MIN:
            return objects[best].cls, round(fits[best], 4)
        # a "bottom" higher in the image than a box's top edge: the hand, of the item's colour, over it
        if bottom[1] < _top_of(objects, walled):
            walled_target, walled_fit = _walled_near(track, seg, objects, walled)
            if walled_target is not None:
                return walled_target, walled_fit
        return TABLE, round(1.0 - (fits[best] if best is not None else 0.0), 4)
    # hidden at the end: the container it was seen going down over (where it showed), else the tip's
    target, fit = _container_over(
        frames, track, range(seg.start, seg.end), objects, held, allowed, background, _on_score
    )
    if target is not None and fit >= ON_MIN:
        return target, fit
    walled_target, walled_fit = _walled_near(track, seg, objects, walled)
    if walled_target is not None:
        return walled_target, walled_fit
    return TABLE, round(1.0 - fit, 4)


def _last_held(
    frames: np.ndarray, track: _Track, frames_of: range, obj: SceneObject, background: np.ndarray
) -> tuple[float, float] | None:
    """Where the held object last showed by the arm's tip over these frames (its bottom), if it did."""
    for t in reversed(frames_of):
        point = _held_at(frames, track, t, obj, background)
        if point is not None:
            return point
    return None


def _top_of(objects: Sequence[SceneObject], walled: Sequence[int]) -> float:
    """The image row of the lowest top edge among the walled containers (-1: none)."""
    return max((objects[j].box[1] for j in walled), default=-1.0)


def _walled_near(
    track: _Track, seg: SegmentLike, objects: Sequence[SceneObject], walled: Sequence[int]
) -> tuple[str | None, float]:
    """The walled container the tip stays nearest to over the place's second half (the hand down
    in it), for a held object that vanished: the table or a plate would still show it. Where the hand
    is the colour of the box the tip found is the sleeve's end, up to a hand's length short of the
    fingers and above the box rather than on it, so a gap above the outline counts half."""
    half = range((seg.start + seg.end) // 2, seg.end)
    tips = track.tips(half)
    if not tips or not walled:
        return None, 0.0
    raw = {}
    for j in walled:
        u0, v0, u1, v1 = objects[j].box
        gaps = [math.hypot(max(0.0, u0 - u, u - u1), max(0.0, 0.5 * (v0 - v), v - v1)) for u, v in tips]
        raw[j] = math.exp(-float(np.median(gaps)) / HAND_LENGTH)
    best = max(raw, key=lambda j: raw[j])
    score = raw[best] * raw[best] / (sum(raw.values()) + FAR)  # near, and nearer than the others
    if score < MIN_SCORE:
        return None, 0.0
    return objects[best].cls, round(score, 4)


def _container_over(
    frames: np.ndarray,
    track: _Track,
    frames_of: range,
    objects: Sequence[SceneObject],
    held: int | None,
    allowed: Sequence[int],
    background: np.ndarray,
    fit: Callable[[tuple[float, float], SceneObject], float],
) -> tuple[str | None, float]:
    """The allowed container the held object (or, where it is hidden, the tip) fits best on average
    over these frames: a single frame may show the hand no different from a box of its colour."""
    totals = dict.fromkeys(allowed, 0.0)
    points = [
        _held_at(frames, track, t, objects[held], background) if held is not None else None for t in frames_of
    ]
    if sum(p is not None for p in points) < 2:  # the held object hardly shows: follow the tip
        points = [track.tip(t) for t in frames_of]
    seen = 0
    for point in points:
        if point is None:
            continue
        seen += 1
        for j in allowed:
            totals[j] += fit(point, objects[j])
    if not seen or not totals:
        return None, 0.0
    best = max(totals, key=lambda j: totals[j])
    score = round(totals[best] / seen, 4)
    return (objects[best].cls if score >= MIN_SCORE else None), score


def _under_score(point: tuple[float, float], obj: SceneObject) -> float:
    u0, v0, u1, v1 = obj.box
    du = max(0.0, u0 - point[0], point[0] - u1)
    dv = max(0.0, v0 - point[1], point[1] - v1)  # above the blob (the pour's mouth) or below it
    return math.exp(-(du + 0.5 * dv) / (0.5 * NEAR))


def _on_score(point: tuple[float, float], obj: SceneObject) -> float:
    """How well a bottom (or the hand going down) lies within a container's outline, 0..1."""
    u0, v0, u1, v1 = obj.box
    du = max(0.0, u0 - point[0], point[0] - u1)
    dv = max(0.0, v0 - ON_ABOVE - point[1], point[1] - v1)
    return math.exp(-(du + dv) / ON_SCALE)
