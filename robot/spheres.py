"""A cheaper collision check: the arm as spheres, obstacles as boxes, many configurations at once.

As VAMP and cuRobo do, each moving link is covered by a few spheres fixed in its DH frame, fitted
once to the link's collision geometry in pybullet (points every SAMPLE m over the faces of each
mesh's convex hull, which is what pybullet collides, and of each box): spheres centred on the
joint axes for the round housings there (a sphere beside an axis would sweep below it as the joint
turns), then slices along the rest's main axis, each sphere centred on the slice's centre line,
every sphere padded by PAD. An obstacle is its axis-aligned bounding box. A check is forward
kinematics (numpy, batched over N configurations) and sphere-to-box distances: no pybullet call.
Every sampled point lies inside a sphere and the boxes hold their bodies, so "free" here should be
free in pybullet too; `bench/motion_spheres.py` counts the verdicts against pybullet's on random
configurations and fails on a single false negative. Covered: arm and gripper links against
obstacles. Not covered (left to `robot.collision`): self-collision, a held object, and the
shoulder link (turned by the pan joint alone) against the table, whose height it never changes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from robot.kinematics import DH_A, DH_ALPHA, DH_D

if TYPE_CHECKING:
    from robot.arm import Arm

PAD = 0.005  # m added to each sphere: pybullet's collision margin, and the gaps between samples
SPACING = 0.06  # m: the length of a link's slice that one sphere holds
HOUSING = 0.075  # m: points this close to a joint axis are a housing's
HOUSING_STEP = 0.04  # m of axis per housing sphere
SAMPLE = 0.01  # m between the points sampled over a link's surface


@dataclass(frozen=True)
class SphereModel:
    """Spheres in DH frames: centre (S, 3) in frame `frame[s]` (1..6), radius (S,), pybullet link."""

    centres: np.ndarray
    radii: np.ndarray
    frame: np.ndarray
    link: np.ndarray


def dh_frames(Q: np.ndarray) -> np.ndarray:
    """(N, 6) joint configurations -> (N, 7, 4, 4): DH frames 0 (base) .. 6 (flange) in the base frame."""
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    n = len(Q)
    T = np.zeros((n, 7, 4, 4))
    T[:, 0] = np.eye(4)
    for i in range(6):
        c, s = np.cos(Q[:, i]), np.sin(Q[:, i])
        ca, sa = math.cos(DH_ALPHA[i]), math.sin(DH_ALPHA[i])
        A = np.zeros((n, 4, 4))
        A[:, 0, 0], A[:, 0, 1], A[:, 0, 2], A[:, 0, 3] = c, -s * ca, s * sa, DH_A[i] * c
        A[:, 1, 0], A[:, 1, 1], A[:, 1, 2], A[:, 1, 3] = s, c * ca, -c * sa, DH_A[i] * s
        A[:, 2, 1], A[:, 2, 2], A[:, 2, 3] = sa, ca, DH_D[i]
        A[:, 3, 3] = 1.0
        T[:, i + 1] = T[:, i] @ A
    return T


def _link_points(arm: Arm, link: int) -> np.ndarray:
    """World points on a link's collision geometry now: mesh vertices, box corners and face grids."""
    import pybullet as p

    cid = arm.client
    state = p.getLinkState(arm.body, link, computeForwardKinematics=True, physicsClientId=cid)
    inertial_pos, inertial_orn = state[0], state[1]
    out = []
    for k, shape in enumerate(p.getCollisionShapeData(arm.body, link, physicsClientId=cid)):
        geom, dims, local_pos, local_orn = shape[2], shape[3], shape[5], shape[6]
        if geom == p.GEOM_MESH:
            # getMeshData's vertices come with the collision origin applied, in the inertial frame
            # (checked against the link's AABB: within pybullet's collision margin).
            pos, orn = inertial_pos, inertial_orn
            _, verts = p.getMeshData(arm.body, link, collisionShapeIndex=k, physicsClientId=cid)
            local = np.asarray(verts, dtype=float) * np.asarray(dims, dtype=float)
        elif geom == p.GEOM_BOX:
            pos, orn = p.multiplyTransforms(inertial_pos, inertial_orn, local_pos, local_orn)
            g = np.linspace(-0.5, 0.5, 5)
            grid = np.array([[x, y, z] for x in g for y in g for z in g])
            local = grid[np.max(np.abs(grid), axis=1) >= 0.5] * np.asarray(dims, dtype=float)
        else:
            raise ValueError(f"link {link}: no sphere cover for pybullet geometry type {geom}")
        R = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        out.append(_hull_surface(local) @ R.T + np.asarray(pos))
    return np.concatenate(out) if out else np.zeros((0, 3))


