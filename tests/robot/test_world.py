"""The cell: the arm model against the UR5's kinematics, the gripper, objects, camera, scenes."""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pybullet as p
import pytest
from cell_specs import BANANA, BOTTLE, BOX, HAND

from robot.arm import GRIPPER_STROKE, HOME_Q, get_arm_config, gripper_opening, link_pose, set_arm_config
from robot.execute import actuate_gripper, wait
from robot.kinematics import fk
from robot.objects import ObjectSpec, cap_angle, spawn_object
from robot.scenes import WORK_AREA, ObjectPose, PlacementError, random_scene, reachable
from robot.world import CAMERA_HEIGHT, IMAGE_SIZE, TOP_CAMERA, World, make_world

SHAPES = [
    BOX,
    BANANA,
    BOTTLE,
    ObjectSpec("apple", "sphere", (0.07, 0.07, 0.07), (0.8, 0.1, 0.1), 0.15),
    ObjectSpec("croissant", "ellipsoid", (0.12, 0.06, 0.04), (0.85, 0.6, 0.25), 0.06),
    ObjectSpec("cake", "cylinder", (0.06, 0.06, 0.05), (0.9, 0.8, 0.7), 0.1),
    ObjectSpec("toy-train", "box", (0.10, 0.04, 0.05), (0.2, 0.6, 0.2), 0.1),
    ObjectSpec("plate", "plate", (0.20, 0.20, 0.02), (0.95, 0.95, 0.95), 0.3),
    ObjectSpec("bowl", "bowl", (0.16, 0.16, 0.06), (0.9, 0.9, 0.8), 0.2, {"wall": 0.006}),
]


@pytest.fixture
def world() -> Iterator[World]:
    w = make_world()
    yield w
    w.close()


def test_flange_matches_the_ur5_dh_kinematics(world: World) -> None:
    rng = np.random.default_rng(0)
    for _ in range(10):
        q = rng.uniform(-math.pi, math.pi, 6)
        set_arm_config(world.arm, q)
        np.testing.assert_allclose(get_arm_config(world.arm), q, atol=1e-9)
        np.testing.assert_allclose(link_pose(world.arm, world.arm.flange_link), fk(q), atol=1e-5)
        tcp = link_pose(world.arm, world.arm.tcp_link)
        np.testing.assert_allclose(tcp, fk(q) @ world.arm.tcp_offset, atol=1e-5)


def test_home_points_the_tool_down_over_the_work_area_without_self_contact(world: World) -> None:
    set_arm_config(world.arm, HOME_Q)
    tcp = link_pose(world.arm, world.arm.tcp_link)
    assert WORK_AREA[0][0] < tcp[0, 3] < WORK_AREA[0][1]
    assert tcp[2, 2] < -0.99  # tool z points down
    p.performCollisionDetection(physicsClientId=world.client)
    assert p.getContactPoints(world.arm.body, world.arm.body, physicsClientId=world.client) == ()


def test_gripper_strokes_from_closed_to_110_mm(world: World) -> None:
    assert gripper_opening(world.arm) == pytest.approx(GRIPPER_STROKE, abs=1e-6)
    assert actuate_gripper(world, 0.0) == pytest.approx(0.0, abs=2e-3)
    assert actuate_gripper(world, 0.2) == pytest.approx(GRIPPER_STROKE, abs=2e-3)  # clipped to the stroke


@pytest.mark.parametrize("spec", SHAPES, ids=[s.name for s in SHAPES])
def test_objects_rest_on_the_table_with_their_size(world: World, spec: ObjectSpec) -> None:
    obj = world.spawn(spec, 0.5, 0.1, 0.4)
    wait(world, 0.5)
    pos, yaw = world.pose(spec.name)
    assert abs(pos[2]) < 0.005, "the object's bottom stays on the table top"
    assert math.hypot(pos[0] - 0.5, pos[1] - 0.1) < 0.01
    boxes = [
        p.getAABB(obj.body, link, physicsClientId=world.client)
        for link in range(-1, p.getNumJoints(obj.body, physicsClientId=world.client))
    ]
    lo = np.min([b[0] for b in boxes], axis=0)
    hi = np.max([b[1] for b in boxes], axis=0)
    assert hi[2] - lo[2] == pytest.approx(spec.size[2], abs=0.006)
    assert max(hi[0] - lo[0], hi[1] - lo[1]) <= math.hypot(spec.size[0], spec.size[1]) + 0.01


