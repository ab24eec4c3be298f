"""Collision checking for motion planning, in the same pybullet client as the physics.

Decision: we check in the physics client itself, between simulation steps, rather than in a mirror
client. A check teleports the arm (and a held object) to the queried configuration and asks
`getClosestPoints`, which is a pure query: it does not run the collision pipeline, so contact
manifolds, friction anchors and the physics state are untouched. `preserved()` saves the arm's joint
positions and velocities and the held object's pose and velocity and restores them afterwards;
`is_valid` does so by itself when called outside it. The world is therefore always the one the robot
will meet: objects moved by earlier skills need no syncing.

What is checked, with the clearance `margin` (m) unless noted:
- every arm/gripper link that the arm joints move against every obstacle body (the table included;
  the fixed base link is not, it stands on the table);
- pairs of arm links that can meet, at `self_margin` (touching = collision): parent/child pairs,
  rigidly joined links, the arm's `excluded_pairs` and pairs within the gripper are skipped;
- the held object (`Attached`) against every obstacle, and against the arm's links except the
  gripper's (the fingers hold it), at `self_margin`;
- joint limits.
A broad phase on the links' axis-aligned boxes leaves the exact distance query to the pairs whose
boxes, grown by the margin, meet.

`allowed` holds pairs of body ids whose contacts are ignored (e.g. (held object, table) while
placing, or (arm.body, object) while the fingers close in on it).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pybullet as p

from robot.kinematics import JOINT_LIMITS

if TYPE_CHECKING:
    from robot.arm import Arm

_JOINT_FIXED = p.JOINT_FIXED
_LO = [float(v) - 1e-9 for v in JOINT_LIMITS[:, 0]]
_HI = [float(v) + 1e-9 for v in JOINT_LIMITS[:, 1]]
_HIT = "hit"  # is_valid() only needs to know that something touched, not what


@dataclass(frozen=True)
class Attached:
    """A held object: its body and the fixed pose of its base frame in the TCP frame (4x4), and
    what rides in it (a carried box's contents), each with its own pose in the TCP frame: they
    move with the hand in every check instead of standing where they were as obstacles."""

    body: int
    tcp_to_object: np.ndarray
    riders: tuple[tuple[int, np.ndarray], ...] = ()


Box = tuple[Sequence[float], Sequence[float]]  # axis-aligned: (min xyz, max xyz)


def _apart(a: Box, b: Box, gap: float) -> bool:
    """True when two boxes are more than `gap` apart along some axis."""
    (alo, ahi), (blo, bhi) = a, b
    return (
        alo[0] > bhi[0] + gap
        or blo[0] > ahi[0] + gap
        or alo[1] > bhi[1] + gap
        or blo[1] > ahi[1] + gap
        or alo[2] > bhi[2] + gap
        or blo[2] > ahi[2] + gap
    )


def _matrix_to_pose(T: np.ndarray) -> tuple[list[float], list[float]]:
    # Rotation matrix -> quaternion (x, y, z, w), Shepperd's method: stable for every rotation.
    R = T[:3, :3]
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s]
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = [0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s, (R[2, 1] - R[1, 2]) / s]
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = [(R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s, (R[0, 2] - R[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = [(R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s, (R[1, 0] - R[0, 1]) / s]
    return [float(v) for v in T[:3, 3]], [float(v) for v in q]


def _pose_to_matrix(pos: Sequence[float], quat: Sequence[float]) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = np.array(p.getMatrixFromQuaternion(list(quat))).reshape(3, 3)
    T[:3, 3] = pos
    return T


class _ArmTopology:
    """Which links of the arm body move with the arm joints and which pairs can ever collide."""

    def __init__(self, arm: Arm) -> None:
        cid, body = arm.client, arm.body
        n = p.getNumJoints(body, physicsClientId=cid)
        parent = {}
        jtype = {}
        for j in range(n):
            info = p.getJointInfo(body, j, physicsClientId=cid)
            jtype[j], parent[j] = info[2], info[16]
        # Rigid groups: links joined by fixed joints move as one.
        group = {-1: -1}
        for j in range(n):  # pybullet lists parents before children
            group[j] = group[parent[j]] if jtype[j] == _JOINT_FIXED else j
        shaped = [link for link in range(-1, n) if p.getCollisionShapeData(body, link, physicsClientId=cid)]
        arm_set = set(arm.arm_joints)

        def moved_by_arm(link: int) -> bool:
            while link != -1:
                if link in arm_set:
                    return True
                link = parent[link]
            return False

        self.moving_links = [link for link in shaped if moved_by_arm(link)]
        gripper = set(getattr(arm, "gripper_links", ()) or ())
        if not gripper:  # no names: everything below the last arm joint is the gripper
            last = arm.arm_joints[-1]
            gripper = {link for link in range(n) if link != last and self._below(link, last, parent)}
        self.gripper_links = frozenset(gripper)
        excluded = {tuple(sorted(pair)) for pair in getattr(arm, "excluded_pairs", ())}
        pairs = []
        for i, a in enumerate(shaped):
            for b in shaped[i + 1 :]:
                ga, gb = group[a], group[b]
                if ga == gb or (a, b) in excluded:
                    continue
                # Adjacent groups are joined by one joint; their meshes meet by design.
                if (ga != -1 and group[parent[ga]] == gb) or (gb != -1 and group[parent[gb]] == ga):
                    continue
                if a in gripper and b in gripper:
                    continue  # only the fingers move them relative to each other
                if not (moved_by_arm(a) or moved_by_arm(b)):
                    continue
                pairs.append((a, b))
        self.self_pairs = pairs
        self.box_links = sorted(set(self.moving_links) | {x for pair in pairs for x in pair})
        self.names = {j: p.getJointInfo(body, j, physicsClientId=cid)[12].decode() for j in range(n)}
        self.names[-1] = p.getBodyInfo(body, physicsClientId=cid)[0].decode()

    @staticmethod
    def _below(link: int, ancestor: int, parent: Mapping[int, int]) -> bool:
        while link != -1:
            link = parent[link]
            if link == ancestor:
                return True
        return False


_TOPOLOGY: dict[tuple[object, ...], _ArmTopology] = {}


def _topology(arm: Arm) -> _ArmTopology:
    # Client and body ids are reused after a disconnect: the link names tell one arm model from another.
    names = tuple(
        p.getJointInfo(arm.body, j, physicsClientId=arm.client)[12]
        for j in range(p.getNumJoints(arm.body, physicsClientId=arm.client))
    )
    key = (
        arm.client,
        arm.body,
        names,
        tuple(arm.arm_joints),
        tuple(sorted(getattr(arm, "excluded_pairs", ()))),
    )
    if key not in _TOPOLOGY:
        _TOPOLOGY[key] = _ArmTopology(arm)
    return _TOPOLOGY[key]


class CollisionChecker:
    """Is a joint configuration of `arm` free of collisions with `obstacles`, itself, the held object?"""

    def __init__(
        self,
        arm: Arm,
        obstacles: Sequence[int],
        margin: float = 0.01,
        attached: Attached | None = None,
        allowed: set[tuple[int, int]] | frozenset[tuple[int, int]] = frozenset(),
        self_margin: float = 0.0,
        names: Mapping[int, str] | None = None,
    ) -> None:
        if margin < 0 or self_margin < 0:
            raise ValueError("collision margins must be >= 0 m")
        self.arm = arm
        self.cid = arm.client
        self.margin = float(margin)
        self.self_margin = float(self_margin)
        self.attached = attached
        self.allowed = frozenset(frozenset(pair) for pair in allowed)
        self.names = dict(names or {})
        self.topology = _topology(arm)
        held = attached.body if attached else None
        self.riders = [b for b, _ in attached.riders] if attached else []
        carried = {arm.body, held, *self.riders}
        self.obstacles = [b for b in dict.fromkeys(obstacles) if b not in carried]
        self.arm_obstacles = [b for b in self.obstacles if not self._is_allowed(arm.body, b)]
        self.held_obstacles = [
            b for b in self.obstacles if held is not None and not self._is_allowed(held, b)
        ]
        self.held_vs_arm = held is not None and not self._is_allowed(held, arm.body)
        self._joints = list(arm.arm_joints)
        self.checks = 0  # configurations checked, for benchmarks
        self._depth = 0

    def _is_allowed(self, a: int, b: int) -> bool:
        return frozenset((a, b)) in self.allowed

    # -- state save / restore -------------------------------------------------------------------
    @contextmanager
    def preserved(self) -> Iterator[None]:
        """Restore the arm joints (and the held object's pose) after checks made inside the block."""
        if self._depth:
            self._depth += 1
            try:
                yield
            finally:
                self._depth -= 1
            return
        arm, cid = self.arm, self.cid
        joints = p.getJointStates(arm.body, arm.arm_joints, physicsClientId=cid)
        held = None
        carried = [self.attached.body, *self.riders] if self.attached is not None else []
        if self.attached is not None:
            held = [
                (
                    b,
                    p.getBasePositionAndOrientation(b, physicsClientId=cid),
                    p.getBaseVelocity(b, physicsClientId=cid),
                )
                for b in carried
            ]
        self._depth = 1
        self._refresh_obstacle_boxes()
        try:
            yield
        finally:
            self._depth = 0
            for j, s in zip(arm.arm_joints, joints, strict=True):
                p.resetJointState(arm.body, j, s[0], s[1], physicsClientId=cid)
            for b, (pos, orn), (lin, ang) in held or []:
                p.resetBasePositionAndOrientation(b, pos, orn, physicsClientId=cid)
                p.resetBaseVelocity(b, lin, ang, physicsClientId=cid)

    # -- queries ----------------------------------------------------------------------------------
    def is_valid(self, q: Sequence[float] | np.ndarray) -> bool:
        """True when `q` is within joint limits and keeps every clearance."""
        if self._depth:
            return self._contact(q, explain=False) is None
        with self.preserved():
            return self._contact(q, explain=False) is None

    def first_contact(self, q: Sequence[float] | np.ndarray) -> str | None:
        """A sentence naming what `q` hits (or which joint is out of range), None when it is free."""
        with self.preserved():
            return self._contact(q, explain=True)

    def held_object_pose(self, q: Sequence[float] | np.ndarray) -> np.ndarray | None:
        """World pose (4x4) the held object would have with the arm at `q`."""
        if self.attached is None:
            return None
        with self.preserved():
            self._place_arm([float(v) for v in q])
            return self._tcp_pose() @ self.attached.tcp_to_object

    def _name(self, body: int) -> str:
        if body in self.names:
            return repr(self.names[body])
        if body == self.arm.body:
            return "the arm"
        info = p.getBodyInfo(body, physicsClientId=self.cid)
        base = info[0].decode() or info[1].decode()
        return f"body {body} ({base})" if base else f"body {body}"

    def _link_name(self, link: int) -> str:
        return self.topology.names.get(link, f"link {link}")

    def _place_arm(self, q: Sequence[float] | np.ndarray) -> None:
        # One call for all six joints: a tenth of the cost of six resetJointState calls.
        p.resetJointStatesMultiDof(
            self.arm.body, self._joints, targetValues=[[v] for v in q], physicsClientId=self.cid
        )

    def _tcp_pose(self) -> np.ndarray:
        s = p.getLinkState(
            self.arm.body, self.arm.tcp_link, computeForwardKinematics=True, physicsClientId=self.cid
        )
        return _pose_to_matrix(s[4], s[5])

    def _refresh_obstacle_boxes(self) -> None:
        # Obstacles hold still while we check (no physics step runs inside preserved()).
        cid = self.cid
        self._obs_box: dict[int, Box] = {}
        for b in self.arm_obstacles:
            links = range(-1, p.getNumJoints(b, physicsClientId=cid))
            parts = [p.getAABB(b, link, physicsClientId=cid) for link in links]
            lo = tuple(float(min(part[0][i] for part in parts)) for i in range(3))
            hi = tuple(float(max(part[1][i] for part in parts)) for i in range(3))
            self._obs_box[b] = (lo, hi)

    def _contact(self, q: Sequence[float] | np.ndarray, explain: bool) -> str | None:
        self.checks += 1
        qa = [float(v) for v in q]  # plain floats: this runs thousands of times per plan
        if len(qa) != 6 or not all(math.isfinite(v) for v in qa):
            return f"configuration {qa} is not 6 finite joint angles"
        for i, v in enumerate(qa):
            if not _LO[i] <= v <= _HI[i]:
                if not explain:
                    return _HIT
                lo, hi = JOINT_LIMITS[i]
                return f"joint {i + 1} at {v:.3f} rad is outside its range [{lo:.3f}, {hi:.3f}] rad"
        self._place_arm(qa)
        cid, body, topo = self.cid, self.arm.body, self.topology
        # Broad phase on axis-aligned boxes, the exact distance query only where boxes (grown by the
        # margin) meet. Plain floats: for a few dozen tiny boxes numpy's call overhead costs more.
        boxes = {link: p.getAABB(body, link, physicsClientId=cid) for link in topo.box_links}
        m = self.margin
        for obs in self.arm_obstacles:
            obox = self._obs_box[obs]
            for link in topo.moving_links:
                if _apart(boxes[link], obox, m):
                    continue
                pts = p.getClosestPoints(body, obs, m, linkIndexA=link, physicsClientId=cid)
                if pts:
                    if not explain:
                        return _HIT
                    d = min(pt[8] for pt in pts)
                    return (
                        f"the arm's {self._link_name(link)} comes within {d:.3f} m of {self._name(obs)}"
                        f" (clearance {m:.3f} m)"
                    )
        sm = self.self_margin
        for a, b in topo.self_pairs:
            if _apart(boxes[a], boxes[b], sm):
                continue
            pts = p.getClosestPoints(body, body, sm, linkIndexA=a, linkIndexB=b, physicsClientId=cid)
            if pts:
                if not explain:
                    return _HIT
                return f"self-collision: the arm's {self._link_name(a)} touches its {self._link_name(b)}"
        if self.attached is not None:
            held = self.attached.body
            pos, orn = _matrix_to_pose(self._tcp_pose() @ self.attached.tcp_to_object)
            p.resetBasePositionAndOrientation(held, pos, orn, physicsClientId=cid)
            for obs in self.held_obstacles:
                pts = p.getClosestPoints(held, obs, m, physicsClientId=cid)
                if pts:
                    if not explain:
                        return _HIT
                    d = min(pt[8] for pt in pts)
                    return (
                        f"the held object {self._name(held)} comes within {d:.3f} m of {self._name(obs)}"
                        f" (clearance {m:.3f} m)"
                    )
            for rider, tcp_to_rider in self.attached.riders:
                pos, orn = _matrix_to_pose(self._tcp_pose() @ tcp_to_rider)
                p.resetBasePositionAndOrientation(rider, pos, orn, physicsClientId=cid)
                for obs in self.held_obstacles:
                    pts = p.getClosestPoints(rider, obs, m, physicsClientId=cid)
                    if pts:
                        if not explain:
                            return _HIT
                        return (
                            f"{self._name(rider)}, carried in {self._name(held)}, comes within "
                            f"{min(pt[8] for pt in pts):.3f} m of {self._name(obs)} (clearance {m:.3f} m)"
                        )
                if p.getClosestPoints(rider, body, sm, physicsClientId=cid):
                    if not explain:
                        return _HIT
                    return f"{self._name(rider)}, carried in {self._name(held)}, hits the arm"
            if self.held_vs_arm:
                for pt in p.getClosestPoints(held, body, sm, physicsClientId=cid):
                    link = pt[4]
                    if link in topo.gripper_links:
                        continue
                    if not explain:
                        return _HIT
                    return f"the held object {self._name(held)} hits the arm's {self._link_name(link)}"
        return None
