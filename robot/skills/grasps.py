"""Grasp geometry: where the TCP goes for an object, from its shape and size alone (no arm, no world)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot.objects import ObjectSpec, SimObject, bottle_geometry
from robot.scenes import ObjectPose

APPROACH = 0.12  # m above the grasp / release height
MIN_GRASP_Z = 0.02  # m: TCP height for flat objects (fingertips 5 mm above the table)
OPEN_BOX_PINCH = 0.015  # m below an open box's rim where the pads close on its walls
ROUND_SHAPES = ("sphere", "cylinder", "bottle", "bowl", "plate")
CONTAINER_SHAPES = ("open-box", "bowl", "plate")


@dataclass
class Held:
    name: str
    body: int
    tcp_to_object: np.ndarray  # 4x4
    width: float  # gripper opening on it (m)
    picked_from: ObjectPose
    z_offset: float  # TCP height above the object's frame origin (m)
    yaw_offset: float  # object yaw - tool yaw (rad)
    side: bool = False  # held from the side (tool z horizontal), not from above
    grasp_tcp: np.ndarray | None = None  # the TCP pose of the grasp (4x4), for putting it back
    riders: tuple[tuple[int, np.ndarray], ...] = ()  # what lies in it, each with its pose in the TCP frame


def grip_width(obj: SimObject) -> float:
    """How wide the fingers must open for `obj`: its short side (a round one's diameter)."""
    if obj.spec.shape in ROUND_SHAPES:
        return float(min(obj.spec.size[0], obj.spec.size[1]))
    return float(obj.spec.size[1])


def grasp_z(obj: SimObject) -> float:
    """TCP height of the grasp: mid-height, the fingertips clear of the table."""
    h = obj.spec.height
    if obj.spec.shape == "bottle":  # from the side, above the middle
        return min(0.11, bottle_geometry(obj.spec).shoulder_z - 0.02)
    if obj.spec.shape == "open-box":  # by the top of its walls: the gripper's body stays above what it holds
        return max(MIN_GRASP_Z, h - OPEN_BOX_PINCH)
    return max(MIN_GRASP_Z, min(h / 2, h - 0.015))


def square_block(spec: ObjectSpec) -> bool:
    """A box whose footprint is square: alike after a quarter turn, so held across either pair of faces."""
    return spec.shape == "box" and math.isclose(spec.size[0], spec.size[1], rel_tol=0.1)


def yaw_choices(obj: SimObject, pose: ObjectPose) -> list[float]:
    """Tool yaws for a top-down grasp: across the long axis; any quarter turn for round things and
    square blocks (across either pair of faces)."""
    if obj.spec.shape in ROUND_SHAPES or square_block(obj.spec):
        return [pose.theta + k * math.pi / 2 for k in range(4)]
    return [pose.theta, pose.theta + math.pi]


def place_yaws(held: Held, spec: ObjectSpec, yaw_goal: float | None, tcp_now: np.ndarray) -> list[float]:
    """Tool yaws to set a held object down: as the wrist is, or along the container (`yaw_goal`)."""
    if yaw_goal is None:  # keep the wrist as it is
        now = math.atan2(tcp_now[1, 0], tcp_now[0, 0])
        return [now, now + math.pi]
    if square_block(spec):  # laid square whichever faces it is held by: the fingers across the box
        return [yaw_goal, yaw_goal + math.pi]
    if spec.shape in ROUND_SHAPES:
        # A round thing has no long axis to align; the fingers go along the container's length,
        # where there is room for them.
        return [yaw_goal + math.pi / 2, yaw_goal - math.pi / 2]
    base = yaw_goal - held.yaw_offset
    return [base, base + math.pi]


def side_grasp_tcp(position: np.ndarray, approach: np.ndarray, up: bool) -> np.ndarray:
    """TCP pose with tool z along the horizontal `approach`, tool x vertical (up or down), fingers across."""
    z = np.asarray(approach, dtype=float)
    z = z / np.linalg.norm(z)
    x = np.array([0.0, 0.0, 1.0 if up else -1.0])
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = x, np.cross(z, x), z
    T[:3, 3] = position
    return T


def around(direction: np.ndarray) -> list[np.ndarray]:
    """The direction, then turned by +-30, +-60 and +-85 deg: approach directions to try, best first."""
    base = math.atan2(direction[1], direction[0])
    turns = (0.0, 0.5, -0.5, 1.0, -1.0, 1.5, -1.5)
    return [np.array([math.cos(base + d), math.sin(base + d)]) for d in turns]
