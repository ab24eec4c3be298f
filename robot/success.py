"""Success predicates, read from the physics state only (poses, joint angles, contacts, velocities).

- inside(object, container): the object's centre lies in the container's footprint (its inner
  footprint for a box, the zone's patch for the person's hand), low enough to be in it, at rest.
- pushed(object, min_distance): it moved at least that far along "away from the robot" (the
  direction from the arm's base through where the object started), or towards `target` if named.
- poured(object, container, min_fraction): at least that share of the bottle's content lies inside
  the container.
- cap-turned(object, min_degrees): the cap's joint turned at least that much (unscrewing way).
The start of a trial is kept in a `Snapshot` so that "moved" and "turned" are measured against it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pybullet as p

from robot.errors import RobotInputError
from robot.objects import SimObject, cap_angle
from robot.predicates import SIGNATURES
from robot.scenes import push_direction
from robot.world import World

REST_SPEED = 0.05  # m/s: slower than this counts as resting
FLOOR_TOLERANCE = 0.001  # m: how far an object's bottom must clear its container's bottom


@dataclass(frozen=True)
class Check:
    """A predicate by name with its parameters: Check("inside", {"object": "banana", "container": "box"})."""

    predicate: str
    params: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class CheckResult:
    check: Check
    ok: bool
    reason: str  # what was measured, in words


@dataclass(frozen=True)
class Snapshot:
    """Object poses and cap angles at the start of a trial."""

    positions: dict[str, np.ndarray]
    caps: dict[str, float]


class CheckError(RobotInputError, ValueError):
    """A check names an unknown predicate, a missing parameter or an object not in the scene."""


def snapshot(world: World) -> Snapshot:
    positions = {n: world.pose(n)[0] for n in world.objects}
    caps = {n: cap_angle(world.client, o) for n, o in world.objects.items() if o.cap_joint is not None}
    return Snapshot(positions, caps)


def evaluate(world: World, check: Check, start: Snapshot) -> CheckResult:
    fn = PREDICATES.get(check.predicate)
    if fn is None:
        raise CheckError(
            f"unknown success predicate {check.predicate!r}; use one of: {', '.join(PREDICATES)}"
        )
    ok, reason = fn(world, check.params, start)
    return CheckResult(check, ok, reason)


def _obj(world: World, params: Mapping[str, Any], key: str) -> SimObject:
    if key not in params:
        raise CheckError(f"the check needs a {key!r} parameter")
    name = str(params[key])
    if name not in world.objects:
        raise CheckError(f"{name!r} is not in the scene (have: {', '.join(sorted(world.objects))})")
    return world.objects[name]


def _in_footprint(world: World, point: np.ndarray, container: SimObject) -> tuple[bool, str]:
    """Is a world point within the container's inner footprint and below its rim (+ a little)?"""
    pos, yaw = world.pose(container.name)
    d = point[:2] - pos[:2]
    c, s = math.cos(yaw), math.sin(yaw)
    local = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])
    spec = container.spec
    wall = float(spec.extra.get("wall", 0.0)) if spec.shape != "zone" else 0.0
    if spec.shape == "bowl":
        inside = float(np.linalg.norm(local)) <= 0.5 * min(spec.size[:2]) - wall
    else:
        inside = abs(local[0]) <= spec.size[0] / 2 - wall and abs(local[1]) <= spec.size[1] / 2 - wall
    rim = spec.height if spec.shape != "zone" else 0.0
    low = point[2] - pos[2] <= rim + 0.06
    where = f"({local[0]:+.3f}, {local[1]:+.3f}) m from its centre"
    return inside and low, where


def _speed(world: World, body: int) -> float:
    lin, _ = p.getBaseVelocity(body, physicsClientId=world.client)
    return float(np.linalg.norm(lin))


