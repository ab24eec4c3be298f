"""Success predicates judge the physics state: set a state by hand, read the verdict."""

from __future__ import annotations

import math
from collections.abc import Iterator

import pybullet as p
import pytest
from cell_specs import BANANA, BOTTLE, BOX, HAND

from robot.execute import wait
from robot.success import Check, CheckError, evaluate, snapshot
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


def test_poured_counts_the_content_in_the_container(world: World) -> None:
    bottle = world.spawn(BOTTLE, 0.4, -0.15, 0.0, open_bottle=True, content=10)
    check = Check("poured", {"object": "blue-bottle", "container": "plastic-box", "min_fraction": 0.5})
    assert not evaluate(world, check, snapshot(world)).ok  # all still in the bottle
    for i, sphere in enumerate(bottle.content[:6]):  # six land in the box
        p.resetBasePositionAndOrientation(
            sphere, (0.55 + 0.01 * (i % 3), 0.1, 0.02 + 0.012 * i), (0, 0, 0, 1), physicsClientId=world.client
        )
    wait(world, 0.5)
    r = evaluate(world, check, snapshot(world))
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
