"""pick: approach from above with the fingers across the object's long axis theta, descend, close
(friction only: the fingers squeeze with the RG2's 40 N), lift. Bottles are taken from the side
instead (tool axis horizontal, palm towards the robot), so that they can pour."""

from __future__ import annotations

import math

import numpy as np

from robot.arm import GRIPPER_STROKE
from robot.collision import CollisionChecker
from robot.kinematics import ik_all_closest
from robot.objects import SimObject
from robot.scenes import ObjectPose, push_direction, top_grasp_tcp
from robot.skills.grasps import (
    APPROACH,
    CONTAINER_SHAPES,
    Held,
    around,
    grasp_z,
    grip_width,
    side_grasp_tcp,
    yaw_choices,
)
from robot.skills.motions import Motions
from robot.skills.packing import FINGER_HALF_WIDTH, GAP
from robot.skills.result import SkillFailed, SkillStatus
from robot.world import wrap_angle


def pick(m: Motions, name: str) -> None:
    if m.held is not None:
        raise SkillFailed(SkillStatus.BAD_REQUEST, f"the hand already holds {m.held.name}; place it first")
    obj = m.object(name)
    if obj.spec.shape == "zone":
        raise SkillFailed(SkillStatus.BAD_REQUEST, f"{name} is a zone on the table; it cannot be picked")
    width = grip_width(obj)
    if width > GRIPPER_STROKE - 0.01:
        raise SkillFailed(
            SkillStatus.BAD_REQUEST,
            f"{name} is {width * 1000:.0f} mm across its short side; "
            f"the gripper opens {GRIPPER_STROKE * 1000:.0f} mm",
        )
    pose = m.pose(name)
    if obj.spec.shape == "bottle":
        _pick_side(m, obj, pose)
        return
    z = grasp_z(obj)
    x, y = _grasp_point(m, obj, pose)
    m.grip(pre_grasp_opening(width))
    near = m.checker(allowed={(m.arm.body, obj.body), (m.arm.body, m.world.table)}, margin=0.003)
    yaws = _clear_yaws(m, x, y, z, yaw_choices(obj, pose), near)
    yaw = m.go_above(x, y, z + APPROACH, yaws, m.checker(), f"approach {name}")
    m.line(top_grasp_tcp(x, y, z, yaw), near, f"descend to {name}", speed=0.4)
    T_tcp, T_obj = close_on(m, obj, pose, wrap_angle(pose.theta - yaw), side=False)
    lift = m.checker(allowed={(obj.body, m.world.table), (m.arm.body, m.world.table)}, margin=0.003)
    z0 = float(T_obj[2, 3])
    m.line(top_grasp_tcp(T_tcp[0, 3], T_tcp[1, 3], z + APPROACH, yaw), lift, f"lift {name}", speed=0.4)
    if float(m.object_matrix(obj)[2, 3]) < z0 + 0.5 * APPROACH:
        m.held = None
        raise SkillFailed(SkillStatus.GRASP_LOST, f"{name} slipped out of the fingers while lifting")


def _clear_yaws(
    m: Motions, x: float, y: float, z: float, yaws: list[float], near: CollisionChecker
) -> list[float]:
    """The yaws whose grasp pose the fingers reach clear of the neighbours (a block beside a box is
    taken across its other faces); all of them when none is, so that the failure names the blocker."""
    planner = m.planner(near)
    q0 = m.joints()

    def clear(yaw: float) -> bool:
        goal = planner.flange_goal(top_grasp_tcp(x, y, z, yaw))
        return any(near.is_valid(q) for q in ik_all_closest(goal, q0))

    return [yaw for yaw in yaws if clear(yaw)] or yaws