def _hull_surface(points: np.ndarray, step: float = SAMPLE) -> np.ndarray:
    """Points every `step` m over the convex hull's faces: pybullet collides with a mesh's hull, whose
    long faces (an arm tube's) hold no vertex in their middle."""
    from scipy.spatial import ConvexHull

    hull = ConvexHull(points)
    out = [points[hull.vertices]]
    for tri in points[hull.simplices]:
        a, b, c = tri
        n = max(1, math.ceil(max(np.linalg.norm(b - a), np.linalg.norm(c - a), np.linalg.norm(c - b)) / step))
        iu, iv = np.meshgrid(np.arange(n + 1), np.arange(n + 1))
        keep = (iu + iv) <= n
        wu, wv = iu[keep] / n, iv[keep] / n
        out.append(a + np.outer(wu, b - a) + np.outer(wv, c - a))
    return np.concatenate(out)


def _axial(points: np.ndarray, pad: float, step: float) -> tuple[np.ndarray, np.ndarray]:
    """Slices `step` long along the points' main axis, each sphere centred in its slice's box in the
    principal frame: on a tube's centre line, never beside it."""
    mean = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - mean, full_matrices=False)
    local = (points - mean) @ vt.T
    lo, hi = float(local[:, 0].min()), float(local[:, 0].max())
    n = max(1, math.ceil((hi - lo) / step))
    edges = np.linspace(lo, hi, n + 1)
    centres, radii = [], []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        part = (local[:, 0] >= a - 1e-12) & (local[:, 0] <= b + 1e-12)
        if not part.any():
            continue
        box_lo, box_hi = local[part].min(axis=0), local[part].max(axis=0)
        centre = mean + ((box_lo + box_hi) / 2) @ vt
        centres.append(centre)
        radii.append(float(np.linalg.norm(points[part] - centre, axis=1).max()) + pad)
    return np.array(centres), np.array(radii)


