"""Success predicates judge the physics state: set a state by hand, read the verdict."""

from __future__ import annotations

import math
from collections.abc import Iterator

import pybullet as p
import pytest
from cell_specs import BANANA, BOTTLE, BOX, HAND

from robot.execute import wait
from robot.objects import CAP_PITCH, ObjectSpec
from robot.success import Check, CheckError, evaluate, in_heap, snapshot
from robot.world import World, make_world


@pytest.fixture
def world() -> Iterator[World]:
    w = make_world()
    w.spawn(BOX, 0.55, 0.1, 0.5)
    w.spawn(HAND, 0.42, -0.45, 0.0)
    yield w
    w.close()


def _inside(world: World, container: str = "plastic-box") -> tuple[bool, str]:
    r = evaluate(world, Check("inside", {"object": "banana", "container": container}), snapshot(world))
    return r.ok, r.reason


def test_inside_the_box_and_resting(world: World) -> None:
    world.spawn(BANANA, 0.55, 0.1, 0.5, z=0.01)
    wait(world, 1.0)
    ok, reason = _inside(world)
    assert ok, reason
    assert "rests inside plastic-box" in reason


SPONGE = ObjectSpec("sponge", "box", (0.10, 0.06, 0.03), (0.9, 0.9, 0.2), 0.02)
TRAIN = ObjectSpec("toy-train", "box", (0.10, 0.04, 0.05), (0.8, 0.2, 0.2), 0.1)


def test_a_banana_across_both_rims_is_not_inside(world: World) -> None:
    # Across the box's width, lying on the tops of both long walls: the old check (centre over the
    # footprint, bottom within rim + 6 cm) called this inside.
    world.spawn(BANANA, 0.55, 0.1, 0.5 + math.pi / 2, z=0.0605)
    wait(world, 1.0)
    assert world.pose("banana")[0][2] > 0.055  # it stayed on the rims
    ok, reason = _inside(world)
    assert not ok, reason
    assert "above the rim" in reason


def _tower(world: World) -> None:
    """A sponge on the box's floor, a train on it, a second train on that, left to settle."""
    world.spawn(SPONGE, 0.55, 0.1, 0.5, z=0.0065)
    world.spawn(TRAIN, 0.55, 0.1, 0.5, z=0.0375)
    world.spawn(
        ObjectSpec("toy-train#2", "box", TRAIN.size, TRAIN.colour, TRAIN.mass), 0.55, 0.1, 0.5, z=0.088
    )
    wait(world, 1.0)


def test_a_tower_on_what_the_box_holds_is_not_inside(world: World) -> None:
    # A sponge on the floor, a train on it, a second train on that: only the sponge is inside.
    _tower(world)
    assert world.pose("toy-train#2")[0][2] > 0.08  # the tower stands
    start = snapshot(world)
    sponge = evaluate(world, Check("inside", {"object": "sponge", "container": "plastic-box"}), start)
    top = evaluate(world, Check("inside", {"object": "toy-train#2", "container": "plastic-box"}), start)
    assert sponge.ok, sponge.reason
    assert not top.ok and "above the rim" in top.reason


def test_a_heap_in_the_box_is_in_it_for_a_demonstration_but_not_inside(world: World) -> None:
    # What a person's demonstration shows (robot.demonstration checks its places with in_heap): the
    # top of a heap stands above the rim and is still in the box; the robot's own trials need inside.
    _tower(world)
    box, top = world.objects["plastic-box"], world.objects["toy-train#2"]
    ok, reason = in_heap(world, top, box)
    assert ok and "lies in plastic-box" in reason
    assert not evaluate(
        world, Check("inside", {"object": "toy-train#2", "container": "plastic-box"}), snapshot(world)
    ).ok


def test_beside_the_box_is_not_in_its_heap(world: World) -> None:
    world.spawn(BANANA, 0.40, -0.1, 0.0)
    wait(world, 0.3)
    ok, reason = in_heap(world, world.objects["banana"], world.objects["plastic-box"])
    assert not ok and "not in plastic-box" in reason


def test_leaning_on_the_box_from_the_table_is_not_in_its_heap(world: World) -> None:
    long_stick = ObjectSpec("banana", "box", (0.30, 0.02, 0.02), (0.9, 0.8, 0.2), 0.05)
    world.spawn(long_stick, 0.55, 0.1, 0.5, z=0.0)
    wait(world, 1.0)
    ok, reason = in_heap(world, world.objects["banana"], world.objects["plastic-box"])
    assert not ok and "touches the table" in reason


def test_an_apple_taller_than_the_box_on_its_floor_is_inside(world: World) -> None:
    apple = ObjectSpec("apple", "sphere", (0.07, 0.07, 0.07), (0.8, 0.1, 0.1), 0.15)
    world.spawn(apple, 0.55, 0.1, 0.0, z=0.007)
    wait(world, 1.0)
    r = evaluate(world, Check("inside", {"object": "apple", "container": "plastic-box"}), snapshot(world))
    assert r.ok, r.reason  # its top is above the rim, its centre below: in, as a person says


