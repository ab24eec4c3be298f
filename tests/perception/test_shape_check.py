"""The ball-or-cube check on the segmenter's class, on outlines drawn with OpenCV."""

from __future__ import annotations

import cv2
import numpy as np

from perception.detectors import ClassInfo, Detection
from perception.shape_check import checked_class, circle_fill, footprint_kind

CLASSES = {
    "apple": ClassInfo("apple", "sphere", (0.07, 0.07, 0.07), (0.8, 0.1, 0.1)),
    "red-block": ClassInfo("red-block", "box", (0.05, 0.05, 0.05), (0.85, 0.1, 0.1)),
    "cake": ClassInfo("cake", "cylinder", (0.06, 0.06, 0.05), (0.95, 0.8, 0.8)),
    "sponge": ClassInfo("sponge", "box", (0.1, 0.06, 0.03), (0.95, 0.9, 0.2)),
}


def disc() -> np.ndarray:
    mask = np.zeros((120, 120), np.uint8)
    cv2.circle(mask, (60, 60), 20, 1, -1)
    return mask > 0


def square(angle: float = 20.0) -> np.ndarray:
    mask = np.zeros((120, 120), np.uint8)
    box = cv2.boxPoints(((60.0, 60.0), (34.0, 34.0), angle)).astype(np.int32)
    cv2.fillPoly(mask, [box], 1)
    return mask > 0


def test_outlines_fill_their_enclosing_circle_as_a_ball_or_a_cube_does() -> None:
    assert circle_fill(disc()) > 0.85
    assert 0.55 < circle_fill(square()) < 0.7
    assert circle_fill(np.zeros((20, 20), bool)) is None
    assert [footprint_kind(CLASSES[c]) for c in CLASSES] == ["ball", "cube", None, None]


def test_the_candidate_whose_kind_the_outline_shows_is_taken() -> None:
    hesitant = {"apple": 0.6, "red-block": 0.35}
    assert checked_class(Detection("apple", square(), 0.6, {"classes": hesitant}), CLASSES) == "red-block"
    assert (
        checked_class(
            Detection("red-block", disc(), 0.5, {"classes": {"red-block": 0.55, "apple": 0.4}}), CLASSES
        )
        == "apple"
    )
    # the outline agrees, or no candidate of the other kind has a real share: the network's class stays
    assert checked_class(Detection("apple", disc(), 0.6, {"classes": hesitant}), CLASSES) == "apple"
    assert (
        checked_class(
            Detection("apple", square(), 0.9, {"classes": {"apple": 0.93, "red-block": 0.05}}), CLASSES
        )
        == "apple"
    )
    assert checked_class(Detection("apple", square(), 0.9), CLASSES) == "apple"
    # a cylinder's outline depends on where it stands: not judged
    assert (
        checked_class(Detection("cake", square(), 0.6, {"classes": {"cake": 0.5, "red-block": 0.4}}), CLASSES)
        == "cake"
    )
