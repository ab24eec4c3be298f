"""perception.video_roles on small drawn videos: the objects of the idle frame, the arm's tip, the roles."""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
import pytest

from perception.detectors import ClassInfo
from perception.video_roles import (
    TABLE,
    arm_tip,
    assign_roles,
    background_of,
    find_objects,
    is_line,
    split_by_colour,
    to_lab,
)

H, W = 240, 360
TABLE_RGB = (120, 135, 105)
WALL_RGB = (245, 248, 245)
CLASSES = [
    ClassInfo("apple", "sphere", (0.07, 0.07, 0.07), (0.8, 0.1, 0.1)),
    ClassInfo("plate", "plate", (0.2, 0.2, 0.02), (0.95, 0.95, 0.95)),
    ClassInfo("paper-box", "open-box", (0.18, 0.1, 0.08), (0.75, 0.6, 0.4)),
    ClassInfo("black-bottle", "bottle", (0.06, 0.06, 0.2), (0.08, 0.08, 0.08)),
    ClassInfo("blue-bottle", "bottle", (0.06, 0.06, 0.2), (0.1, 0.25, 0.85)),
    ClassInfo("banana", "capsule", (0.16, 0.035, 0.035), (0.95, 0.85, 0.2)),
]
APPLE_AT, PLATE_AT = (250, 120), (120, 150)  # (u, v) centres in the idle frame
SKIN, SLEEVE = (230, 180, 150), (40, 60, 150)


@dataclass(frozen=True)
class Seg:
    primitive: str
    start: int
    end: int


def table() -> np.ndarray:
    img = np.zeros((H, W, 3), np.uint8)
    img[:] = TABLE_RGB
    img[:60] = WALL_RGB  # the wall behind the table
    cv2.rectangle(img, (40, 200), (110, 235), (230, 220, 40), 2)  # the hand zone's painted outline
    return img


def draw_apple(img: np.ndarray, at: tuple[float, float]) -> None:
    cv2.circle(img, (int(at[0]), int(at[1])), 8, (200, 25, 25), -1)


def draw_plate(img: np.ndarray) -> None:
    cv2.ellipse(img, PLATE_AT, (30, 10), 0, 0, 360, (225, 225, 225), -1)


def draw_arm(img: np.ndarray, tip: tuple[float, float]) -> None:
    """A sleeve from the right border to an elbow above the tip, a skin forearm down to the tip."""
    elbow = (int(tip[0]) + 10, int(tip[1]) - 45)
    cv2.line(img, (W + 20, elbow[1] - 25), elbow, SLEEVE, 16)
    cv2.line(img, elbow, (int(tip[0]), int(tip[1])), SKIN, 9)


def pick_place_video(place_on_plate: bool = True) -> tuple[np.ndarray, list[Seg]]:
    """idle 8, move 10 (to the apple), pick 6, move 10 (to the plate or a bare spot), place 6."""
    frames = []
    dest = (PLATE_AT[0], PLATE_AT[1] - 8) if place_on_plate else (60, 120)
    start = (330.0, 60.0)
    above_apple = (APPLE_AT[0], APPLE_AT[1] - 10)

    def lerp(a: tuple[float, float], b: tuple[float, float], f: float) -> tuple[float, float]:
        return (a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f)

    for _ in range(8):
        img = table()
        draw_plate(img)
        draw_apple(img, APPLE_AT)
        frames.append(img)
    for k in range(10):  # the hand comes in
        img = table()
        draw_plate(img)
        draw_apple(img, APPLE_AT)
        draw_arm(img, lerp(start, above_apple, (k + 1) / 10))
        frames.append(img)
    for k in range(6):  # it closes on the apple and lifts it
        img = table()
        draw_plate(img)
        held = (APPLE_AT[0], APPLE_AT[1] - 2 * k)
        draw_apple(img, held)
        draw_arm(img, (held[0], held[1] - 10))
        frames.append(img)
    lifted = (APPLE_AT[0], APPLE_AT[1] - 10)
    for k in range(10):  # carries it over the destination
        img = table()
        draw_plate(img)
        at = lerp(lifted, (dest[0], dest[1] - 10), (k + 1) / 10)
        draw_apple(img, at)
        draw_arm(img, (at[0], at[1] - 10))
        frames.append(img)
    for k in range(6):  # sets it down and lets go
        img = table()
        draw_plate(img)
        at = lerp((dest[0], dest[1] - 10), dest, min(1.0, (k + 1) / 3))
        draw_apple(img, at)
        draw_arm(img, (at[0] + 2 * k, at[1] - 10 - 2 * k))
        frames.append(img)
    segs = [
        Seg("idle", 0, 8),
        Seg("move", 8, 18),
        Seg("pick", 18, 24),
        Seg("move", 24, 34),
        Seg("place", 34, 40),
    ]
    return np.stack(frames), segs