def test_pybullet_shape_limit_is_guarded(world: World) -> None:
    many = ObjectSpec("bowl", "bowl", (0.16, 0.16, 0.06), (1, 1, 1), 0.2)
    spawn_object(world.client, many, 0.5, 0.0, 0.0)  # 15 shapes: fine
    from robot.objects import _box, collision_array

    with pytest.raises(ValueError, match="only 16"):
        collision_array(world.client, [_box(0, 0, i * 0.01, 0.01, 0.01, 0.01) for i in range(17)])


def test_zones_are_seen_but_not_collided_with(world: World) -> None:
    zone = world.spawn(HAND, 0.42, -0.45, 0.0)
    apple = world.spawn(SHAPES[3], 0.42, -0.45, 0.0, z=0.05)
    wait(world, 0.5)
    assert p.getBasePositionAndOrientation(apple.body, physicsClientId=world.client)[0][2] < 0.04
    assert world.obstacles() == [world.table, apple.body]
    assert zone.body not in world.obstacles()


def test_bottle_cap_turns_on_its_joint_against_thread_friction(world: World) -> None:
    bottle = world.spawn(BOTTLE, 0.5, 0.0, 0.0)
    assert bottle.cap_joint is not None
    # Less torque than the thread's friction: the cap stays; more: it turns.
    for torque, turns in ((0.005, False), (0.05, True)):
        p.setJointMotorControl2(
            bottle.body,
            bottle.cap_joint,
            p.VELOCITY_CONTROL,
            targetVelocity=0.0,
            force=0.02,
            physicsClientId=world.client,
        )
        start = cap_angle(world.client, bottle)
        for _ in range(120):
            p.applyExternalTorque(
                bottle.body, bottle.cap_joint, (0, 0, torque), p.WORLD_FRAME, physicsClientId=world.client
            )
            world.step()
        assert (cap_angle(world.client, bottle) - start > 0.3) is turns


def _turn_over(world: World, open_bottle: bool, unscrew: bool = False) -> int:
    """Spawn a bottle with content in the air (`unscrew`: capped, its thread then turned past its
    turns), turn it upside down slowly; how many spheres fell out?"""
    bottle = world.spawn(BOTTLE, 0.5, 0.0, 0.0, open_bottle=open_bottle, content=10, z=0.3)
    # A test rig (never used by the robot): a constraint carries the bottle through the air.
    rig = p.createConstraint(
        bottle.body,
        -1,
        -1,
        -1,
        p.JOINT_FIXED,
        (0, 0, 0),
        (0, 0, 0.1),
        (0.5, 0.0, 0.4),
        physicsClientId=world.client,
    )
    p.changeConstraint(rig, (0.5, 0.0, 0.4), maxForce=500, physicsClientId=world.client)
    wait(world, 0.5)
    if unscrew:
        assert bottle.thread is not None
        p.resetJointState(
            bottle.body, bottle.cap_joint, bottle.thread.free_angle + 0.1, physicsClientId=world.client
        )
        wait(world, 0.5)
        assert bottle.cap_body is not None
    heights = [p.getBasePositionAndOrientation(b, physicsClientId=world.client)[0][2] for b in bottle.content]
    assert 0.29 < min(heights) and max(heights) < 0.35  # lying on the bottom, inside
    for k in range(1, 361):  # turn it over in 1.5 s about its middle
        quat = p.getQuaternionFromEuler((math.pi * 0.95 * k / 360, 0.0, 0.0))
        p.changeConstraint(rig, (0.5, 0.0, 0.4), quat, maxForce=500, physicsClientId=world.client)
        world.step()
    wait(world, 1.5)
    return sum(
        p.getBasePositionAndOrientation(b, physicsClientId=world.client)[0][2] < 0.1 for b in bottle.content
    )


@pytest.mark.parametrize(("off", "turn"), [(0.0, 0.0), (0.002, 0.0), (0.0015, 3.0), (0.003, 1.0)])
def test_a_bottle_let_go_a_little_off_its_holder_drops_in(world: World, off: float, turn: float) -> None:
    # The fixture has play, as one in a real cell would: the ring held a bottle with under a
    # millimetre to spare and the slots a fin within 1.5 degrees, so a bottle put back after a pour
    # sat on the ring (complex-2, 6 of 10 seeds). Let go 2 mm above the ring, off by millimetres and
    # degrees, it drops in and stands.
    from robot.objects import HOLDER_HEIGHT, teleport

    bottle = world.spawn(BOTTLE, 0.45, 0.1, 0.3, holder=True)
    world.settle(0.3)
    quat = p.getQuaternionFromEuler((0.0, 0.0, 0.3 + math.radians(turn)))
    teleport(world.client, bottle.body, (0.45 + off * 0.6, 0.1 + off * 0.8, HOLDER_HEIGHT + 0.002), quat)
    world.step(240)
    pos, now = p.getBasePositionAndOrientation(bottle.body, physicsClientId=world.client)
    assert pos[2] < 0.001  # down in the ring, on the table
    assert p.getMatrixFromQuaternion(now)[8] > math.cos(math.radians(1.0))  # upright


