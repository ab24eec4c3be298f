"""place: above the destination (a container's centre, on top of what it already holds; the hand
zone; or back where it was picked for `table`), lower, open, retreat. An elongated object's long
axis is turned along the container's, a round one's fingers go lengthwise."""

from __future__ import annotations

import numpy as np

from robot.arm import GRIPPER_STROKE
from robot.objects import SimObject
from robot.scenes import ObjectPose, push_direction, top_grasp_tcp
from robot.skills.grasps import APPROACH, CONTAINER_SHAPES, Held, around, place_yaws, side_grasp_tcp
from robot.skills.motions import Motions


def place(m: Motions, name: str, dest: str) -> None:
    held = m.holding(name)
    obj = m.object(name)
    if dest == "table":
        target = held.picked_from
        floor, yaw_goal = 0.0, None
    else:
        box = m.object(dest)
        target = m.pose(dest)
        if box.spec.shape == "zone":  # a patch on the table, or the person's palm held out over it
            floor, yaw_goal = (box.surface_z or 0.0), None
        elif box.spec.shape in CONTAINER_SHAPES:
            # Drop it on whatever the container already holds (a pile is still inside).
            floor = max(float(box.spec.extra.get("wall", 0.006)), m.contents_top(box, held.name))
            yaw_goal = target.theta
        else:  # on top of another object
            floor, yaw_goal = box.spec.height, None
    release_z = floor + 0.012 + held.z_offset
    if held.side:
        _place_side(m, held, obj, dest, target, release_z)
        return
    tool_yaws = place_yaws(held, m.world.objects[held.name].spec.shape, yaw_goal, m.tcp())
    carry = m.checker(attached=held)
    yaw = m.go_above(target.x, target.y, release_z + APPROACH, tool_yaws, carry, f"carry {name} to {dest}")
    m.check_in_hand(held, f"carrying {name} to {dest}")
    allowed = {(held.body, m.world.table)}
    if dest != "table":
        allowed.add((held.body, m.object(dest).body))
        allowed |= {(held.body, b) for b in m.contents(m.object(dest), held.name)}
    lower = m.checker(attached=held, allowed=allowed, margin=0.004)
    m.line(top_grasp_tcp(target.x, target.y, release_z, yaw), lower, f"lower {name} into {dest}", speed=0.4)
    # Open just enough to let go: inside a box the fingers must stay clear of its walls.
    m.grip(min(GRIPPER_STROKE, held.width + 0.016))
    m.held = None
    m.wait(0.2)
    T = m.tcp()
    allowed = {(m.arm.body, obj.body), (m.arm.body, m.world.table)}
    if dest != "table":
        allowed.add((m.arm.body, m.object(dest).body))
    away = m.checker(allowed=allowed, margin=0.003)
    m.line(
        top_grasp_tcp(T[0, 3], T[1, 3], release_z + APPROACH, yaw), away, f"retreat from {dest}", speed=0.5
    )


def _place_side(
    m: Motions, held: Held, obj: SimObject, dest: str, target: ObjectPose, release_z: float
) -> None:
    """Set an object held from the side down upright at the target, let go, back off."""
    name = held.name
    if dest == "table" and held.grasp_tcp is not None:
        candidates = [held.grasp_tcp.copy()]
        candidates[0][2, 3] = release_z + APPROACH * 0.8
    else:
        candidates = []
        up = bool(held.grasp_tcp is not None and held.grasp_tcp[2, 0] > 0)
        for a in around(push_direction(target.x, target.y)):
            a3 = np.array([a[0], a[1], 0.0])
            candidates.append(
                side_grasp_tcp(np.array([target.x, target.y, release_z + APPROACH * 0.8]), a3, up)
            )
    T = m.go_to(candidates, m.checker(attached=held), f"carry {name} to {dest}")
    m.check_in_hand(held, f"carrying {name} to {dest}")
    allowed = {(held.body, m.world.table)}
    if dest != "table":
        allowed.add((held.body, m.object(dest).body))
    T_down = T.copy()
    T_down[2, 3] = release_z
    m.line(T_down, m.checker(attached=held, allowed=allowed, margin=0.004), f"set {name} down", speed=0.4)
    m.grip(min(GRIPPER_STROKE, held.width + 0.03))
    m.held = None
    m.wait(0.2)
    T_back = m.tcp()
    T_back[:3, 3] += -APPROACH * T_back[:3, 2] + np.array([0.0, 0.0, 0.05])
    away = m.checker(allowed={(m.arm.body, obj.body), (m.arm.body, m.world.table)}, margin=0.003)
    m.line(T_back, away, f"back off from {name}", speed=0.5)