def test_the_idle_frame_shows_the_apple_and_the_plate_not_the_painted_outline() -> None:
    img = table()
    draw_plate(img)
    draw_apple(img, APPLE_AT)
    objects = find_objects(img, CLASSES)
    assert sorted(o.cls for o in objects) == ["apple", "plate"]
    apple = next(o for o in objects if o.cls == "apple")
    u0, v0, u1, v1 = apple.box
    assert u0 <= APPLE_AT[0] <= u1 and v0 <= APPLE_AT[1] <= v1
    assert apple.alternatives and apple.alternatives[0][1] <= apple.score


def test_a_white_plate_is_found_though_the_wall_above_the_table_is_white() -> None:
    img = table()
    draw_plate(img)
    assert [o.cls for o in find_objects(img, CLASSES)] == ["plate"]


def test_touching_objects_of_different_colours_are_split() -> None:
    img = table()
    cv2.rectangle(img, (150, 120), (200, 150), (190, 150, 100), -1)  # a paper box
    cv2.rectangle(img, (201, 90), (214, 150), (20, 20, 20), -1)  # a black bottle right beside it
    objects = find_objects(img, CLASSES)
    assert sorted(o.cls for o in objects) == ["black-bottle", "paper-box"]


def test_split_by_colour_keeps_a_shaded_object_whole() -> None:
    img = table()
    cv2.rectangle(img, (150, 120), (200, 135), (200, 160, 105), -1)  # a box's lit top face
    cv2.rectangle(img, (150, 136), (200, 150), (175, 140, 92), -1)  # and its darker front
    mask = np.zeros((H, W), bool)
    mask[120:151, 150:201] = True
    assert len(split_by_colour(mask, to_lab(img))) == 1


def test_a_thin_stroke_is_a_line_and_a_carrot_is_not() -> None:
    line = np.zeros((H, W), bool)
    line[100:140, 50:53] = True
    carrot = np.zeros((H, W), bool)
    carrot[100:108, 50:85] = True
    assert is_line(line) and not is_line(carrot)


def test_the_tip_is_the_far_end_along_a_bent_arm_not_the_elbow() -> None:
    # the sleeve runs in from the right border to an elbow far to the left, the forearm hangs down:
    # in a straight line the elbow is the farthest point from where the arm enters
    change = np.zeros((H, W), bool)
    change[40:56, 80:W] = True  # upper arm, entering at u = W - 1
    change[56:130, 84:96] = True  # forearm down to the fingers at v ~ 129
    tip = arm_tip(change)
    assert tip is not None
    assert tip[1] > 115 and 80 <= tip[0] <= 100


def test_a_faint_hand_in_pieces_beyond_the_sleeve_still_ends_the_arm() -> None:
    # a dark hand on a dark table: only specks of it differ from the background, a few pixels apart
    change = np.zeros((H, W), bool)
    change[60:76, 150:W] = True  # the sleeve, in from the right border, ending at u = 150
    for k in range(6):  # the hand's specks, down and to the left of the sleeve's end
        change[78 + 5 * k : 81 + 5 * k, 144 - 4 * k : 147 - 4 * k] = True
    tip = arm_tip(change)
    assert tip is not None
    assert tip[0] < 130 and tip[1] > 95  # the last speck (u ~ 123, v ~ 104), not the cuff