def _grasp_point(m: Motions, obj: SimObject, pose: ObjectPose) -> tuple[float, float]:
    """Where the fingers close: the object's centre; a filled box's balance point along its length,
    as a person lifts a loaded box (held at its middle, a heavy thing at one end turns it about
    the pads, whose friction alone resists), the pads kept on its long walls."""
    if obj.spec.shape != "open-box":
        return pose.x, pose.y
    wall = float(obj.spec.extra.get("wall", 0.006))
    reach = obj.spec.size[0] / 2 - wall - FINGER_HALF_WIDTH - GAP
    along = max(-reach, min(reach, m.balance_point(obj)))
    return pose.x + along * math.cos(pose.theta), pose.y + along * math.sin(pose.theta)


CENTRING_FORCE = 5.0  # N: the first, light close on a box
GRASP_MARGIN = 0.012  # m each side of the object: room for a centimetre of pose error


def pre_grasp_opening(width: float) -> float:
    """Open to the object's width and a margin, not to the full stroke: a neighbour 3 cm away stays clear."""
    return min(GRIPPER_STROKE, width + 2 * GRASP_MARGIN)


def close_on(
    m: Motions, obj: SimObject, pose: ObjectPose, yaw_offset: float, side: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Close the fingers on `obj` and hold it, as measured; the TCP and object poses at the grasp.

    A box is first closed on at a light force: the pad that touches first slides it until it sits
    between both, where at the full 40 N it would shove the box across and tilt it, and the pads
    would hold it by two edges that it turns about (the RG2 sets 3-40 N per grip)."""
    if obj.spec.shape == "open-box":
        m.grip(0.0, CENTRING_FORCE)
    opening = m.grip(0.0)
    if opening < 0.004:
        raise SkillFailed(
            SkillStatus.GRASP_FAILED,
            f"the fingers closed on nothing at {obj.name} ({pose.x:.3f}, {pose.y:.3f})",
        )
    T_tcp = m.tcp()
    T_obj = m.object_matrix(obj)
    z_offset = float(T_tcp[2, 3] - T_obj[2, 3])
    inv = np.linalg.inv(T_tcp)
    # A container's contents go with it: carried in the collision model, not left as obstacles.
    riders = (
        tuple((b, inv @ m.body_matrix(b)) for b in m.contents(obj, ""))
        if obj.spec.shape in CONTAINER_SHAPES
        else ()
    )
    m.held = Held(obj.name, obj.body, inv @ T_obj, opening, pose, z_offset, yaw_offset, side, T_tcp, riders)
    return T_tcp, T_obj


def _pick_side(m: Motions, obj: SimObject, pose: ObjectPose) -> None:
    """Tall things (bottles) are taken from the side: the palm towards the robot, fingers across."""
    name = obj.name
    z = grasp_z(obj)
    m.grip(pre_grasp_opening(grip_width(obj)))
    centre = np.array([pose.x, pose.y, z])
    candidates = []
    for a in around(push_direction(pose.x, pose.y)):
        a3 = np.array([a[0], a[1], 0.0])
        for up in (True, False):
            candidates.append(side_grasp_tcp(centre - APPROACH * a3, a3, up))
    T_pre = m.go_to(candidates, m.checker(), f"approach {name} from the side")
    near = m.checker(allowed={(m.arm.body, obj.body)}, margin=0.003)
    T_grasp = T_pre.copy()
    T_grasp[:3, 3] = centre
    m.line(T_grasp, near, f"reach around {name}", speed=0.4)
    T_tcp, T_obj = close_on(m, obj, pose, 0.0, side=True)
    lift = m.checker(allowed={(obj.body, m.world.table), (m.arm.body, obj.body)}, margin=0.003)
    T_up = T_tcp.copy()
    T_up[2, 3] += APPROACH * 0.8
    z0 = float(T_obj[2, 3])
    m.line(T_up, lift, f"lift {name}", speed=0.4)
    if float(m.object_matrix(obj)[2, 3]) < z0 + 0.4 * APPROACH:
        m.held = None
        raise SkillFailed(SkillStatus.GRASP_LOST, f"{name} slipped out of the fingers while lifting")
