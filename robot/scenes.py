"""Scenes: where each workspace object stands, drawn at random from a seed.

A placement is collision-free (footprint circles apart by a gap), inside the work area, and
reachable: the top-down grasp above the object has an inverse-kinematics solution within the UR5's
joint limits. Zones (the person's hand) are fixed marks, not drawn. An object that will be pushed
reserves the strip it will travel along (`sweeps`), so nothing stands in its way.
All draws come from one `numpy.random.Generator` seeded with the scene's seed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from robot.errors import RobotError

if TYPE_CHECKING:  # robot.objects imports pybullet; a scene file needs none of it
    from robot.objects import ObjectSpec

WORK_AREA = ((0.30, 0.70), (-0.30, 0.30))  # m: x range, y range, in front of the robot
HAND_ZONE_CENTRE = (0.42, -0.45)  # m: where the person takes what the robot hands over
TABLE_REACH_X = 0.82  # m: a pushed object must stay on the reachable table
GAP = 0.04  # m between footprints
MAX_TRIES = 300  # draws per object and layout
RESTARTS = 40
FINGER_CLEARANCE = 0.03  # m: room for the pushing fingers behind a pushed object


@dataclass(frozen=True)
class ObjectPose:
    """An object's place on the table: class name, centre (m) and long-axis angle theta (rad)."""

    cls: str
    x: float
    y: float
    theta: float


@dataclass(frozen=True)
class Scene:
    objects: tuple[ObjectPose, ...]
    seed: int | None = None

    def get(self, cls: str) -> ObjectPose:
        for pose in self.objects:
            if pose.cls == cls:
                return pose
        raise KeyError(cls)

    @property
    def names(self) -> list[str]:
        return [o.cls for o in self.objects]


class PlacementError(RobotError, ValueError):
    """No collision-free, reachable placement was found (too many or too large objects)."""


def random_scene(
    specs: Sequence[ObjectSpec],
    seed: int,
    *,
    sweeps: Mapping[str, float] | None = None,
    area: tuple[tuple[float, float], tuple[float, float]] = WORK_AREA,
    gap: float = GAP,
) -> Scene:
    """Draw a placement for every spec; largest first, so the big ones find room."""
    rng = np.random.default_rng(seed)
    sweeps = dict(sweeps or {})
    order = sorted(specs, key=lambda s: -s.footprint_radius)
    for _ in range(RESTARTS):  # a bad early draw can leave no room: start the layout again
        placed: list[tuple[ObjectSpec, ObjectPose]] = []
        for spec in order:
            if spec.shape == "zone":
                placed.append((spec, ObjectPose(spec.name, *HAND_ZONE_CENTRE, 0.0)))
                continue
            pose = _draw(spec, rng, placed, sweeps, area, gap)
            if pose is None:
                break
            placed.append((spec, pose))
        else:
            by_name = {pose.cls: pose for _, pose in placed}
            return Scene(tuple(by_name[s.name] for s in specs), seed)
    raise PlacementError(
        f"no free, reachable layout for {', '.join(s.name for s in specs)} (seed {seed}, "
        f"{RESTARTS} layouts of {MAX_TRIES} draws each); use fewer or smaller objects"
    )


def _draw(
    spec: ObjectSpec,
    rng: np.random.Generator,
    placed: list[tuple[ObjectSpec, ObjectPose]],
    sweeps: Mapping[str, float],
    area: tuple[tuple[float, float], tuple[float, float]],
    gap: float,
) -> ObjectPose | None:
    (x0, x1), (y0, y1) = area
    r = spec.footprint_radius
    for _ in range(MAX_TRIES):
        x = float(rng.uniform(x0 + r * 0.5, x1 - r * 0.5))
        y = float(rng.uniform(y0 + r * 0.5, y1 - r * 0.5))
        theta = float(rng.uniform(-math.pi / 2, math.pi / 2))
        pose = ObjectPose(spec.name, round(x, 4), round(y, 4), round(theta, 4))
        if spec.name in sweeps and _push_end(pose, sweeps[spec.name])[0] > TABLE_REACH_X - r:
            continue
        if all(_apart(spec, pose, other, opose, sweeps, gap) for other, opose in placed) and reachable(
            spec, pose
        ):
            return pose
    return None