@pytest.mark.parametrize("n", [8, 12, 16])
def test_a_rings_boxes_meet_at_their_outer_corners(n: int) -> None:
    # The arc's length for a width left a notch between neighbouring boxes' corners (0.76 mm on a
    # bottle's neck of 8): the outer surface is a closed polygon, as a turned part's would be round.
    from robot.objects import _ring

    def outer_corners(part: tuple) -> list[np.ndarray]:  # type: ignore[type-arg]
        _, kw, (cx, cy, _), quat = part
        hx, hy, _ = kw["halfExtents"]
        R = np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)[:2, :2]
        return [np.array([cx, cy]) + R @ np.array([hx, s * hy]) for s in (-1.0, 1.0)]

    parts = _ring(0.026, 0.030, 0.0, 0.1, n)
    for k in range(n):
        ahead = outer_corners(parts[k])[1]
        behind = outer_corners(parts[(k + 1) % n])[0]
        turn = math.atan2(ahead[1], ahead[0]) - math.atan2(behind[1], behind[0])
        assert (turn + math.pi) % (2 * math.pi) - math.pi >= 0.0  # overlapping, no notch between
        assert np.linalg.norm(ahead - behind) < 3e-5  # by a hair: no step either


def test_content_pours_out_of_an_open_bottle_turned_over(world: World) -> None:
    assert _turn_over(world, open_bottle=True) >= 8


def test_a_capped_bottle_keeps_its_content(world: World) -> None:
    assert _turn_over(world, open_bottle=False) == 0


def test_content_behind_a_cap_pours_once_the_cap_is_off(world: World) -> None:
    assert _turn_over(world, open_bottle=False, unscrew=True) >= 8


def _weight_on_the_table(world: World, body: int) -> float:
    """The normal force (N) a body's links press on the table with, averaged over a quarter second."""
    total = 0.0
    for _ in range(60):
        world.step()
        total += sum(
            c[9] for c in p.getContactPoints(bodyA=body, bodyB=world.table, physicsClientId=world.client)
        )
    return total / 60


def test_a_capped_bottles_content_weighs_in_it_before_and_after_the_cap(world: World) -> None:
    # The pieces press on its floor, through it on the table, and still lie there once the cap is free.
    from robot.objects import CONTENT_MASS

    bottle = world.spawn(BOTTLE, 0.45, 0.1, 0.0, content=12)
    links = range(-1, p.getNumJoints(bottle.body, physicsClientId=world.client))
    own = sum(p.getDynamicsInfo(bottle.body, k, physicsClientId=world.client)[0] for k in links)
    weight = (own + 12 * CONTENT_MASS) * 9.81
    world.step(120)
    assert _weight_on_the_table(world, bottle.body) == pytest.approx(weight, rel=0.03)
    (bx, by, _), _ = p.getBasePositionAndOrientation(bottle.body, physicsClientId=world.client)
    for piece in bottle.content:
        (x, y, z), _ = p.getBasePositionAndOrientation(piece, physicsClientId=world.client)
        assert math.hypot(x - bx, y - by) < 0.5 * BOTTLE.size[0] and 0.0 < z < 0.1  # in the bottle
    assert bottle.thread is not None
    free = bottle.thread.free_angle + 0.1
    p.resetJointState(bottle.body, bottle.cap_joint, free, physicsClientId=world.client)
    world.step(240)
    assert bottle.cap_body is not None
    for piece in bottle.content:
        assert p.getDynamicsInfo(piece, -1, physicsClientId=world.client)[0] == pytest.approx(CONTENT_MASS)
        (x, y, z), _ = p.getBasePositionAndOrientation(piece, physicsClientId=world.client)
        assert math.hypot(x - bx, y - by) < 0.5 * BOTTLE.size[0] and 0.0 < z < 0.06  # settled on its floor
    # the pieces now lie on its floor, and the freed cap on its neck (its hidden link keeps its mass)
    cap = p.getDynamicsInfo(bottle.cap_body, -1, physicsClientId=world.client)[0]
    assert _weight_on_the_table(world, bottle.body) == pytest.approx(weight + cap * 9.81, rel=0.03)