def test_something_lying_on_the_box_but_touching_the_table_is_not_inside(world: World) -> None:
    # Leaning from the table onto the rim: its centre may be over the box, the table holds it up.
    long_stick = ObjectSpec("banana", "box", (0.30, 0.02, 0.02), (0.9, 0.8, 0.2), 0.05)
    world.spawn(long_stick, 0.55, 0.1, 0.5, z=0.0)
    wait(world, 1.0)
    ok, reason = _inside(world)
    assert not ok, reason


def test_resting_on_needs_contact_and_no_table(world: World) -> None:
    world.spawn(BANANA, 0.55, 0.1, 0.5, z=0.01)
    wait(world, 1.0)
    on_box = evaluate(
        world, Check("resting-on", {"object": "banana", "support": "plastic-box"}), snapshot(world)
    )
    assert on_box.ok, on_box.reason
    p.resetBasePositionAndOrientation(
        world.objects["banana"].body, (0.40, -0.1, 0.0), (0, 0, 0, 1), physicsClientId=world.client
    )
    wait(world, 0.5)
    off = evaluate(
        world, Check("resting-on", {"object": "banana", "support": "plastic-box"}), snapshot(world)
    )
    assert not off.ok and "does not touch" in off.reason


def test_resting_on_the_persons_palm_not_beside_it() -> None:
    w = make_world()
    try:
        w.spawn(HAND, 0.42, -0.45, 0.0, receiving_hand=True)
        hand = w.objects["human-hand"]
        assert hand.surface_z is not None and hand.surface_z > 0.05
        x, y = w.pose("human-hand")[0][:2]
        w.spawn(BANANA, float(x), float(y) + 0.02, 0.3, z=hand.surface_z + 0.01)
        wait(w, 1.0)
        check = Check("resting-on", {"object": "banana", "support": "human-hand"})
        r = evaluate(w, check, snapshot(w))
        assert r.ok, r.reason
        # The old patch check read only the footprint: a banana on the table beside the palm, under
        # the fingers' reach, is not resting on the hand.
        p.resetBasePositionAndOrientation(
            w.objects["banana"].body, (0.42, -0.25, 0.0), (0, 0, 0, 1), physicsClientId=w.client
        )
        wait(w, 0.5)
        r = evaluate(w, check, snapshot(w))
        assert not r.ok and "does not touch" in r.reason
    finally:
        w.close()


def test_cap_off_needs_the_thread_to_let_go_and_the_cap_away(world: World) -> None:
    bottle = world.spawn(BOTTLE, 0.4, -0.15, 0.0, holder=True)
    check = Check("cap-off", {"object": "blue-bottle", "min_distance": 0.03})
    start = snapshot(world)
    r = evaluate(world, check, start)
    assert not r.ok and "still on its thread" in r.reason
    assert bottle.thread is not None
    p.resetJointState(
        bottle.body, bottle.cap_joint, bottle.thread.free_angle + 0.1, physicsClientId=world.client
    )
    wait(world, 0.3)
    assert bottle.cap_body is not None  # past its turns the thread let go: a free cap sits on the neck
    r = evaluate(world, check, start)
    assert not r.ok and "only" in r.reason
    p.resetBasePositionAndOrientation(
        bottle.cap_body, (0.4, 0.0, 0.02), (0, 0, 0, 1), physicsClientId=world.client
    )
    wait(world, 0.5)
    r = evaluate(world, check, start)
    assert r.ok, r.reason
    # let fall, a cap rolled against the robot's base: off, whatever arm link it lies against;
    # between the fingers it is not
    from robot.arm import link_pose

    for link, off in ((min(world.arm.finger_links), False), (1, True)):
        at = link_pose(world.arm, link)[:3, 3]
        p.resetBasePositionAndOrientation(
            bottle.cap_body, tuple(at), (0, 0, 0, 1), physicsClientId=world.client
        )
        p.performCollisionDetection(physicsClientId=world.client)
        r = evaluate(world, check, start)
        assert r.ok is off and (off or "still in the gripper" in r.reason), r.reason


def test_the_cap_rises_on_its_thread_as_it_turns(world: World) -> None:
    bottle = world.spawn(BOTTLE, 0.4, -0.15, 0.0, holder=True)
    p.resetJointState(bottle.body, bottle.cap_joint, 2 * math.pi * 0.5, physicsClientId=world.client)
    wait(world, 0.2)
    rise = p.getJointState(bottle.body, 1, physicsClientId=world.client)[0]
    assert rise == pytest.approx(0.5 * CAP_PITCH, abs=3e-4)  # half a turn, half a pitch


def test_beside_the_box_is_not_inside(world: World) -> None:
    world.spawn(BANANA, 0.40, -0.1, 0.0)
    wait(world, 0.3)
    ok, reason = _inside(world)
    assert not ok and "not inside" in reason


def test_falling_through_the_box_is_not_yet_resting(world: World) -> None:
    world.spawn(BANANA, 0.55, 0.1, 0.5, z=0.03)
    p.resetBaseVelocity(world.objects["banana"].body, (0, 0, -1.0), physicsClientId=world.client)
    ok, reason = _inside(world)
    assert not ok and "still moving" in reason


