"""Data-set scenes: seeded, settled, crowded; touching twins apart in the masks; things inside boxes."""

from __future__ import annotations

import math
from dataclasses import replace

import cv2
import numpy as np
import pybullet as p

from robot.objects import ObjectSpec
from robot.scene_draw import TEST, TRAIN, DrawError, Style, draw_image, settled_scene
from tests.robot.cell_specs import BANANA, BOX, HAND

APPLE = ObjectSpec("apple", "sphere", (0.07, 0.07, 0.07), (0.8, 0.1, 0.1), 0.15)
LEMON = ObjectSpec("lemon", "ellipsoid", (0.07, 0.05, 0.05), (0.98, 0.95, 0.3), 0.10)
BLOCK = ObjectSpec("red-block", "box", (0.05, 0.05, 0.05), (0.85, 0.1, 0.1), 0.08)
BASKET = ObjectSpec("basket", "open-box", (0.26, 0.18, 0.10), (0.6, 0.4, 0.2), 0.4, {"wall": 0.008})
SPECS = [BOX, BANANA, HAND, APPLE, LEMON, BLOCK, BASKET]

# Every object in a group of touching twins; nothing else.
TWINS = replace(
    TRAIN, name="twins", objects=(3, 3), touch=1.0, group=1.0, fill=0.0, distractors=(0, 0), hand=0.0
)
# A basket with things inside.
FILLED = replace(TRAIN, name="filled", objects=(3, 4), touch=0.0, group=0.0, fill=1.0, distractors=(0, 0))


def test_a_seed_gives_the_same_image_and_styles_draw_apart() -> None:
    rgb, truth, drawn = draw_image(SPECS, 11)
    again, truth2, _ = draw_image(SPECS, 11)
    assert np.array_equal(rgb, again) and np.array_equal(truth.masks, truth2.masks)
    assert [o.to_json() for o in truth.objects] == [o.to_json() for o in truth2.objects]
    other, _, _ = draw_image(SPECS, 12)
    test, _, test_drawn = draw_image(SPECS, 11, TEST)
    assert not np.array_equal(rgb, other) and not np.array_equal(rgb, test)
    assert drawn.style == "train" and test_drawn.style == "test"


def test_touching_twins_are_separate_instances() -> None:
    pairs = 0
    for seed in range(4):
        _, truth, drawn = draw_image([APPLE], seed, TWINS)
        names = [o.instance for o in truth.objects]
        assert names[:2] == ["apple", "apple#2"] and len(set(names)) == len(names)
        by_name = {o.instance: o for o in truth.objects}
        for a, b in drawn.touching:
            pairs += 1
            ma, mb = truth.masks == by_name[a].id, truth.masks == by_name[b].id
            assert not (ma & mb).any()
            # Side by side in the image: one mask grown by 2 px reaches the other.
            grown = cv2.dilate(ma.astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
            assert (grown & mb).any()
            # Touching, but their centres at least a diameter apart less a hair: no overlap.
            oa, ob = by_name[a], by_name[b]
            assert math.hypot(oa.x - ob.x, oa.y - ob.y) > 0.07 - 0.003
    assert pairs >= 4


def test_settled_scenes_do_not_interpenetrate() -> None:
    for seed in range(3):
        world, drawn = settled_scene(SPECS, seed, TEST)
        try:
            bodies = [o.body for o in world.objects.values() if o.spec.shape != "zone"]
            for i, a in enumerate(bodies):
                for b in bodies[i + 1 :]:
                    for point in p.getClosestPoints(a, b, 0.0, physicsClientId=world.client):
                        assert point[8] > -0.002, (seed, a, b, point[8])
        finally:
            world.close()


def test_a_thing_put_into_the_basket_rests_on_its_floor_within_its_walls() -> None:
    inside = 0
    for seed in range(8):
        _, truth, drawn = draw_image([BASKET, APPLE, LEMON, BLOCK], seed, FILLED)
        by_name = {o.instance: o for o in truth.objects}
        for pl in drawn.placed:
            if pl.inside is None or pl.name not in by_name:
                continue
            inside += 1
            box, thing = by_name[pl.inside], by_name[pl.name]
            c, s = math.cos(box.theta), math.sin(box.theta)
            dx, dy = thing.x - box.x, thing.y - box.y
            lx, ly = c * dx + s * dy, -s * dx + c * dy  # in the basket's frame
            wall = 0.008
            assert abs(lx) < 0.13 - wall and abs(ly) < 0.09 - wall
            assert abs(thing.z - (box.z + wall)) < 0.004
    assert inside >= 2


def test_distractors_are_background_and_looks_vary() -> None:
    lights, tables, cameras = set(), set(), set()
    style = replace(TRAIN, distractors=(2, 2))
    for seed in range(6):
        _, truth, drawn = draw_image(SPECS, seed, style)
        assert len(drawn.unlabelled) == 2
        assert not any(o.cls.startswith("distractor") for o in truth.objects)
        assert set(drawn.unlabelled).isdisjoint(o.instance for o in truth.objects)
        lights.add(drawn.lighting)
        tables.add(drawn.table_colour)
        cameras.add(drawn.camera.eye)
        eye = np.array(drawn.camera.eye)
        assert np.abs(eye - (0.5, 0.0, 1.0)).max() <= 0.002  # jitter of a few mm at most
        assert truth.camera_params()["eye"] == [round(v, 6) for v in drawn.camera.eye]
    assert len(lights) >= 2 and len(tables) >= 2 and len(cameras) >= 2


def test_no_specs_is_an_error() -> None:
    import pytest

    with pytest.raises(ValueError):
        draw_image([], 0)
    assert issubclass(DrawError, RuntimeError)
    assert isinstance(TEST, Style)
