"""Where in a container to set the next item down: a free spot on its floor, as a person would.

Pure geometry in the container's frame (x along its long side): the floor inside the walls, the
footprints of what already lies there (axis-aligned rectangles), and what the next item needs:
its own footprint and, around its grasp, the bar the open fingers sweep as they let go. Spots
are tried on a 5 mm grid; the first free one in packing order wins: from the -x end wall along
the box's length, each across-the-box column filled from the -y wall, so that what comes later
still finds room (a box as narrow as the plastic box holds one row: its length is what runs out).
A column with no room for a second item like this one beside it gets the item at its middle, off
both walls: an orange set 4 mm from a wall rolls against it when the box is lifted.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

GRID = 0.005  # m
GAP = 0.004  # m kept between footprints, and from the walls
FINGER_HALF_WIDTH = 0.011  # m: an RG2 finger is 22 mm wide
FINGER_REACH = 0.020  # m beyond the item's side: the release opening (+8 mm) and a 12 mm finger
BOX_GRASP_DEPTH = 0.008  # m from a long wall kept free where the box is grasped


@dataclass(frozen=True)
class Rect:
    """An axis-aligned rectangle: centre (x, y) and half extents (hx, hy), in m."""

    x: float
    y: float
    hx: float
    hy: float

    @staticmethod
    def turned(x: float, y: float, hx: float, hy: float, angle: float) -> Rect:
        """The axis-aligned bounds, centred at (x, y), of a hx by hy rectangle turned by `angle`."""
        ca, sa = abs(math.cos(angle)), abs(math.sin(angle))
        return Rect(x, y, ca * hx + sa * hy, sa * hx + ca * hy)

    def overlaps(self, other: Rect, gap: float = 0.0) -> bool:
        return (
            abs(self.x - other.x) < self.hx + other.hx + gap
            and abs(self.y - other.y) < self.hy + other.hy + gap
        )


@dataclass(frozen=True)
class Item:
    """The next item's footprint half extents and the fingers' closing axis ("x" or "y")."""

    hx: float
    hy: float
    close_along: str  # "x", "y", or "" when the fingers stay above the rim (the item is let fall)

    def parts(self, x: float, y: float) -> tuple[Rect, Rect]:
        body = Rect(x, y, self.hx, self.hy)
        if not self.close_along:
            return body, body
        if self.close_along == "y":
            fingers = Rect(x, y, FINGER_HALF_WIDTH, self.hy + FINGER_REACH)
        else:
            fingers = Rect(x, y, self.hx + FINGER_REACH, FINGER_HALF_WIDTH)
        return body, fingers


def free_spot(
    inner_hx: float,
    inner_hy: float,
    occupied: list[Rect],
    item: Item,
    keep_clear: Sequence[Rect] = (),
    centre_alone: bool = True,
) -> tuple[float, float] | None:
    """The first free spot (x, y) for `item` on a floor of half extents (inner_hx, inner_hy); its
    body (not the fingers, which leave) also stays out of `keep_clear`. `centre_alone` False keeps
    an item with no room beside it at the -y wall too."""
    spots = []
    nx, ny = int(inner_hx / GRID), int(inner_hy / GRID)
    for i in range(-nx, nx + 1):
        for j in range(-ny, ny + 1):
            x, y = i * GRID, j * GRID
            body, fingers = item.parts(x, y)
            if not all(_within(r, inner_hx, inner_hy) for r in (body, fingers)):
                continue
            if any(r.overlaps(o, GAP) for r in (body, fingers) for o in occupied):
                continue
            if any(body.overlaps(o) for o in keep_clear):
                continue
            spots.append((x, y))  # packing order: along the length first, then across
    if not spots:
        return None
    x, y = min(spots)
    run = _free_run([sy for sx, sy in spots if sx == x], y)
    if centre_alone and run[1] - run[0] < 2 * item.hy + GAP:  # no room for another like it: off both walls
        y = GRID * round(0.5 * (run[0] + run[1]) / GRID)
    return x, y


def _free_run(ys: list[float], y: float) -> tuple[float, float]:
    """The run of free grid spots, one grid step apart, that contains y: its lowest and highest."""
    free = {round(v / GRID) for v in ys}
    lo = hi = round(y / GRID)
    while lo - 1 in free:
        lo -= 1
    while hi + 1 in free:
        hi += 1
    return lo * GRID, hi * GRID


@dataclass(frozen=True)
class Spot:
    x: float
    y: float
    let_fall: bool  # released from above the rim: no room for the fingers beside it down there


def spot_in_box(
    inner_hx: float,
    inner_hy: float,
    occupied: list[Rect],
    item: Item,
    keep_clear: Sequence[Rect] = (),
) -> Spot | None:
    """Where to set `item` down: on the floor with the fingers beside it, or let fall into a spot
    nearer the box's -x end when the fingers' room would push it along the box, wasting the length
    that what comes next needs (a person drops a small thing into a full box); None: no room."""
    placed = free_spot(inner_hx, inner_hy, occupied, item, keep_clear)
    fallen = free_spot(inner_hx, inner_hy, occupied, Item(item.hx, item.hy, ""), keep_clear)
    if placed is not None and (fallen is None or fallen[0] >= placed[0] - GRID):
        return Spot(*placed, let_fall=False)
    if fallen is not None:
        return Spot(*fallen, let_fall=True)
    return None


def box_grasp_zone(inner_hx: float, inner_hy: float) -> list[Rect]:
    """Inside the long walls at their middle, where the pads close on them when the box itself is
    carried (robot.skills.pick takes a box across its width at its balance point, near the middle
    but for a heavy thing at one end): kept clear of items,
    so that a pad pressed into the wall does not touch what lies behind it."""
    return [Rect(0.0, side * inner_hy, FINGER_HALF_WIDTH + GAP, BOX_GRASP_DEPTH) for side in (-1.0, 1.0)]


def _within(r: Rect, hx: float, hy: float) -> bool:
    return abs(r.x) + r.hx <= hx - GAP + 1e-9 and abs(r.y) + r.hy <= hy - GAP + 1e-9  # 1 nm: float round-off