def _housings(
    points: np.ndarray, axes: list[tuple[np.ndarray, np.ndarray]], pad: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Spheres centred on the joint axes for the points around them (a joint's round housing turns
    about its axis: a sphere off the axis would sweep below it); the points left over."""
    centres: list[np.ndarray] = []
    radii: list[float] = []
    left = np.ones(len(points), dtype=bool)
    for origin, u in axes:
        rel = points - origin
        along = rel @ u
        radial = np.linalg.norm(rel - np.outer(along, u), axis=1)
        near = left & (radial <= HOUSING)
        if not near.any():
            continue
        lo, hi = float(along[near].min()), float(along[near].max())
        n = max(1, math.ceil((hi - lo) / HOUSING_STEP))
        edges = np.linspace(lo, hi, n + 1)
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            part = near & (along >= a - 1e-12) & (along <= b + 1e-12)
            if not part.any():
                continue
            centre = origin + u * (a + b) / 2
            centres.append(centre)
            radii.append(float(np.linalg.norm(points[part] - centre, axis=1).max()) + pad)
        left &= ~near
    return np.array(centres).reshape(-1, 3), np.array(radii), points[left]


def build_model(
    arm: Arm, q: Sequence[float] | np.ndarray, pad: float = PAD, spacing: float = SPACING
) -> SphereModel:
    """Fit the spheres with the arm standing at `q` (set in pybullet by the caller)."""
    frames = dh_frames(np.asarray(q, dtype=float))[0]
    links = {
        link: i + 1 for i, link in enumerate(arm.arm_joints)
    }  # a joint's child link rides on DH frame i+1
    for link in arm.gripper_links:
        links[link] = 6
    centres, radii, frame, owner = [], [], [], []
    for link, f in sorted(links.items()):
        pts = _link_points(arm, link)
        if not len(pts):
            continue
        local = (pts - frames[f][:3, 3]) @ frames[f][:3, :3]  # into DH frame f
        # The joint axes at the link's ends, in frame f: joint f's (z of frame f-1), joint f+1's (z of f).
        prev = np.linalg.inv(frames[f]) @ frames[f - 1]
        axes = [(prev[:3, 3], prev[:3, 2])] + ([(np.zeros(3), np.array([0.0, 0.0, 1.0]))] if f < 6 else [])
        c, r, rest = _housings(local, axes, pad)
        c2, r2 = _axial(rest, pad, spacing) if len(rest) else (np.zeros((0, 3)), np.zeros(0))
        c, r = np.concatenate([c, c2]), np.concatenate([r, r2])
        centres.append(c)
        radii.append(r)
        frame += [f] * len(r)
        owner += [link] * len(r)
    return SphereModel(np.concatenate(centres), np.concatenate(radii), np.array(frame), np.array(owner))


def body_boxes(client: int, bodies: Sequence[int]) -> np.ndarray:
    """(B, 2, 3): the axis-aligned box of every link of every body (pybullet's AABBs)."""
    import pybullet as p

    out = []
    for body in bodies:
        for link in range(-1, p.getNumJoints(body, physicsClientId=client)):
            lo, hi = p.getAABB(body, link, physicsClientId=client)
            out.append((lo, hi))
    return np.asarray(out, dtype=float).reshape(-1, 2, 3)


class SphereChecker:
    """`valid(Q)`: which of N configurations keep every sphere `margin` clear of every box."""

    def __init__(
        self, model: SphereModel, boxes: np.ndarray, margin: float = 0.0, table: np.ndarray | None = None
    ):
        self.model = model
        self.boxes = np.asarray(boxes, dtype=float).reshape(-1, 2, 3)
        self.margin = margin
        # Spheres on DH frame 1 only turn about the base's z axis: against the table (the box
        # given as `table`) their height never changes, and the base's own mount meets it.
        self.table = None if table is None else np.asarray(table, dtype=float).reshape(2, 3)
        self.checks = 0
        self._groups = [
            (f, np.nonzero(model.frame == f)[0], model.centres[model.frame == f])
            for f in np.unique(model.frame)
        ]

    def centres(self, Q: np.ndarray) -> np.ndarray:
        """(N, S, 3): every sphere's centre in the base frame for each configuration."""
        T = dh_frames(Q)
        out = np.empty((len(T), len(self.model.radii), 3))
        for f, idx, local in self._groups:
            out[:, idx] = np.matmul(T[:, f, :3, :3], local.T).transpose(0, 2, 1) + T[:, f, None, :3, 3]
        return out

    def valid(self, Q: np.ndarray) -> np.ndarray:
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        self.checks += len(Q)
        c = self.centres(Q)  # (N, S, 3)
        r = self.model.radii + self.margin
        ok = np.ones(len(Q), dtype=bool)
        if len(self.boxes):
            ok &= ~_hits(c, r, self.boxes).any(axis=(1, 2))
        if self.table is not None:
            moving = self.model.frame > 1
            ok &= ~_hits(c[:, moving], r[moving], self.table[None]).any(axis=(1, 2))
        return ok


def _hits(c: np.ndarray, r: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """(N, S, B): sphere s of configuration n reaches into box b (float32: mm matter, not more)."""
    c32 = c.astype(np.float32)
    r2 = (r * r).astype(np.float32)
    out = np.empty((c.shape[0], c.shape[1], len(boxes)), dtype=bool)
    for b, (lo, hi) in enumerate(boxes.astype(np.float32)):
        d = np.maximum(lo - c32, 0.0) + np.maximum(c32 - hi, 0.0)  # per axis, one side at most is > 0
        out[:, :, b] = np.einsum("nsk,nsk->ns", d, d) < r2
    return out