def test_no_arm_no_tip() -> None:
    change = np.zeros((H, W), bool)
    change[100:120, 100:120] = True  # a moved object, not touching the border
    assert arm_tip(change) is None


def test_background_is_the_opening_idle_frames() -> None:
    frames, segs = pick_place_video()
    assert np.array_equal(background_of(frames, segs), frames[0])
    # a video that opens with the hand in view: its first frame
    assert np.array_equal(background_of(frames[10:], [Seg("move", 0, 5)]), frames[10])


def test_pick_and_place_on_the_plate() -> None:
    frames, segs = pick_place_video(place_on_plate=True)
    bg = background_of(frames, segs)
    roles = assign_roles(frames, segs, find_objects(bg, CLASSES), CLASSES, bg)
    assert [(r.object, r.target) for r in roles] == [
        (None, None),
        (None, None),
        ("apple", None),
        (None, None),
        ("apple", "plate"),
    ]
    assert roles[2].object_score > 0.3 and roles[4].target_score > 0.3


def test_a_place_on_no_container_is_on_the_table() -> None:
    frames, segs = pick_place_video(place_on_plate=False)
    bg = background_of(frames, segs)
    roles = assign_roles(frames, segs, find_objects(bg, CLASSES), CLASSES, bg)
    assert (roles[4].object, roles[4].target) == ("apple", TABLE)


def test_a_pick_with_no_arm_in_view_is_unknown() -> None:
    frames, segs = pick_place_video()
    still = np.repeat(frames[:1], len(frames), axis=0)  # nothing ever moves
    roles = assign_roles(still, segs, find_objects(still[0], CLASSES), CLASSES)
    assert roles[2].object is None and roles[4].object is None


def test_only_a_bottle_is_turned() -> None:
    img = table()
    draw_apple(img, APPLE_AT)
    cv2.rectangle(img, (150, 90), (163, 140), (25, 60, 215), -1)  # a blue bottle
    frames = [img.copy() for _ in range(6)]
    for _ in range(8):  # the hand works at the apple's top, nearer it than the bottle
        f = img.copy()
        draw_arm(f, (APPLE_AT[0] - 30, APPLE_AT[1] - 12))
        frames.append(f)
    segs = [Seg("idle", 0, 6), Seg("rotate", 6, 14)]
    stack = np.stack(frames)
    roles = assign_roles(stack, segs, find_objects(img, CLASSES), CLASSES)
    assert roles[1].object == "blue-bottle"


@pytest.mark.parametrize("gain", [0.6, 1.0])
def test_the_class_survives_dimmer_light(gain: float) -> None:
    img = table()
    draw_apple(img, APPLE_AT)
    cv2.rectangle(img, (150, 90), (163, 140), (25, 60, 215), -1)
    dim = np.clip(img.astype(float) * gain, 0, 255).astype(np.uint8)
    assert sorted(o.cls for o in find_objects(dim, CLASSES)) == ["apple", "blue-bottle"]
    assert math.isfinite(find_objects(dim, CLASSES)[0].score)


BOX_RGB = (190, 150, 100)
BOX_TOP = (150, 120, 200, 150)  # u0, v0, u1, v1
BANANA_AT = (95, 135)
WRIST = (134, 100)  # where the sleeve ends while the hand is down in the box