def test_inside_the_hand_zone(world: World) -> None:
    world.spawn(BANANA, 0.45, -0.43, 0.3)
    wait(world, 0.3)
    assert _inside(world, "human-hand")[0]
    p.resetBasePositionAndOrientation(
        world.objects["banana"].body, (0.42, -0.2, 0.0), (0, 0, 0, 1), physicsClientId=world.client
    )
    wait(world, 0.3)
    assert not _inside(world, "human-hand")[0]


@pytest.mark.parametrize(("dx", "ok"), [(0.10, True), (0.05, False), (-0.10, False)])
def test_pushed_away_from_the_robot(world: World, dx: float, ok: bool) -> None:
    obj = world.spawn(BANANA, 0.40, -0.1, 0.0)
    start = snapshot(world)
    away = (0.40 / math.hypot(0.40, 0.1), -0.1 / math.hypot(0.40, 0.1))
    p.resetBasePositionAndOrientation(
        obj.body, (0.40 + dx * away[0], -0.1 + dx * away[1], 0.0), (0, 0, 0, 1), physicsClientId=world.client
    )
    r = evaluate(world, Check("pushed", {"object": "banana", "min_distance": 0.08}), start)
    assert r.ok is ok, r.reason


def test_cap_turned_reads_the_cap_joint(world: World) -> None:
    bottle = world.spawn(BOTTLE, 0.4, -0.15, 0.0)
    start = snapshot(world)
    check = Check("cap-turned", {"object": "blue-bottle", "min_degrees": 180})
    assert not evaluate(world, check, start).ok
    p.resetJointState(bottle.body, bottle.cap_joint, math.radians(200), physicsClientId=world.client)
    r = evaluate(world, check, start)
    assert r.ok and "200 deg" in r.reason


def test_standing_means_upright_with_its_foot_on_the_table(world: World) -> None:
    # A bottle put back must stand: in complex-2 it came to rest perched on its holder's ring,
    # upright or leaning 26 degrees, and no check said so.
    from robot.objects import teleport

    bottle = world.spawn(BOTTLE, 0.4, -0.15, 0.0, holder=True)
    wait(world, 0.5)
    check = Check("standing", {"object": "blue-bottle"})
    r = evaluate(world, check, snapshot(world))
    assert r.ok and "in its holder" in r.reason, r.reason
    fins_on_ring = p.getQuaternionFromEuler((0.0, 0.0, math.radians(45)))  # its fins off the slots
    teleport(world.client, bottle.body, (0.4, -0.15, 0.0253), fins_on_ring)
    wait(world, 0.5)
    r = evaluate(world, check, snapshot(world))
    assert not r.ok and "mm above the table" in r.reason, r.reason
    lean = p.getQuaternionFromEuler((math.radians(20), 0.0, 0.0))
    teleport(world.client, bottle.body, (0.4, -0.15, 0.0), lean)  # the state set by hand, not settled
    r = evaluate(world, check, snapshot(world))
    assert not r.ok and "leans" in r.reason, r.reason
    loose = world.spawn(BANANA, 0.30, 0.15, 0.0)
    wait(world, 0.3)
    r = evaluate(world, Check("standing", {"object": "banana", "max_tilt": 5}), snapshot(world))
    assert r.ok and "holder" not in r.reason, r.reason
    assert loose.holder is None


def test_poured_counts_the_content_in_the_container(world: World) -> None:
    bottle = world.spawn(BOTTLE, 0.4, -0.15, 0.0, open_bottle=True, content=10)
    check = Check("poured", {"object": "blue-bottle", "container": "plastic-box"})  # the default bar, 75%
    assert not evaluate(world, check, snapshot(world)).ok  # all still in the bottle
    for i, sphere in enumerate(bottle.content[:6]):  # six land in the box
        p.resetBasePositionAndOrientation(
            sphere, (0.55 + 0.01 * (i % 3), 0.1, 0.02 + 0.012 * i), (0, 0, 0, 1), physicsClientId=world.client
        )
    wait(world, 0.5)
    r = evaluate(world, check, snapshot(world))
    assert not r.ok and "6 of 10" in r.reason  # 60%: below the default bar of 75%
    r = evaluate(world, Check("poured", {**check.params, "min_fraction": 0.5}), snapshot(world))
    assert r.ok and "6 of 10" in r.reason


@pytest.mark.parametrize(
    ("check", "words"),
    [
        (Check("levitates", {"object": "banana"}), "unknown success predicate"),
        (Check("inside", {"object": "banana"}), "'container'"),
        (Check("inside", {"object": "unicorn", "container": "plastic-box"}), "'unicorn' is not in the scene"),
    ],
)
def test_bad_checks_are_errors(world: World, check: Check, words: str) -> None:
    world.spawn(BANANA, 0.40, -0.1, 0.0)
    with pytest.raises(CheckError, match=words):
        evaluate(world, check, snapshot(world))
