"""The catalog checks on detections (ball or cube, fragments joined), on outlines drawn with OpenCV."""

from __future__ import annotations

import cv2
import numpy as np

from perception.catalog_checks import (
    checked_class,
    circle_fill,
    footprint_kind,
    joined_fragments,
    seen_whole,
)
from perception.detectors import ClassInfo, Detection

CLASSES = {
    "apple": ClassInfo("apple", "sphere", (0.07, 0.07, 0.07), (0.8, 0.1, 0.1)),
    "red-block": ClassInfo("red-block", "box", (0.05, 0.05, 0.05), (0.85, 0.1, 0.1)),
    "cake": ClassInfo("cake", "cylinder", (0.06, 0.06, 0.05), (0.95, 0.8, 0.8)),
    "sponge": ClassInfo("sponge", "box", (0.1, 0.06, 0.03), (0.95, 0.9, 0.2)),
    "spoon": ClassInfo("spoon", "box", (0.15, 0.03, 0.015), (0.75, 0.75, 0.78)),
}
PPM = 400.0  # pixels per metre: a spoon is 60 px long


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
    assert [footprint_kind(CLASSES[c]) for c in CLASSES] == ["ball", "cube", None, None, None]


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


def bar(u0: int, u1: int, v: int = 100, half_width: int = 6) -> np.ndarray:
    mask = np.zeros((200, 300), bool)
    mask[v - half_width : v + half_width, u0:u1] = True
    return mask


def test_two_halves_of_one_spoon_are_joined_but_two_spoons_end_to_end_are_not() -> None:
    halves = [
        Detection("spoon", bar(40, 70), 0.8, {"classes": {"spoon": 0.9}}),
        Detection("spoon", bar(70, 100), 0.6, {"classes": {"spoon": 0.7, "carrot": 0.2}}),
    ]
    (one,) = joined_fragments(halves, CLASSES, PPM)
    assert one.cls == "spoon" and one.mask.sum() == bar(40, 100).sum() and one.score == 0.7
    assert abs(one.extra["classes"]["spoon"] - 0.8) < 1e-6 and one.extra["joined"] == 2
    whole = [Detection("spoon", bar(40, 100), 0.8), Detection("spoon", bar(100, 160), 0.8)]
    assert len(joined_fragments(whole, CLASSES, PPM)) == 2
    apart = [Detection("spoon", bar(40, 70), 0.8), Detection("spoon", bar(75, 105), 0.8)]  # not touching
    assert len(joined_fragments(apart, CLASSES, PPM)) == 2
    other = [Detection("spoon", bar(40, 70), 0.8), Detection("sponge", bar(70, 100), 0.8)]
    assert len(joined_fragments(other, CLASSES, PPM)) == 2


def test_what_lies_in_a_box_is_added_back_to_its_mask_for_its_pose() -> None:
    # An apple near one end of a box hides part of it: the visible pixels' mean moves away from the
    # apple; the box seen whole has its centre back. A spoon's mask is never changed: nothing lies in it.
    box = ClassInfo("plastic-box", "open-box", (0.22, 0.1, 0.06), (0.6, 0.85, 0.95))
    whole = np.zeros((120, 160), np.uint8)
    cv2.rectangle(whole, (20, 30), (139, 89), 1, -1)
    apple = np.zeros_like(whole)
    cv2.circle(apple, (110, 60), 18, 1, -1)
    beside = np.zeros_like(whole)
    cv2.circle(beside, (150, 110), 8, 1, -1)  # another object outside the box
    visible = (whole > 0) & (apple == 0)
    others = (apple > 0) | (beside > 0)
    assert np.nonzero(visible)[1].mean() < 77  # biased away from the apple (centre 79.5)
    restored = seen_whole(visible, others, box)
    assert np.array_equal(restored, whole > 0)
    assert seen_whole(visible, others, CLASSES["spoon"]) is visible


BOX = ClassInfo("plastic-box", "open-box", (0.22, 0.1, 0.06), (0.6, 0.85, 0.95))


def test_a_box_cut_in_two_by_what_lies_across_it_is_one_box_but_two_boxes_are_two() -> None:
    # A grape lying across a box near its end leaves the end apart from the rest: the two pieces
    # touch only through the grape, and the larger one is most of the box. At 400 px/m the box is
    # 88 x 40 px.
    rest = bar(40, 100, half_width=20)
    grape = bar(100, 110, half_width=20)
    end = bar(110, 128, half_width=20)
    pieces = [
        Detection("plastic-box", rest, 0.9),
        Detection("grape", grape, 0.9),
        Detection("plastic-box", end, 0.95),
    ]
    joined = joined_fragments(pieces, {**CLASSES, "plastic-box": BOX}, PPM)
    boxes = [d for d in joined if d.cls == "plastic-box"]
    assert len(boxes) == 1 and boxes[0].mask.sum() == rest.sum() + end.sum()
    # Two whole boxes end to end with a grape between them stay two: together far too long.
    two = [
        Detection("plastic-box", bar(10, 98, half_width=20), 0.9),
        Detection("grape", bar(98, 108, half_width=20), 0.9),
        Detection("plastic-box", bar(108, 196, half_width=20), 0.9),
    ]
    assert (
        len(
            [d for d in joined_fragments(two, {**CLASSES, "plastic-box": BOX}, PPM) if d.cls == "plastic-box"]
        )
        == 2
    )
    # Pieces of a box that nothing joins (a gap of table between them) stay apart.
    gap = [Detection("plastic-box", rest, 0.9), Detection("plastic-box", bar(110, 128, half_width=20), 0.9)]
    assert len(joined_fragments(gap, {**CLASSES, "plastic-box": BOX}, PPM)) == 2