def _sits_above_floor(world: World, obj: SimObject, container: SimObject) -> bool:
    """An object in a container starts above the container's bottom; without this test a box
    standing round a banana would count as "inside the banana" (their centres coincide)."""
    if container.spec.shape == "zone":  # a patch marked on the table: the table is its floor
        return True
    obj_low = p.getAABB(obj.body, -1, physicsClientId=world.client)[0][2]
    box_low = p.getAABB(container.body, -1, physicsClientId=world.client)[0][2]
    return obj_low >= box_low + FLOOR_TOLERANCE


def inside(world: World, params: Mapping[str, Any], start: Snapshot) -> tuple[bool, str]:
    obj, box = _obj(world, params, "object"), _obj(world, params, "container")
    pos, _ = world.pose(obj.name)
    ok, where = _in_footprint(world, pos, box)
    if ok and not _sits_above_floor(world, obj, box):
        return False, f"{obj.name} is not inside {box.name}: it reaches below {box.name}'s floor"
    resting = _speed(world, obj.body) < REST_SPEED
    if ok and resting:
        return True, f"{obj.name} rests inside {box.name}, {where}"
    if ok:
        return False, f"{obj.name} is over {box.name} but still moving"
    return False, f"{obj.name} is not inside {box.name}: {where}"


def pushed(world: World, params: Mapping[str, Any], start: Snapshot) -> tuple[bool, str]:
    obj = _obj(world, params, "object")
    need = float(params.get("min_distance", SIGNATURES["pushed"].numbers["min_distance"].default))
    p0 = start.positions[obj.name]
    if params.get("target") not in (None, "table"):
        goal = start.positions[_obj(world, params, "target").name]
        d = (goal[:2] - p0[:2]) / max(float(np.linalg.norm(goal[:2] - p0[:2])), 1e-9)
    else:
        d = push_direction(float(p0[0]), float(p0[1]))
    now, _ = world.pose(obj.name)
    moved = float((now[:2] - p0[:2]) @ d)
    on_table = now[2] > -0.02
    if moved >= need and on_table:
        return True, f"{obj.name} moved {moved:.3f} m away (needed {need:.3f} m)"
    if not on_table:
        return False, f"{obj.name} fell off the table"
    return False, f"{obj.name} moved only {moved:.3f} m away (needed {need:.3f} m)"


def poured(world: World, params: Mapping[str, Any], start: Snapshot) -> tuple[bool, str]:
    bottle, box = _obj(world, params, "object"), _obj(world, params, "container")
    need = float(params.get("min_fraction", SIGNATURES["poured"].numbers["min_fraction"].default))
    if not bottle.content:
        return False, f"{bottle.name} holds no content"
    landed = 0
    for sphere in bottle.content:
        pos = np.array(p.getBasePositionAndOrientation(sphere, physicsClientId=world.client)[0])
        landed += int(_in_footprint(world, pos, box)[0])
    share = landed / len(bottle.content)
    verdict = share >= need
    return (
        verdict,
        f"{landed} of {len(bottle.content)} content pieces in {box.name} ({share:.0%}, needed {need:.0%})",
    )


def cap_turned(world: World, params: Mapping[str, Any], start: Snapshot) -> tuple[bool, str]:
    bottle = _obj(world, params, "object")
    need = float(params.get("min_degrees", SIGNATURES["cap-turned"].numbers["min_degrees"].default))
    if bottle.cap_joint is None:
        return False, f"{bottle.name} has no cap"
    turned = math.degrees(cap_angle(world.client, bottle) - start.caps.get(bottle.name, 0.0))
    if turned >= need:
        return True, f"the cap of {bottle.name} turned {turned:.0f} deg (needed {need:.0f})"
    return False, f"the cap of {bottle.name} turned only {turned:.0f} deg (needed {need:.0f})"


PREDICATES: dict[str, Callable[[World, Mapping[str, Any], Snapshot], tuple[bool, str]]] = {
    "inside": inside,
    "pushed": pushed,
    "poured": poured,
    "cap-turned": cap_turned,
}
