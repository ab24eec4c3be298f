"""rotate: grip the cap from above and turn wrist_3 in three regrasp strokes of 90 deg (unscrewing)."""

from __future__ import annotations

import math

from robot.arm import GRIPPER_STROKE
from robot.objects import bottle_geometry
from robot.scenes import top_grasp_tcp
from robot.skills.grasps import APPROACH, yaw_choices
from robot.skills.motions import Motions
from robot.skills.result import SkillFailed, SkillStatus

CAP_STROKE = math.radians(90.0)
CAP_STROKES = 3


def rotate(m: Motions, name: str) -> None:
    if m.held is not None:
        raise SkillFailed(
            SkillStatus.BAD_REQUEST, f"the hand holds {m.held.name}; place it before turning a cap"
        )
    obj = m.object(name)
    if obj.cap_joint is None:
        raise SkillFailed(SkillStatus.BAD_REQUEST, f"{name} has no cap to turn")
    g = bottle_geometry(obj.spec)
    pose = m.pose(name)
    z = g.neck_top + 0.017  # fingertips 2 mm above the cap's lower edge
    opening = min(GRIPPER_STROKE, 2 * g.neck_radius + 0.03)
    m.grip(opening)
    yaws = yaw_choices(obj, pose)
    yaw = m.go_above(pose.x, pose.y, z + APPROACH, yaws, m.checker(), f"approach the cap of {name}")
    near = m.checker(allowed={(m.arm.body, obj.body)}, margin=0.002)
    m.line(top_grasp_tcp(pose.x, pose.y, z, yaw), near, f"descend onto the cap of {name}", speed=0.3)
    for k in range(CAP_STROKES):
        closed = m.grip(0.0)
        if closed < 2 * g.neck_radius - 0.01:
            raise SkillFailed(
                SkillStatus.GRASP_FAILED, f"stroke {k + 1}: the fingers missed the cap of {name}"
            )
        q = m.joints()
        # Tool z points down, so turning wrist_3 negatively turns the cap anticlockwise seen from above.
        m.wrist_turn(q, -CAP_STROKE, f"unscrew stroke {k + 1}")
        m.grip(opening)
        m.wrist_turn(m.joints(), CAP_STROKE, f"regrasp {k + 1}")
    T = m.tcp()
    m.line(
        top_grasp_tcp(T[0, 3], T[1, 3], z + APPROACH, yaw),
        m.checker(allowed={(m.arm.body, obj.body)}, margin=0.0),
        f"retreat from {name}",
        speed=0.5,
    )