def test_top_camera_sees_a_600_px_image_from_a_metre_up(world: World) -> None:
    world.spawn(BOX, 0.5, 0.0, 0.0)
    assert TOP_CAMERA.eye[2] == CAMERA_HEIGHT == 1.0
    image = world.render()
    assert image.shape == (IMAGE_SIZE, IMAGE_SIZE, 3) and image.dtype == np.uint8
    assert image.std() > 10  # not a blank frame


def test_camera_projection_matches_the_rendered_image(world: World) -> None:
    red = ObjectSpec("red-block", "box", (0.05, 0.05, 0.05), (1.0, 0.0, 0.0), 0.1)
    world.spawn(red, 0.62, 0.18, 0.0)
    from robot.arm import CAMERA_CLEAR_Q

    set_arm_config(world.arm, CAMERA_CLEAR_Q)  # out of the camera's way
    image = world.render(TOP_CAMERA).astype(int)
    mask = (image[:, :, 0] > 150) & (image[:, :, 1] < 60) & (image[:, :, 2] < 60)
    vs, us = np.nonzero(mask)
    u, v = TOP_CAMERA.project((0.62, 0.18, 0.05))
    assert abs(us.mean() - u) < 3 and abs(vs.mean() - v) < 3
    # The whole hand zone is in view.
    for corner in ((0.32, -0.525), (0.52, -0.525)):
        cu, cv = TOP_CAMERA.project((*corner, 0.0))
        assert 0 <= cu < IMAGE_SIZE and 0 <= cv < IMAGE_SIZE


def test_scenes_are_seeded_apart_inside_the_area_and_reachable() -> None:
    specs = [BOX, BANANA, HAND]
    first = random_scene(specs, 3)
    assert first == random_scene(specs, 3)
    assert first != random_scene(specs, 4)
    for seed in range(20):
        scene = random_scene(specs, seed, sweeps={"banana": 0.13})
        box, banana, hand = (scene.get(n) for n in ("plastic-box", "banana", "human-hand"))
        assert (hand.x, hand.y) == (0.42, -0.45)
        for pose, spec in ((box, BOX), (banana, BANANA)):
            assert (
                WORK_AREA[0][0] <= pose.x <= WORK_AREA[0][1] and WORK_AREA[1][0] <= pose.y <= WORK_AREA[1][1]
            )
            assert reachable(spec, pose)
        assert math.hypot(box.x - banana.x, box.y - banana.y) > BOX.footprint_radius + BANANA.footprint_radius


def test_a_crowded_workspace_fails_with_a_cause() -> None:
    big = [ObjectSpec(f"tray{i}", "open-box", (0.28, 0.20, 0.03), (1, 1, 1), 0.2) for i in range(8)]
    with pytest.raises(PlacementError, match="no free, reachable layout"):
        random_scene(big, 0)


def test_out_of_reach_is_not_reachable() -> None:
    assert not reachable(BANANA, ObjectPose("banana", 1.2, 0.0, 0.0))
    assert reachable(BANANA, ObjectPose("banana", 0.5, 0.0, 0.0))


def test_objects_at_rest_sleep_and_a_teleport_wakes_them(world: World) -> None:
    # Asleep, a box on the table costs the solver nothing; but a sleeping body moved by a plain
    # reset stays where it is put, in mid-air too: `teleport` (and `World.wake`) wake it.
    from robot.objects import teleport

    world.spawn(BOX, 0.5, 0.1, 0.0)
    world.spawn(BANANA, 0.4, -0.15, 0.0)
    world.step(int(3.0 / world.dt))  # past bullet's two seconds at rest
    box, banana = world.objects["plastic-box"].body, world.objects["banana"].body
    quat = (0.0, 0.0, 0.0, 1.0)
    p.resetBasePositionAndOrientation(box, (0.5, 0.1, 0.15), quat, physicsClientId=world.client)
    teleport(world.client, banana, (0.4, -0.15, 0.15), quat)
    world.step(int(0.5 / world.dt))
    assert world.pose("plastic-box")[0][2] > 0.14  # asleep: it did not fall
    assert world.pose("banana")[0][2] < 0.03  # woken: it fell onto the table
    world.wake()
    world.step(int(0.5 / world.dt))
    assert world.pose("plastic-box")[0][2] < 0.01
