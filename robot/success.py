"""Success predicates, read from the physics state only (poses, joint angles, contacts, velocities).

- inside(object, container): in it as a person means it: the object's centre over the container's
  inner floor (within the walls) and below its rim, nothing of it below the floor, at rest, and
  held up by the container's floor (contacts below the rim, not on the rim's top) or by something
  that is itself inside; never touching the table or the arm. A banana lying across both rims, or
  a tower balanced on a pile, is not inside. A plate has no rim worth the name: on it is enough.
  A painted zone (no body to rest on) keeps the old footprint reading.
- resting-on(object, support): it touches the support, touches neither the table nor the arm, and
  is at rest (an object handed to the person lies on the palm).
- pushed(object, min_distance): it moved at least that far along "away from the robot" (the
  direction from the arm's base through where the object started), or towards `target` if named.
- poured(object, container, min_fraction): at least that share of the bottle's content lies
  inside the container (over its inner floor, below its rim).
- cap-turned(object, min_degrees): the cap's joint turned at least that much (unscrewing way).
- cap-off(object, min_distance): the thread let the cap go and the cap lies at rest at least that
  far from the bottle's mouth, in no one's fingers.
- standing(object, max_tilt): it stands on the table, upright within max_tilt degrees, its foot down
  (not on a holder's ring or on something else), at rest and out of the gripper: a bottle put back.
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
from robot.objects import ObjectSpec, SimObject, cap_angle
from robot.predicates import SIGNATURES
from robot.scenes import push_direction
from robot.world import World

REST_SPEED = 0.05  # m/s: slower than this counts as resting
FLOOR_TOLERANCE = 0.001  # m: how far an object's bottom must clear its container's bottom
FOOT_DOWN = 0.004  # m: an object standing on the table has its bottom at most this high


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


RIM_SUPPORT = 0.005  # m: a contact this far below the rim holds the object up from inside
CONTAINERS_WITH_RIM = ("open-box", "bowl")


def _local(world: World, point: np.ndarray, container: SimObject) -> np.ndarray:
    """A world point in the container's frame (x along its long side, z up from its bottom): a
    box lying tilted on a palm is judged in its own frame, not the table's."""
    pos, quat = p.getBasePositionAndOrientation(container.body, physicsClientId=world.client)
    R = np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)
    return np.asarray(R.T @ (np.asarray(point, dtype=float) - np.array(pos)))


def _in_footprint(world: World, point: np.ndarray, container: SimObject) -> tuple[bool, str]:
    """Is a world point over the container's inner floor (and below its rim, for a container with one)?"""
    local = _local(world, point, container)
    spec = container.spec
    over = _over_floor(local, spec)
    below = local[2] <= spec.height if spec.shape in CONTAINERS_WITH_RIM else True
    where = f"({local[0]:+.3f}, {local[1]:+.3f}) m from its centre"
    return bool(over and below), where


def _centre(world: World, body: int) -> np.ndarray:
    """The middle of a body's bounding box (every link): its centre for what follows."""
    lo, hi = _aabb(world, body)
    return 0.5 * (lo + hi)


def _aabb(world: World, body: int) -> tuple[np.ndarray, np.ndarray]:
    los, his = [], []
    for link in range(-1, p.getNumJoints(body, physicsClientId=world.client)):
        lo, hi = p.getAABB(body, link, physicsClientId=world.client)
        los.append(lo)
        his.append(hi)
    return np.min(np.array(los), axis=0), np.max(np.array(his), axis=0)


def _in_gripper(world: World, body: int) -> bool:
    """Whether the gripper (its base or a finger) touches the body; the arm's other links do not
    count: a cap let fall rolled against the robot's base and lay there (open-bottle seed 15)."""
    grip = set(world.arm.gripper_links)
    contacts = p.getContactPoints(bodyA=body, bodyB=world.arm.body, physicsClientId=world.client)
    return any(c[4] in grip for c in contacts)


def _touching(world: World, body: int) -> dict[int, list[tuple[float, float, float]]]:
    """Bodies in contact with `body` now, each with its contact points (world xyz, on the other body)."""
    out: dict[int, list[tuple[float, float, float]]] = {}
    for c in p.getContactPoints(bodyA=body, physicsClientId=world.client):
        out.setdefault(int(c[2]), []).append(tuple(c[6]))
    return out


def _speed(world: World, body: int) -> float:
    lin, _ = p.getBaseVelocity(body, physicsClientId=world.client)
    return float(np.linalg.norm(lin))


def _sits_above_floor(world: World, obj: SimObject, container: SimObject) -> bool:
    """An object in a container lies above the container's floor; without this test a box standing
    on a banana would count as "inside the banana" (their centres coincide). Its centre, in the
    container's frame, must clear the floor's top."""
    if container.spec.shape == "zone":  # a patch marked on the table: the table is its floor
        return True
    floor = float(container.spec.extra.get("wall", 0.0))
    return bool(_local(world, _centre(world, obj.body), container)[2] >= floor + FLOOR_TOLERANCE)


