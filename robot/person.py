"""The demonstrating person's hand and forearm: a procedural articulated body in the cell.

The hand is one pybullet multibody: the palm is its base, four two-link fingers and a two-link
thumb hang on revolute joints, the wrist and forearm sit on a fixed joint (seen, never collided
with, so a reaching arm cannot sweep the table clear). An upper arm, a sleeve-coloured capsule
with no collision, is re-posed before every frame so that it runs from the elbow towards the
person's shoulder, out of view.

Palm frame: x from the wrist to the finger tips, y across the palm towards the thumb, z out of the
back of the hand (the palm faces -z). Finger joints turn about y, so a positive angle curls the
finger towards the palm.

The hand is kinematic: `Hand.drive(pose, velocity)` teleports the base to where the demonstration
wants it and gives it the path's velocity, so contacts with objects are real (a pushed object is
pushed by the fingers' velocity). The fingers are motors that follow `Hand.close(c)`, c in 0..1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet as p

from robot.objects import Part, collision_array, visual_array

# Skin tones from light to dark (sRGB 0..1); a look blends two neighbours.
SKIN_TONES = (
    (0.97, 0.82, 0.71),
    (0.92, 0.73, 0.60),
    (0.82, 0.60, 0.46),
    (0.66, 0.46, 0.32),
    (0.48, 0.32, 0.21),
    (0.33, 0.22, 0.15),
)
FINGER_CURL = (1.25, 1.35)  # rad at full closure: proximal, distal joint
THUMB_CURL = (0.75, 0.7)
FINGER_FORCE = 3.0  # N*m: stiff enough to hold a pose against gravity
PALM = (0.090, 0.085, 0.028)  # m: length (x), width (y), thickness (z) at size 1
FOREARM_LENGTH = 0.27
UPPER_ARM_LENGTH = 0.9  # drawn from the elbow towards the shoulder; its far end is out of view


@dataclass(frozen=True)
class HandLook:
    """How this person looks: skin and sleeve colour, hand size, how far the sleeve reaches."""

    skin: tuple[float, float, float] = SKIN_TONES[1]
    sleeve: tuple[float, float, float] = (0.2, 0.3, 0.6)
    size: float = 1.0  # scale of every length
    long_sleeve: bool = True  # the sleeve covers the forearm up to the wrist

    @staticmethod
    def draw(rng: np.random.Generator) -> HandLook:
        k = int(rng.integers(0, len(SKIN_TONES) - 1))
        w = float(rng.uniform())
        skin = tuple(
            float((1 - w) * a + w * b) for a, b in zip(SKIN_TONES[k], SKIN_TONES[k + 1], strict=True)
        )
        # Sleeves: any hue, from dull to saturated, never skin-like by accident often enough to matter.
        hue = float(rng.uniform())
        sat = float(rng.uniform(0.2, 0.9))
        val = float(rng.uniform(0.15, 0.9))
        sleeve = _hsv(hue, sat, val)
        return HandLook(skin, sleeve, float(rng.uniform(0.88, 1.12)), bool(rng.uniform() < 0.6))  # type: ignore[arg-type]


def _hsv(h: float, s: float, v: float) -> tuple[float, float, float]:
    i = int(h * 6) % 6
    f = h * 6 - int(h * 6)
    a, b, c = v * (1 - s), v * (1 - f * s), v * (1 - (1 - f) * s)
    return [(v, c, a), (b, v, a), (a, v, c), (a, b, v), (c, a, v), (v, a, b)][i]


@dataclass
class Hand:
    """Handles into the hand's bodies; lengths are already scaled by the look's size."""

    client: int
    body: int
    upper_arm: int
    look: HandLook
    finger_joints: tuple[int, ...]  # proximal, distal per finger, then the thumb's two
    curls: tuple[float, ...]  # full-closure angle per joint in finger_joints
    palm: tuple[float, float, float]
    finger_lengths: tuple[float, float]  # proximal, distal (m)
    elbow_in_palm: np.ndarray  # where the forearm ends, in the palm frame
    closure: float = 0.1

    @property
    def bodies(self) -> tuple[int, int]:
        return (self.body, self.upper_arm)

    @property
    def links(self) -> list[int]:
        return [-1, *range(p.getNumJoints(self.body, physicsClientId=self.client))]

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        pos, quat = p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        return np.array(pos), np.array(quat)

    def drive(
        self,
        pos: np.ndarray,
        quat: np.ndarray,
        lin_vel: np.ndarray | None = None,
        ang_vel: np.ndarray | None = None,
    ) -> None:
        """Put the palm at (pos, quat) moving with the given velocity (the path's, for contacts)."""
        p.resetBasePositionAndOrientation(self.body, list(pos), list(quat), physicsClientId=self.client)
        p.resetBaseVelocity(
            self.body,
            list(lin_vel if lin_vel is not None else (0.0, 0.0, 0.0)),
            list(ang_vel if ang_vel is not None else (0.0, 0.0, 0.0)),
            physicsClientId=self.client,
        )

    def close(self, closure: float, *, snap: bool = False) -> None:
        """Command the fingers to a closure (0 open, 1 a fist); `snap` teleports them there."""
        self.closure = float(np.clip(closure, 0.0, 1.0))
        if not self.finger_joints:  # frozen
            return
        targets = [self.closure * c for c in self.curls]
        if snap:
            for j, t in zip(self.finger_joints, targets, strict=True):
                p.resetJointState(self.body, j, t, 0.0, physicsClientId=self.client)
        p.setJointMotorControlArray(
            self.body,
            list(self.finger_joints),
            p.POSITION_CONTROL,
            targetPositions=targets,
            forces=[FINGER_FORCE] * len(targets),
            physicsClientId=self.client,
        )

    def freeze(self) -> None:
        """Make the hand one rigid body as it stands now: the same shapes, fingers fixed at their curl.

        A hand that only holds still (the person receiving what the robot hands over) need not
        pay for eleven jointed links and their motors in every physics step; one compound body with
        the same capsules where they are now costs a fraction of it. `close` does nothing afterwards.
        """
        c, old = self.client, self.body
        base_pos, base_quat = p.getBasePositionAndOrientation(old, physicsClientId=c)
        to_base = p.invertTransform(base_pos, base_quat)

        def in_base(link: int, local_pos: tuple[float, ...], local_quat: tuple[float, ...]) -> tuple:
            if link == -1:
                return tuple(local_pos), tuple(local_quat)
            state = p.getLinkState(old, link, computeForwardKinematics=True, physicsClientId=c)
            world = p.multiplyTransforms(state[4], state[5], local_pos, local_quat)
            return p.multiplyTransforms(*to_base, *world)

        shapes = [
            _part(shape[2], shape[3], *in_base(link, shape[5], shape[6]))
            for link in self.links
            for shape in p.getCollisionShapeData(old, link, physicsClientId=c)
        ]
        seen = p.getVisualShapeData(old, physicsClientId=c)
        looks = [_part(v[2], v[3], *in_base(v[1], v[5], v[6])) for v in seen]
        col = collision_array(c, shapes)
        vis = visual_array(c, looks, [list(v[7]) for v in seen])
        mass = sum(p.getDynamicsInfo(old, link, physicsClientId=c)[0] for link in self.links)
        self.body = p.createMultiBody(mass, col, vis, base_pos, base_quat, physicsClientId=c)
        p.changeDynamics(self.body, -1, lateralFriction=0.9, physicsClientId=c)
        p.removeBody(old, physicsClientId=c)
        self.finger_joints, self.curls = (), ()

    def finger_closure(self) -> float:
        """How closed the fingers are now (0..1), from the joint angles."""
        states = p.getJointStates(self.body, list(self.finger_joints), physicsClientId=self.client)
        return float(np.mean([s[0] / c for s, c in zip(states, self.curls, strict=True)]))

    def elbow(self) -> np.ndarray:
        pos, quat = self.pose()
        return pos + _rot(quat) @ self.elbow_in_palm

    def place_upper_arm(self, shoulder: np.ndarray) -> None:
        """Lay the upper arm from the elbow towards the shoulder (call before a frame is drawn)."""
        elbow = self.elbow()
        d = shoulder - elbow
        n = float(np.linalg.norm(d))
        d = d / n if n > 1e-6 else np.array([1.0, 0.0, 0.0])
        centre = elbow + d * (UPPER_ARM_LENGTH / 2)
        p.resetBasePositionAndOrientation(
            self.upper_arm, list(centre), list(_quat_z_to(d)), physicsClientId=self.client
        )

    def tip_offset(self, closure: float | None = None) -> np.ndarray:
        """The middle finger's tip in the palm frame at a closure (default: the commanded one)."""
        c = self.closure if closure is None else closure
        a1, a2 = c * FINGER_CURL[0], c * (FINGER_CURL[0] + FINGER_CURL[1])
        l1, l2 = self.finger_lengths
        x = self.palm[0] / 2 + l1 * math.cos(a1) + l2 * math.cos(a2)
        z = -l1 * math.sin(a1) - l2 * math.sin(a2)
        return np.array([x, 0.0, z])


def build_hand(client: int, look: HandLook, at: tuple[float, float, float] = (2.0, 0.0, 1.0)) -> Hand:
    """Create the hand, forearm and upper arm bodies (out of the way at `at`)."""
    s = look.size
    skin = [*look.skin, 1.0]
    sleeve = [*look.sleeve, 1.0]
    lx, ly, lz = (v * s for v in PALM)
    r_f = 0.0085 * s  # finger radius
    l1, l2 = 0.042 * s, 0.036 * s
    palm_col = p.createCollisionShape(
        p.GEOM_BOX, halfExtents=[lx / 2, ly / 2, lz / 2], physicsClientId=client
    )
    palm_vis = p.createVisualShape(
        p.GEOM_BOX, halfExtents=[lx / 2, ly / 2, lz / 2], rgbaColor=skin, physicsClientId=client
    )
    along_x = p.getQuaternionFromEuler((0.0, math.pi / 2, 0.0))  # a capsule's axis is z: turn it onto x

    def phalanx(length: float, radius: float) -> tuple[int, int]:
        col = p.createCollisionShape(
            p.GEOM_CAPSULE,
            radius=radius,
            height=length,
            collisionFramePosition=[length / 2, 0, 0],
            collisionFrameOrientation=along_x,
            physicsClientId=client,
        )
        vis = p.createVisualShape(
            p.GEOM_CAPSULE,
            radius=radius,
            length=length,
            rgbaColor=skin,
            visualFramePosition=[length / 2, 0, 0],
            visualFrameOrientation=along_x,
            physicsClientId=client,
        )
        return col, vis

    cols, viss, poss, orns, parents, types, axes, masses = [], [], [], [], [], [], [], []

    def add(col: int, vis: int, pos: list[float], orn: tuple[float, ...], parent: int, kind: int) -> int:
        cols.append(col)
        viss.append(vis)
        poss.append(pos)
        orns.append(orn)
        parents.append(parent)
        types.append(kind)
        axes.append([0.0, 1.0, 0.0])
        masses.append(0.02)
        return len(cols)  # this link's index (1-based in parents' numbering: link i has index i-1)

    # Forearm (with wrist and sleeve): a fixed link at the back of the palm, seen, never collided with.
    fore_len = FOREARM_LENGTH * s
    r_w, r_a = 0.026 * s, 0.031 * s
    sleeve_len = fore_len * (0.85 if look.long_sleeve else 0.25)
    shapes = [
        (p.GEOM_CAPSULE, r_w, 0.05 * s, [-0.025 * s, 0, 0], skin),
        (p.GEOM_CAPSULE, r_a, fore_len - 0.04 * s, [-(fore_len + 0.04 * s) / 2, 0, 0], skin),
        (p.GEOM_CYLINDER, r_a + 0.007, sleeve_len, [-fore_len + sleeve_len / 2, 0, 0], sleeve),
    ]
    fore_vis = p.createVisualShapeArray(
        shapeTypes=[t for t, *_ in shapes],
        radii=[r for _, r, *_ in shapes],
        lengths=[h for _, _, h, *_ in shapes],
        halfExtents=[[0, 0, 0]] * len(shapes),
        visualFramePositions=[pos for *_, pos, _ in shapes],
        visualFrameOrientations=[along_x] * len(shapes),
        rgbaColors=[c for *_, c in shapes],
        physicsClientId=client,
    )
    add(-1, fore_vis, [-lx / 2, 0.0, 0.004 * s], (0, 0, 0, 1), 0, p.JOINT_FIXED)
    joints: list[int] = []
    curls: list[float] = []
    for k, dy in enumerate((0.031, 0.0105, -0.0105, -0.031)):  # index (thumb side) to little finger
        shrink = (1.0, 1.08, 1.0, 0.82)[k]
        col, vis = phalanx(l1 * shrink, r_f)
        prox = add(col, vis, [lx / 2, dy * s, -0.004 * s], (0, 0, 0, 1), 0, p.JOINT_REVOLUTE)
        joints.append(prox - 1)
        curls.append(FINGER_CURL[0])
        col, vis = phalanx(l2 * shrink, r_f * 0.92)
        dist = add(col, vis, [l1 * shrink, 0.0, 0.0], (0, 0, 0, 1), prox, p.JOINT_REVOLUTE)
        joints.append(dist - 1)
        curls.append(FINGER_CURL[1])
    # The thumb leaves the palm's thumb side near the wrist, pointing forward, outward and down.
    thumb_orn = p.getQuaternionFromEuler((0.0, 0.3, 0.8))
    col, vis = phalanx(0.040 * s, r_f * 1.12)
    t1 = add(col, vis, [-0.012 * s, ly / 2 - 0.004 * s, -0.006 * s], thumb_orn, 0, p.JOINT_REVOLUTE)
    axes[-1] = [0.0, 0.45, -1.0]  # curls towards the fingers and the palm
    joints.append(t1 - 1)
    curls.append(THUMB_CURL[0])
    col, vis = phalanx(0.032 * s, r_f * 1.02)
    t2 = add(col, vis, [0.040 * s, 0.0, 0.0], (0, 0, 0, 1), t1, p.JOINT_REVOLUTE)
    axes[-1] = [0.0, 0.45, -1.0]
    joints.append(t2 - 1)
    curls.append(THUMB_CURL[1])
    body = p.createMultiBody(
        0.4,
        palm_col,
        palm_vis,
        basePosition=at,
        linkMasses=masses,
        linkCollisionShapeIndices=cols,
        linkVisualShapeIndices=viss,
        linkPositions=poss,
        linkOrientations=orns,
        linkInertialFramePositions=[[0, 0, 0]] * len(cols),
        linkInertialFrameOrientations=[[0, 0, 0, 1]] * len(cols),
        linkParentIndices=parents,
        linkJointTypes=types,
        linkJointAxis=axes,
        physicsClientId=client,
    )
    for link in [-1, *range(len(cols))]:
        p.changeDynamics(
            body, link, lateralFriction=0.9, linearDamping=0.0, angularDamping=0.0, physicsClientId=client
        )
    p.setGravity(0, 0, -9.81, physicsClientId=client)
    upper_vis = p.createVisualShape(
        p.GEOM_CAPSULE, radius=0.042 * s, length=UPPER_ARM_LENGTH, rgbaColor=sleeve, physicsClientId=client
    )
    upper = p.createMultiBody(
        0.0, -1, upper_vis, basePosition=(at[0] + 0.5, at[1], at[2]), physicsClientId=client
    )
    hand = Hand(
        client,
        body,
        upper,
        look,
        tuple(joints),
        tuple(curls),
        (lx, ly, lz),
        (l1, l2),
        np.array([-lx / 2 - fore_len, 0.0, 0.004 * s]),
    )
    hand.close(0.1, snap=True)
    return hand


def _part(geom: int, dims: tuple[float, ...], pos: tuple, orn: tuple) -> Part:
    """One shape as get{Collision,Visual}ShapeData reports it, as robot.objects builds shapes from."""
    if geom == p.GEOM_BOX:
        return (geom, {"halfExtents": [d / 2 for d in dims[:3]]}, pos, orn)
    return (geom, {"radius": dims[1], "height": dims[0]}, pos, orn)  # capsule, cylinder: length, radius


def _rot(quat: np.ndarray | tuple[float, ...]) -> np.ndarray:
    return np.array(p.getMatrixFromQuaternion(list(quat))).reshape(3, 3)


def _quat_z_to(d: np.ndarray) -> np.ndarray:
    """A quaternion turning the z axis onto the unit vector d."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, d)
    s = float(np.linalg.norm(axis))
    c = float(np.dot(z, d))
    if s < 1e-9:
        return np.array([0.0, 0.0, 0.0, 1.0]) if c > 0 else np.array([1.0, 0.0, 0.0, 0.0])
    angle = math.atan2(s, c)
    axis = axis / s
    return np.array([*(axis * math.sin(angle / 2)), math.cos(angle / 2)])
