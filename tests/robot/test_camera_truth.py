"""The camera's truth from the segmentation buffer: masks where the objects are, poses from physics."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import replace

import numpy as np
import pybullet as p
import pytest

from robot.camera_truth import (
    Lighting,
    footprint_pose,
    jitter_camera,
    park_arm,
    render,
    render_truth,
    wrap_half_turn,
)
from robot.objects import ObjectSpec
from robot.world import TOP_CAMERA, World, make_world
from tests.robot.cell_specs import BOTTLE, BOX, HAND

SPOON = ObjectSpec("spoon", "box", (0.15, 0.03, 0.015), (0.75, 0.75, 0.78), 0.04)
SPONGE = ObjectSpec("sponge", "box", (0.10, 0.06, 0.03), (0.95, 0.9, 0.2), 0.02)
APPLE = ObjectSpec("apple", "sphere", (0.07, 0.07, 0.07), (0.8, 0.1, 0.1), 0.15)


@pytest.fixture
def world() -> Iterator[World]:
    w = make_world()
    park_arm(w)
    yield w
    w.close()


def _work_area_box() -> tuple[int, int, int, int]:
    """The pixel rectangle of the table region x 0.25..0.75, y -0.55..0.35 (clipped to the image)."""
    us, vs = zip(*(TOP_CAMERA.project((x, y, 0.0)) for x in (0.25, 0.75) for y in (-0.55, 0.35)), strict=True)
    w, h = TOP_CAMERA.width, TOP_CAMERA.height
    return max(0, int(min(us))), max(0, int(min(vs))), min(w, int(max(us)) + 1), min(h, int(max(vs)) + 1)


def test_the_parked_arm_leaves_the_work_area_to_the_camera(world: World) -> None:
    _, bodies = render(world)
    u0, v0, u1, v1 = _work_area_box()
    arm = bodies == world.arm.body
    assert not arm[v0:v1, u0:u1].any()
    assert arm.any()  # its base still shows at the image's edge, as on the real cell


def test_a_flat_objects_mask_centre_is_the_projection_of_its_top_centre(world: World) -> None:
    places = [(SPOON, 0.62, 0.18, 0.4), (SPONGE, 0.33, -0.25, -1.1)]
    for spec, x, y, theta in places:
        world.spawn(spec, x, y, theta)
    world.settle(0.2)
    _, truth = render_truth(world)
    assert [o.instance for o in truth.objects] == ["spoon", "sponge"]
    for (spec, x, y, theta), o in zip(places, truth.objects, strict=True):
        u, v = TOP_CAMERA.project((x, y, spec.height))
        # A few pixels at most: off the optical axis the camera also sees a little of the sides.
        assert math.hypot(o.pixel[0] - u, o.pixel[1] - v) < 3.0
        assert abs(o.x - x) < 1e-3 and abs(o.y - y) < 1e-3 and abs(o.z) < 2e-3
        assert abs(o.theta - theta) < 1e-3 and o.height == spec.height
        ids = truth.masks == o.id
        assert o.pixels == int(ids.sum()) > 200
        vs, us = np.nonzero(ids)
        assert o.bbox == (us.min(), vs.min(), us.max() + 1, vs.max() + 1)


def test_table_arm_markers_and_unlabelled_things_are_background(world: World) -> None:
    world.spawn(BOX, 0.5, 0.0, 0.3)
    world.spawn(SPOON, 0.4, 0.2, 0.0)
    world.spawn(HAND, 0.42, -0.45, 0.0)
    _, bodies = render(world)
    _, truth = render_truth(world, unlabelled={"spoon"})
    assert [o.cls for o in truth.objects] == ["plastic-box", "human-hand"]
    box = world.objects["plastic-box"].body
    assert np.array_equal(truth.masks == 1, bodies == box)
    background = ~np.isin(bodies, [box, world.objects["human-hand"].body])
    assert (truth.masks[background] == 0).all()
    assert truth.masks.dtype == np.uint16


def test_a_bottles_cap_and_content_belong_to_the_bottle(world: World) -> None:
    world.spawn(BOTTLE, 0.5, 0.0, 0.0)  # closed: the cap is its own link
    world.spawn(replace(BOTTLE, name="blue-bottle#2"), 0.5, 0.2, 0.0, open_bottle=True, content=6)
    world.settle(0.3)
    _, bodies = render(world)
    _, truth = render_truth(world)
    closed, opened = truth.objects
    assert (closed.instance, opened.instance) == ("blue-bottle", "blue-bottle#2")
    u, v = TOP_CAMERA.project((0.5, 0.0, BOTTLE.height))
    assert truth.masks[round(v), round(u)] == closed.id  # the white cap is the bottle
    # A spilled content sphere on the table is still the bottle's (the body hides the rest).
    spilled = world.objects["blue-bottle#2"].content[0]
    p.resetBasePositionAndOrientation(spilled, (0.58, 0.2, 0.007), (0, 0, 0, 1), physicsClientId=world.client)
    _, bodies = render(world)
    _, truth = render_truth(world)
    seen = bodies == spilled
    assert seen.sum() > 10
    assert (truth.masks[seen] == truth.objects[1].id).all()


def test_lighting_changes_the_image_not_the_truth(world: World) -> None:
    world.spawn(SPONGE, 0.5, 0.1, 0.2)
    plain, a = render_truth(world)
    dim = Lighting(direction=(0.3, -0.5, 0.8), colour=(1.0, 0.9, 0.8), shadow=True, ambient=0.4, diffuse=0.3)
    lit, b = render_truth(world, lighting=dim)
    assert np.abs(plain.astype(int) - lit.astype(int)).mean() > 3
    assert np.array_equal(a.masks, b.masks)


def test_a_jittered_camera_is_recorded_and_its_masks_follow_it(world: World) -> None:
    world.spawn(SPOON, 0.55, -0.1, 0.7)
    cam = jitter_camera(TOP_CAMERA, np.random.default_rng(4), shift=0.003, roll_deg=0.3)
    assert 0 < np.linalg.norm(np.subtract(cam.eye, TOP_CAMERA.eye)) <= 0.003 * math.sqrt(3)
    _, truth = render_truth(world, cam)
    params = truth.camera_params()
    assert params["eye"] == [round(v, 6) for v in cam.eye] and params["fov"] == TOP_CAMERA.fov
    (o,) = truth.objects
    u, v = cam.project((o.x, o.y, o.z + o.height))
    assert math.hypot(o.pixel[0] - u, o.pixel[1] - v) < 2.0


def test_a_rolled_sphere_keeps_its_footprint_centre(world: World) -> None:
    obj = world.spawn(APPLE, 0.5, 0.1, 0.0)
    centre = (0.5, 0.1, 0.035)
    quat = p.getQuaternionFromEuler((1.0, 0.4, 2.0))
    # Put the body so that its geometric centre stays where it was, turned about it.
    offset, _ = p.multiplyTransforms((0, 0, 0), quat, (0, 0, -0.035), (0, 0, 0, 1))
    base = tuple(c + o for c, o in zip(centre, offset, strict=True))
    p.resetBasePositionAndOrientation(obj.body, base, quat, physicsClientId=world.client)
    x, y, z, _ = footprint_pose(world.client, obj)
    assert (x, y, z) == pytest.approx((0.5, 0.1, 0.0), abs=1e-6)


@pytest.mark.parametrize(
    ("angle", "wrapped"),
    [
        (0.3, 0.3),
        (math.pi / 2, math.pi / 2),
        (-math.pi / 2, math.pi / 2),
        (math.pi, 0.0),
        (3.0, 3.0 - math.pi),
        (-2.0, math.pi - 2.0),
    ],
)
def test_long_axis_angles_wrap_to_a_half_turn(angle: float, wrapped: float) -> None:
    assert wrap_half_turn(angle) == pytest.approx(wrapped)


def test_the_default_light_is_what_the_world_renders(world: World) -> None:
    world.spawn(SPONGE, 0.45, -0.1, 0.5)
    rgb, _ = render(world)
    assert np.array_equal(rgb, world.render(TOP_CAMERA))  # `mimic sim render` shows the cell as trials do