def _held_up_inside(world: World, box: SimObject) -> set[int]:
    """Bodies the container holds up from inside: touching its floor or its inner walls below the
    rim, or lying on one that does (to a fixed point), each centred over the floor below the rim."""
    candidates = {}
    for other in world.objects.values():
        if other is box or other.spec.shape == "zone":
            continue
        ok, _ = _in_footprint(world, _centre(world, other.body), box)
        touching = _touching(world, other.body)
        if ok and _sits_above_floor(world, other, box) and world.table not in touching:
            candidates[other.body] = touching
    inside: set[int] = set()
    grew = True
    while grew:
        grew = False
        for body, touching in candidates.items():
            if body in inside:
                continue
            low_on_box = any(
                _local(world, np.array(pt), box)[2] < box.spec.height - RIM_SUPPORT
                for pt in touching.get(box.body, [])
            )
            if low_on_box or any(b in inside for b in touching):
                inside.add(body)
                grew = True
    return inside


def inside(world: World, params: Mapping[str, Any], start: Snapshot) -> tuple[bool, str]:
    obj, box = _obj(world, params, "object"), _obj(world, params, "container")
    if box.spec.shape == "zone":
        return _inside_zone(world, obj, box)
    centre = _centre(world, obj.body)
    over, where = _in_footprint(world, centre, box)
    if not over:
        above = _local(world, centre, box)[2] - box.spec.height
        if box.spec.shape in CONTAINERS_WITH_RIM and above > 0:
            return False, (
                f"{obj.name} is not inside {box.name}: its centre is {above:.3f} m above the rim, {where}"
            )
        return False, f"{obj.name} is not inside {box.name}: {where}"
    if not _sits_above_floor(world, obj, box):
        return False, f"{obj.name} is not inside {box.name}: it reaches below {box.name}'s floor"
    touching = _touching(world, obj.body)
    if world.arm.body in touching:
        return False, f"{obj.name} is over {box.name} but the gripper still touches it"
    if _speed(world, obj.body) >= REST_SPEED:
        return False, f"{obj.name} is over {box.name} but still moving"
    if obj.body not in _held_up_inside(world, box):
        return False, (
            f"{obj.name} is over {box.name} but not held up from inside it "
            f"(it lies on the rim, on the table or on something that is not inside)"
        )
    return True, f"{obj.name} rests inside {box.name}, {where}"


def in_heap(world: World, obj: SimObject, box: SimObject) -> tuple[bool, str]:
    """Laxer than `inside`, for what a person's demonstration shows: the object's centre over the
    container's inner floor at any height (a heap's top may stand above the rim), off the table, and
    carried by the container or by something else over its floor. A full box is filled by heaping."""
    if box.spec.shape == "zone":
        return _inside_zone(world, obj, box)
    local = _local(world, _centre(world, obj.body), box)
    where = f"({local[0]:+.3f}, {local[1]:+.3f}) m from its centre"
    if not _over_floor(local, box.spec):
        return False, f"{obj.name} is not in {box.name}: {where}"
    touching = _touching(world, obj.body)
    if world.table in touching:
        return False, f"{obj.name} is over {box.name} but touches the table"
    heap = {
        o.body
        for o in world.objects.values()
        if o is not obj and o is not box and _over_floor(_local(world, _centre(world, o.body), box), box.spec)
    }
    if box.body in touching or heap & set(touching):
        return True, f"{obj.name} lies in {box.name}, {where}"
    return False, f"{obj.name} is over {box.name} but nothing in it holds it up"


def _over_floor(local: np.ndarray, spec: ObjectSpec) -> bool:
    wall = float(spec.extra.get("wall", 0.0))
    if spec.shape == "bowl":
        return float(np.linalg.norm(local[:2])) <= 0.5 * min(spec.size[:2]) - wall
    return bool(abs(local[0]) <= spec.size[0] / 2 - wall and abs(local[1]) <= spec.size[1] / 2 - wall)


def _inside_zone(world: World, obj: SimObject, zone: SimObject) -> tuple[bool, str]:
    """A painted patch has no body: the object's centre over it, on the table, at rest."""
    pos, _ = world.pose(obj.name)
    over, where = _in_footprint(world, pos, zone)
    low = pos[2] - world.pose(zone.name)[0][2] <= 0.06
    if over and low and _speed(world, obj.body) < REST_SPEED:
        return True, f"{obj.name} rests inside {zone.name}, {where}"
    return False, f"{obj.name} is not inside {zone.name}: {where}"


