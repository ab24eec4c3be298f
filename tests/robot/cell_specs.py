"""Object specs the robot tests share, sized like their catalog classes (domains/objects.yaml).

The robot takes specs as plain values and never reads the catalog, so its tests spell them out once here.
"""

from __future__ import annotations

from robot.objects import ObjectSpec

BOX = ObjectSpec("plastic-box", "open-box", (0.22, 0.10, 0.06), (0.6, 0.85, 0.95), 0.2, {"wall": 0.006})
BANANA = ObjectSpec("banana", "capsule", (0.16, 0.035, 0.035), (0.95, 0.85, 0.2), 0.12)
CROISSANT = ObjectSpec("croissant", "ellipsoid", (0.12, 0.06, 0.04), (0.85, 0.6, 0.25), 0.06)
BOTTLE = ObjectSpec(
    "blue-bottle",
    "bottle",
    (0.06, 0.06, 0.20),
    (0.1, 0.2, 0.8),
    0.35,
    {"cap_diameter": 0.035, "cap_height": 0.025},
)
PAPER_BOX = ObjectSpec("paper-box", "open-box", (0.18, 0.10, 0.08), (0.75, 0.6, 0.4), 0.15, {"wall": 0.006})
HAND = ObjectSpec("human-hand", "zone", (0.20, 0.15, 0.01), (0.9, 0.7, 0.6), 0.0)
