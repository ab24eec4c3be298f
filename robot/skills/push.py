"""push: two fingertips down behind the object, a slow straight Cartesian stroke away from the
robot (or towards a named target), retreat."""

from __future__ import annotations

import math

import numpy as np

from robot.scenes import push_direction, top_grasp_tcp
from robot.skills.grasps import APPROACH, MIN_GRASP_Z
from robot.skills.motions import Motions
from robot.skills.result import SkillFailed, SkillStatus

PUSH_DISTANCE = 0.13  # m the fingers travel once they touch ("push away": 10-15 cm)
PUSH_GAP = 0.02  # m between the fingers and the object before the stroke
FINGER_HALF_THICKNESS = 0.012  # m


def push(m: Motions, name: str, dest: str) -> None:
    if m.held is not None:
        raise SkillFailed(SkillStatus.BAD_REQUEST, f"the hand holds {m.held.name}; place it before pushing")
    obj = m.object(name)
    pose = m.pose(name)
    if dest == "table":
        d = push_direction(pose.x, pose.y)
    else:
        goal = m.pose(m.object(dest).name)
        d = np.array([goal.x - pose.x, goal.y - pose.y])
        d = d / max(float(np.linalg.norm(d)), 1e-9)
    phi = math.atan2(d[1], d[0])
    sx, sy = obj.spec.size[0], obj.spec.size[1]
    rel = pose.theta - phi
    ext_along = abs(math.cos(rel)) * sx / 2 + abs(math.sin(rel)) * sy / 2
    ext_across = abs(math.sin(rel)) * sx / 2 + abs(math.cos(rel)) * sy / 2
    back = ext_along + PUSH_GAP + FINGER_HALF_THICKNESS
    z = max(MIN_GRASP_Z, min(obj.spec.height * 0.5, 0.04))
    start = np.array([pose.x, pose.y]) - back * d
    end = start + (PUSH_DISTANCE + PUSH_GAP) * d
    # Two fingertips a little narrower than the object: a stable two-point push.
    m.grip(float(np.clip(1.2 * ext_across, 0.0, 0.06)))
    yaws = [phi, phi + math.pi]  # tool x along the stroke, the fingers side by side across it
    yaw = m.go_above(start[0], start[1], z + APPROACH, yaws, m.checker(), f"go behind {name}")
    near = m.checker(allowed={(m.arm.body, m.world.table)}, margin=0.003)
    m.line(top_grasp_tcp(start[0], start[1], z, yaw), near, f"lower the fingers behind {name}", speed=0.4)
    stroke = m.checker(allowed={(m.arm.body, m.world.table), (m.arm.body, obj.body)}, margin=0.003)
    m.line(top_grasp_tcp(end[0], end[1], z, yaw), stroke, f"push {name}", speed=0.12)
    m.wait(0.3)
    m.line(
        top_grasp_tcp(end[0] - 0.02 * d[0], end[1] - 0.02 * d[1], z + APPROACH, yaw),
        m.checker(allowed={(m.arm.body, m.world.table), (m.arm.body, obj.body)}, margin=0.0),
        f"retreat from {name}",
        speed=0.5,
    )