def push_direction(x: float, y: float) -> np.ndarray:
    """'Away' from the robot: the unit vector from the arm's base through the object, in the table plane."""
    d = np.array([x, y], dtype=float)
    n = float(np.linalg.norm(d))
    return d / n if n > 1e-9 else np.array([1.0, 0.0])


def _push_end(pose: ObjectPose, distance: float) -> np.ndarray:
    return np.array([pose.x, pose.y]) + distance * push_direction(pose.x, pose.y)


def _segment(
    spec: ObjectSpec, pose: ObjectPose, sweeps: Mapping[str, float]
) -> tuple[np.ndarray, np.ndarray]:
    """The strip an object occupies: its centre, or (pushed) from its centre to where it ends."""
    c = np.array([pose.x, pose.y])
    if spec.name not in sweeps:
        return c, c
    return c, c + sweeps[spec.name] * push_direction(pose.x, pose.y)


def _finger_start(spec: ObjectSpec, pose: ObjectPose) -> np.ndarray:
    """Where the fingers come down behind an object to push it."""
    return np.array([pose.x, pose.y]) - (spec.footprint_radius + 0.04) * push_direction(pose.x, pose.y)


def _seg_distance(a0: np.ndarray, a1: np.ndarray, b0: np.ndarray, b1: np.ndarray) -> float:
    """Shortest distance between two segments in the plane (sampled: plenty for placement)."""
    ts = np.linspace(0.0, 1.0, 9)
    pa = a0[None, :] + ts[:, None] * (a1 - a0)[None, :]
    pb = b0[None, :] + ts[:, None] * (b1 - b0)[None, :]
    return float(np.min(np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=2)))


def _apart(
    a: ObjectSpec,
    pa: ObjectPose,
    b: ObjectSpec,
    pb: ObjectPose,
    sweeps: Mapping[str, float],
    gap: float,
) -> bool:
    if b.shape == "zone" or a.shape == "zone":
        return math.hypot(pa.x - pb.x, pa.y - pb.y) > a.footprint_radius + b.footprint_radius
    sa, sb = _segment(a, pa, sweeps), _segment(b, pb, sweeps)
    if _seg_distance(*sa, *sb) <= a.footprint_radius + b.footprint_radius + gap:
        return False
    for pusher, pp, other, op in ((a, pa, b, pb), (b, pb, a, pa)):
        if pusher.name in sweeps:
            f = _finger_start(pusher, pp)
            if _seg_distance(f, f, *_segment(other, op, sweeps)) <= other.footprint_radius + FINGER_CLEARANCE:
                return False
    return True


def top_grasp_tcp(x: float, y: float, z: float, yaw: float) -> np.ndarray:
    """World pose of the TCP pointing straight down at (x, y, z); the fingers close across `yaw`."""
    c, s = math.cos(yaw), math.sin(yaw)
    T = np.eye(4)
    # Columns: tool x along the object's long axis, tool y across it, tool z down.
    T[:3, :3] = np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])
    T[:3, 3] = (x, y, z)
    return T


def reachable(spec: ObjectSpec, pose: ObjectPose) -> bool:
    """Does a top-down grasp at the object, and 15 cm above it, have an IK solution?"""
    from robot.arm import TCP_IN_TOOL0
    from robot.kinematics import ik

    flange_from_tcp = np.eye(4)
    flange_from_tcp[2, 3] = -TCP_IN_TOOL0
    z = max(0.02, spec.height / 2)
    for yaw in (pose.theta, pose.theta + math.pi):
        ok = all(ik(top_grasp_tcp(pose.x, pose.y, zz, yaw) @ flange_from_tcp) for zz in (z, z + 0.15))
        if ok:
            return True
    return False
