"""Clear spots on the table round a point: where a freed cap is set down beside its bottle, or a
bottle beside its holder when the camera cannot line it up with the holder's slots."""

from __future__ import annotations

import math
from collections.abc import Iterable

from robot.skills.motions import Motions

FOOTPRINT_GAP = 0.02  # m kept from another object's footprint circle, besides the room asked for
ROOMY = 0.08  # m: more room than this counts the same (then nearer the robot comes first)


def clear_spots(
    m: Motions,
    x: float,
    y: float,
    distance: float,
    room: float,
    area: tuple[tuple[float, float], tuple[float, float]],
    skip: Iterable[str] = (),
    circles: Iterable[tuple[float, float, float]] = (),
) -> list[tuple[float, float]]:
    """Spots `distance` from (x, y) in `area` ((x0, x1), (y0, y1)) with at least `room` to every
    other object's footprint (the objects named in `skip` and the zones aside) and to the `circles`
    (x, y, radius); the roomiest first, then those towards the robot (reached without crossing
    what stands at (x, y))."""
    (x0, x1), (y0, y1) = area
    skipped = set(skip)
    others = [
        (o.x, o.y, obj.spec.footprint_radius)
        for name, obj in m.world.objects.items()
        if name not in skipped and obj.spec.shape != "zone"
        for o in (m.pose(name),)
    ]
    others += list(circles)
    toward = math.atan2(-y, -x)
    out = []
    for k in range(12):
        a = toward + (math.pi / 6) * ((k + 1) // 2) * (1 if k % 2 else -1)
        sx, sy = x + distance * math.cos(a), y + distance * math.sin(a)
        if not (x0 <= sx <= x1 and y0 <= sy <= y1):
            continue
        clear = min(
            (math.hypot(ox - sx, oy - sy) - r - FOOTPRINT_GAP for ox, oy, r in others), default=math.inf
        )
        if clear >= room:
            out.append((clear, k, sx, sy))
    # Roomiest first: a cap set down against a box would be in the way when the box is carried.
    return [(sx, sy) for _, _, sx, sy in sorted(out, key=lambda o: (-min(o[0], ROOMY), o[1]))]