def fill_box_video() -> tuple[np.ndarray, list[Seg]]:
    """An apple, then a banana, put into a paper box by a hand the colour of the box: each drops
    out of view inside it, and what the first leaves showing above the rim stays changed."""
    frames: list[np.ndarray] = []
    in_box: list[tuple[float, float]] = []  # what shows above the rim of what lies in the box

    def scene(apple: tuple[float, float] | None, banana: tuple[float, float] | None) -> np.ndarray:
        img = table()
        cv2.rectangle(img, BOX_TOP[:2], BOX_TOP[2:], BOX_RGB, -1)
        for top in in_box:
            cv2.circle(img, (int(top[0]), int(top[1])), 4, (200, 25, 25), -1)
        if apple is not None and apple[1] <= BOX_TOP[1] - 4 or apple is not None and apple[0] > BOX_TOP[2]:
            draw_apple(img, apple)
        if banana is not None and (banana[1] <= BOX_TOP[1] - 4 or banana[0] < BOX_TOP[0]):
            cv2.ellipse(img, (int(banana[0]), int(banana[1])), (16, 5), 0, 0, 360, (230, 215, 50), -1)
        return img

    def arm(img: np.ndarray, tip: tuple[float, float]) -> np.ndarray:
        elbow = (int(tip[0]) + 10, int(tip[1]) - 45)
        cv2.line(img, (W + 20, elbow[1] - 25), elbow, SLEEVE, 16)
        cv2.line(img, elbow, (int(tip[0]), int(tip[1])), BOX_RGB, 9)  # a hand the box's colour
        return img

    def lerp(a: tuple[float, float], b: tuple[float, float], f: float) -> tuple[float, float]:
        return (a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f)

    apple: tuple[float, float] | None = APPLE_AT
    banana: tuple[float, float] | None = BANANA_AT
    frames += [scene(apple, banana) for _ in range(8)]
    segs = [Seg("idle", 0, 8)]
    tip: tuple[float, float] = (330.0, 60.0)
    into = (175.0, 132.0)
    for name, at in (("apple", APPLE_AT), ("banana", BANANA_AT)):
        start = len(frames)
        above = (at[0], at[1] - 10)
        for k in range(8):  # the hand comes to the item
            tip = lerp(tip, above, (k + 1) / 8)
            frames.append(arm(scene(apple, banana), tip))
        segs.append(Seg("move", start, len(frames)))
        start = len(frames)
        held = at
        for k in range(6):  # closes on it and lifts it
            held = (at[0], at[1] - 3 * k)
            apple, banana = (held, banana) if name == "apple" else (apple, held)
            tip = (held[0], held[1] - 10)
            frames.append(arm(scene(apple, banana), tip))
        segs.append(Seg("pick", start, len(frames)))
        start = len(frames)
        lifted = held
        for k in range(8):  # carries it over the box
            held = lerp(lifted, (into[0], 100.0), (k + 1) / 8)
            apple, banana = (held, banana) if name == "apple" else (apple, held)
            tip = (held[0], held[1] - 10)
            frames.append(arm(scene(apple, banana), tip))
        segs.append(Seg("move", start, len(frames)))
        start = len(frames)
        for _ in range(8):  # lowers it into the box, hidden in the hand, and lets go: the hand
            # shows no different from what lies behind it, so only the sleeve stands out, its end
            # up and to the left of the box
            apple, banana = (None, banana) if name == "apple" else (apple, None)
            img = scene(apple, banana)
            cv2.line(img, (W + 20, 75), WRIST, SLEEVE, 16)
            frames.append(img)
        tip = (float(WRIST[0]), float(WRIST[1]))
        segs.append(Seg("place", start, len(frames)))
        if name == "apple":
            in_box.append((into[0] + 8, BOX_TOP[1] + 3))
            apple = None
        else:
            banana = None
        into = (162.0, 132.0)
    start = len(frames)
    for k in range(6):  # and leaves
        tip = lerp(tip, (330.0, 60.0), (k + 1) / 6)
        frames.append(arm(scene(apple, banana), tip))
    segs.append(Seg("move", start, len(frames)))
    return np.stack(frames), segs


def test_items_dropped_out_of_view_into_a_box_by_a_hand_of_its_colour_went_into_the_box() -> None:
    frames, segs = fill_box_video()
    bg = background_of(frames, segs)
    objects = find_objects(bg, CLASSES)
    assert sorted(o.cls for o in objects) == ["apple", "banana", "paper-box"]
    roles = assign_roles(frames, segs, objects, CLASSES, bg)
    acting = [
        (s.primitive, r.object, r.target) for s, r in zip(segs, roles, strict=True) if s.primitive != "move"
    ]
    assert acting[1:] == [
        ("pick", "apple", None),
        ("place", "apple", "paper-box"),
        ("pick", "banana", None),
        ("place", "banana", "paper-box"),
    ]