def resting_on(world: World, params: Mapping[str, Any], start: Snapshot) -> tuple[bool, str]:
    obj, support = _obj(world, params, "object"), _obj(world, params, "support")
    touching = _touching(world, obj.body)
    if support.body not in touching:
        return False, f"{obj.name} does not touch {support.name}"
    if world.table in touching:
        return False, f"{obj.name} touches {support.name} but also the table"
    if world.arm.body in touching:
        return False, f"{obj.name} touches {support.name} but the gripper still holds it"
    if _speed(world, obj.body) >= REST_SPEED:
        return False, f"{obj.name} is on {support.name} but still moving"
    return True, f"{obj.name} rests on {support.name}"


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
        landed += int(_in_footprint(world, pos, box)[0] and _sits_above_floor_point(world, pos, box))
    share = landed / len(bottle.content)
    verdict = share >= need
    return (
        verdict,
        f"{landed} of {len(bottle.content)} content pieces in {box.name} ({share:.0%}, needed {need:.0%})",
    )


def _sits_above_floor_point(world: World, point: np.ndarray, box: SimObject) -> bool:
    floor = float(box.spec.extra.get("wall", 0.0))
    return box.spec.shape == "zone" or bool(_local(world, point, box)[2] >= floor - FLOOR_TOLERANCE)


def cap_off(world: World, params: Mapping[str, Any], start: Snapshot) -> tuple[bool, str]:
    bottle = _obj(world, params, "object")
    need = float(params.get("min_distance", SIGNATURES["cap-off"].numbers["min_distance"].default))
    if bottle.cap_joint is None:
        return False, f"{bottle.name} was made without a cap"
    cap = bottle.cap_body
    if cap is None:
        turned = math.degrees(cap_angle(world.client, bottle) - start.caps.get(bottle.name, 0.0))
        return False, f"the cap of {bottle.name} is still on its thread (turned {turned:.0f} deg)"
    mouth = np.array(
        p.getLinkState(bottle.body, 1, computeForwardKinematics=True, physicsClientId=world.client)[4]
    )
    cap_pos = np.array(p.getBasePositionAndOrientation(cap, physicsClientId=world.client)[0])
    away = float(np.linalg.norm(cap_pos[:2] - mouth[:2]))
    if _in_gripper(world, cap):
        return False, f"the cap of {bottle.name} is off but still in the gripper"
    if _speed(world, cap) >= REST_SPEED:
        return False, f"the cap of {bottle.name} is off but still moving"
    if away < need:
        return False, f"the cap of {bottle.name} lies only {away:.3f} m from its mouth (needed {need:.3f} m)"
    return True, f"the cap of {bottle.name} is off and lies {away:.3f} m from the mouth"


def cap_turned(world: World, params: Mapping[str, Any], start: Snapshot) -> tuple[bool, str]:
    bottle = _obj(world, params, "object")
    need = float(params.get("min_degrees", SIGNATURES["cap-turned"].numbers["min_degrees"].default))
    if bottle.cap_joint is None:
        return False, f"{bottle.name} has no cap"
    turned = math.degrees(cap_angle(world.client, bottle) - start.caps.get(bottle.name, 0.0))
    if turned >= need:
        return True, f"the cap of {bottle.name} turned {turned:.0f} deg (needed {need:.0f})"
    return False, f"the cap of {bottle.name} turned only {turned:.0f} deg (needed {need:.0f})"


def standing(world: World, params: Mapping[str, Any], start: Snapshot) -> tuple[bool, str]:
    obj = _obj(world, params, "object")
    limit = float(params.get("max_tilt", SIGNATURES["standing"].numbers["max_tilt"].default))
    pos, quat = p.getBasePositionAndOrientation(obj.body, physicsClientId=world.client)
    up = float(np.clip(p.getMatrixFromQuaternion(quat)[8], -1.0, 1.0))
    tilt = math.degrees(math.acos(up))
    if _in_gripper(world, obj.body):
        return False, f"{obj.name} is still in the gripper"
    if tilt > limit:
        return False, f"{obj.name} leans {tilt:.0f} deg (at most {limit:.0f})"
    if pos[2] > FOOT_DOWN:  # the frame is the footprint's bottom
        return False, f"{obj.name} is upright but its foot is {1000 * pos[2]:.0f} mm above the table"
    if _speed(world, obj.body) >= REST_SPEED:
        return False, f"{obj.name} stands but is still moving"
    seat = world.holder_matrix(obj.name)
    where = ""
    if seat is not None:
        off = float(np.hypot(pos[0] - seat[0, 3], pos[1] - seat[1, 3]))
        where = " in its holder" if off < 0.01 else f", {off:.3f} m from its holder"
    return True, f"{obj.name} stands upright on the table{where} (tilt {tilt:.1f} deg)"


PREDICATES: dict[str, Callable[[World, Mapping[str, Any], Snapshot], tuple[bool, str]]] = {
    "inside": inside,
    "resting-on": resting_on,
    "pushed": pushed,
    "poured": poured,
    "cap-turned": cap_turned,
    "cap-off": cap_off,
    "standing": standing,
}
