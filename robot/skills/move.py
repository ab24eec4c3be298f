"""move: the TCP to 12 cm above an object (a pre-grasp or hand-over pose), or home."""

from __future__ import annotations

from robot.arm import HOME_Q
from robot.skills.grasps import APPROACH, yaw_choices
from robot.skills.motions import Motions


def move(m: Motions, *args: str) -> None:
    if not args:
        m.joint_move(HOME_Q, m.checker(), "move home")
        return
    obj = m.object(args[0])
    pose = m.pose(obj.name)
    z = obj.spec.height + APPROACH + (m.held.z_offset if m.held else 0.0)
    m.go_above(pose.x, pose.y, z, yaw_choices(obj, pose), m.checker(), f"move above {obj.name}")
