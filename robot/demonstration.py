"""A person demonstrates a script in the cell: a timed hand trajectory, physics, frames and labels.

`run_demonstration(specs, steps, seed=...)` builds the cell (the arm parked, the objects placed),
adds the person's hand (robot.person), turns each script step into hand motion segments planned
from the live physics state, steps physics at 240 Hz and grabs a frame every 1/fps s. The hand is
kinematic; what it moves is physics: a held object rides on a fixed constraint, a pushed object is
pushed by the fingers' contact, a tilted open bottle's content spheres fall out, a turned cap
turns on its revolute joint (its motor follows the wrist's turn while the fingers grip it).

Labels come from the physics state at each frame, by DESIGN.md's boundaries: `idle` while no
pixel of the person is in the frame (segmentation buffer); `pick` from the closing of the fingers
(the hand within 2 cm) until the object is 3 cm clear of what it stood on; `place` from the start
of the final descent until the hand has opened and risen 3 cm; `push` from the first to the last
frame of the step with the hand touching the object while it moves; `tilt` while the held vessel
is more than 15 deg from upright; `rotate` from the first grip on the cap until the hand, done
turning and carrying the cap off the neck, has risen 3 cm; `move` for
every other frame with the hand in view. Hesitations keep the label of what they interrupt.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pybullet as p

from robot.arm import CAMERA_CLEAR_Q, hold_arm, set_arm_config
from robot.errors import RobotError, RobotInputError
from robot.objects import ObjectSpec, SimObject, bottle_geometry, cap_angle
from robot.person import Hand, HandLook, build_hand
from robot.person_scene import (
    CAMERA_NAMES,
    CAMERAS,
    Lighting,
    Sweep,
    draw_table_colour,
    jittered_camera,
    place_objects,
)
from robot.scenes import ObjectPose
from robot.skills.packing import Item, Rect, free_spot
from robot.success import in_heap
from robot.world import PHYSICS_HZ, Camera, World, make_world

PRIMITIVES = ("idle", "move", "pick", "place", "push", "tilt", "rotate")
ARITY = {"idle": 0, "move": 0, "pick": 1, "place": 2, "push": 2, "tilt": 2, "rotate": 1}
TABLE = "table"
CONTENT_PIECES = 6
TILT_LABEL = math.radians(15.0)
CLEAR = 0.03  # m: a pick ends when the object is this far clear; a place when the hand rose this much
# Folded back behind its base: out of the work area and of the front camera, still in the cell.
PARK_Q = CAMERA_CLEAR_Q
DT = 1.0 / PHYSICS_HZ


class ScriptError(RobotInputError, ValueError):
    """A script the person cannot demonstrate; `index` is the step at fault (None: the whole script)."""

    def __init__(self, index: int | None, message: str, hint: str | None = None) -> None:
        super().__init__(message)
        self.index = index
        self.message = message
        self.hint = hint


class DemonstrationError(RobotError, RuntimeError):
    """The rendered video does not show the script (an object slipped, a push missed)."""


@dataclass(frozen=True)
class DemoStep:
    """`pick banana` is DemoStep("pick", ("banana",)); `idle` is DemoStep("idle")."""

    action: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return " ".join((self.action, *self.args))


@dataclass
class FrameRecord:
    """What the physics state was when a frame was taken (for labels and for tests)."""

    time: float
    step: int
    person_pixels: int
    label: str
    push_contact: bool = False
    positions: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    cap_angles: dict[str, float] = field(default_factory=dict)
    content_out: dict[str, int] = field(default_factory=dict)
    tilt_deg: float = 0.0
    gap: float | None = None  # m between the hand and the object the step acts on (None: no object)
    caps_off: dict[str, tuple[float, float, float]] = field(default_factory=dict)  # bottle: its cap's place


@dataclass
class DemoResult:
    frames: list[np.ndarray]
    labels: list[str]
    records: list[FrameRecord]
    fps: int
    camera: str
    camera_pose: Camera
    scene: list[ObjectPose]
    look: HandLook
    lighting: Lighting
    sim_seconds: float
    wall_seconds: float

    @property
    def key_primitives(self) -> list[str]:
        return collapse(self.labels)


def collapse(labels: Sequence[str]) -> list[str]:
    out: list[str] = []
    for label in labels:
        if not out or out[-1] != label:
            out.append(label)
    return out


def expected_primitives(steps: Sequence[DemoStep]) -> list[str]:
    """The label sequence a video of these steps shows (repeated moves and idles are one)."""
    return collapse([s.action for s in steps])


# --- script check ----------------------------------------------------------------------------


def check_script(steps: Sequence[DemoStep], specs: Sequence[ObjectSpec]) -> None:
    """Refuse a script the hand cannot act out, naming the step (ScriptError)."""
    by_name = {s.name: s for s in specs}
    if not steps:
        raise ScriptError(None, "the script has no steps", "write e.g. `steps: [idle, move, pick banana]`")
    held: str | None = None
    capless: set[str] = set()
    for i, step in enumerate(steps):
        if step.action not in ARITY:
            raise ScriptError(i, f"unknown primitive {step.action!r}", f"use one of: {', '.join(PRIMITIVES)}")
        if len(step.args) != ARITY[step.action]:
            n = ARITY[step.action]
            example = {0: step.action, 1: f"{step.action} banana", 2: f"{step.action} banana plastic-box"}[n]
            raise ScriptError(
                i, f"{step.action} takes {n} object(s), got {len(step.args)}", f"write `{example}`"
            )
        for k, name in enumerate(step.args):
            if name == TABLE and k == 1:
                continue
            if name not in by_name:
                raise ScriptError(
                    i,
                    f"{name!r} is not on the table",
                    f"add it to `objects:` or use one of: {', '.join(by_name)}",
                )
        prev = steps[i - 1].action if i else None
        if step.action not in ("idle", "move") and prev != "move":
            raise ScriptError(
                i,
                f"`{step}` must follow a `move` (the hand travels to what it acts on)",
                f"insert `move` before `{step}`",
            )
        if step.action == "idle" and prev not in (None, "move", "idle"):
            raise ScriptError(i, "the hand must leave before an `idle`", "insert `move` before `idle`")
        a = step.args
        if step.action == "pick":
            if held is not None:
                raise ScriptError(i, f"the hand already holds {held}", f"place {held} first")
            if by_name[a[0]].shape == "zone":
                raise ScriptError(i, f"{a[0]} is a mark on the table, not a thing to pick", None)
            held = a[0]
        elif step.action in ("place", "tilt"):
            if held != a[0]:
                what = f"holds {held}" if held else "holds nothing"
                raise ScriptError(i, f"`{step}` needs {a[0]} in the hand, which {what}", f"pick {a[0]} first")
            if a[1] == a[0]:
                raise ScriptError(i, f"{a[0]} cannot go into itself", None)
            if step.action == "place":
                held = None
            else:
                if by_name[a[0]].shape != "bottle":
                    raise ScriptError(i, f"only a bottle is tilted to pour; {a[0]} is not one", None)
                if a[1] == TABLE:
                    raise ScriptError(i, "pour into a container, not onto the table", "name the container")
        elif step.action in ("push", "rotate"):
            if held is not None:
                raise ScriptError(i, f"`{step}` needs a free hand, which holds {held}", f"place {held} first")
            if by_name[a[0]].shape == "zone":
                raise ScriptError(i, f"{a[0]} is a mark on the table; it cannot be moved", None)
            if step.action == "push" and a[1] == a[0]:
                raise ScriptError(i, f"{a[0]} cannot be pushed to itself", None)
            if step.action == "rotate":
                if by_name[a[0]].shape != "bottle":
                    raise ScriptError(i, f"only a bottle's cap turns; {a[0]} is not a bottle", None)
                if a[0] in capless:
                    raise ScriptError(i, f"{a[0]}'s cap is already off", None)
                if any(s.action == "tilt" and s.args[0] == a[0] for s in steps[i + 1 :]):
                    capless.add(a[0])


def bottle_setup(steps: Sequence[DemoStep]) -> dict[str, dict[str, object]]:
    """Spawn options: a tilted bottle holds content; it starts open unless it is rotated first."""
    out: dict[str, dict[str, object]] = {}
    for i, step in enumerate(steps):
        if step.action == "tilt" and step.args[0] not in out:
            rotated = any(s.action == "rotate" and s.args[0] == step.args[0] for s in steps[:i])
            out[step.args[0]] = {"open_bottle": not rotated, "content": CONTENT_PIECES}
    return out


# --- small geometry --------------------------------------------------------------------------


def quat_from_matrix(R: np.ndarray) -> np.ndarray:
    """xyzw quaternion of a rotation matrix."""
    t = float(np.trace(R))
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = math.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k]) * 2
        q = [0.0, 0.0, 0.0, (R[k, j] - R[j, k]) / s]
        q[i] = 0.25 * s
        q[j] = (R[j, i] + R[i, j]) / s
        q[k] = (R[k, i] + R[i, k]) / s
    v = np.array(q)
    return v / np.linalg.norm(v)


def rot(quat: np.ndarray | Sequence[float]) -> np.ndarray:
    return np.array(p.getMatrixFromQuaternion(list(quat))).reshape(3, 3)


def qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    )


def qinv(q: np.ndarray) -> np.ndarray:
    return np.array([-q[0], -q[1], -q[2], q[3]])


def slerp(a: np.ndarray, b: np.ndarray, u: float) -> np.ndarray:
    d = float(np.dot(a, b))
    if d < 0:
        b, d = -b, -d
    if d > 0.9995:
        q = a + u * (b - a)
        return q / np.linalg.norm(q)
    th = math.acos(d)
    return (math.sin((1 - u) * th) * a + math.sin(u * th) * b) / math.sin(th)


def axis_angle_quat(axis: Sequence[float] | np.ndarray, angle: float) -> np.ndarray:
    ax = np.asarray(axis, dtype=float)
    ax = ax / np.linalg.norm(ax)
    return np.array([*(ax * math.sin(angle / 2)), math.cos(angle / 2)])


def min_jerk(u: float) -> float:
    return u * u * u * (10 - 15 * u + 6 * u * u)


def palm_down(yaw: float, pitch: float) -> np.ndarray:
    """Fingers pointing along `yaw`, tipped down by `pitch`, palm facing the table."""
    x = np.array([math.cos(yaw) * math.cos(pitch), math.sin(yaw) * math.cos(pitch), -math.sin(pitch)])
    y = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
    z = np.cross(x, y)
    return quat_from_matrix(np.column_stack([x, y, z]))


def thumb_up(yaw: float, pitch: float = 0.0) -> np.ndarray:
    """Fingers pointing along `yaw` (tipped down by `pitch`), thumb up, palm facing to the left."""
    x = np.array([math.cos(yaw) * math.cos(pitch), math.sin(yaw) * math.cos(pitch), -math.sin(pitch)])
    y0 = np.array([0.0, 0.0, 1.0])
    y = y0 - x * float(np.dot(x, y0))
    y /= np.linalg.norm(y)
    z = np.cross(x, y)
    return quat_from_matrix(np.column_stack([x, y, z]))


Pose = tuple[np.ndarray, np.ndarray]


@dataclass
class Segment:
    """Hand motion over `duration` s: pose(u) for u in 0..1 (time-warped by minimum jerk)."""

    duration: float
    pose: Callable[[float], Pose]
    closure: tuple[float, float] | None = None  # from, to
    on_start: Callable[[], None] | None = None
    on_end: Callable[[], None] | None = None
    smooth: bool = True


def line(a: Pose, b: Pose) -> Callable[[float], Pose]:
    (p0, q0), (p1, q1) = a, b
    return lambda u: (p0 + (p1 - p0) * u, slerp(q0, q1, u))


# --- the run ---------------------------------------------------------------------------------


@dataclass
class Held:
    name: str
    constraint: int
    hand_to_obj: tuple[np.ndarray, np.ndarray]  # object pose in the palm frame


class _Run:
    def __init__(
        self,
        world: World,
        hand: Hand,
        objects: dict[str, SimObject],
        camera: Camera,
        lighting: Lighting,
        fps: int,
        rng: np.random.Generator,
        shoulder: np.ndarray,
        park: np.ndarray,
        speed: float,
    ) -> None:
        self.world, self.hand, self.objects = world, hand, objects
        self.client = world.client
        self.camera, self.lighting, self.fps, self.rng = camera, lighting, fps, rng
        self.view, self.proj = camera.matrices()
        self.shoulder, self.park, self.speed = shoulder, park, speed
        self.pos, self.quat = park.copy(), palm_down(math.pi, math.radians(25))
        self.closure = 0.1
        self.steps = 0
        self.frames: list[np.ndarray] = []
        self.records: list[FrameRecord] = []
        self.step_index = 0
        self.push_target: str | None = None
        self.acting_on: str | None = None  # the object of the step under way
        self.active: str | None = None
        self.until: Callable[[], bool] | None = None
        self.held: Held | None = None
        self.cap_drive: tuple[SimObject, float, float] | None = None  # bottle, cap angle, wrist yaw at grip
        self.loose_caps: list[int] = []  # constraints carrying a cap that came off in the hand
        self.caps_off: dict[str, int] = {}  # bottle: the body its cap became
        self.hand.drive(self.pos, self.quat)

    # physics and frames

    def run(self, seg: Segment) -> None:
        if seg.on_start:
            seg.on_start()
        n = max(1, int(round(seg.duration * PHYSICS_HZ)))
        warp = min_jerk if seg.smooth else (lambda u: u)
        for k in range(n):
            u0, u1 = warp(k / n), warp((k + 1) / n)
            p0, q0 = seg.pose(u0)
            p1, q1 = seg.pose(u1)
            dq = qmul(q1, qinv(q0))
            if dq[3] < 0:
                dq = -dq
            angle = 2 * math.acos(min(1.0, float(dq[3])))
            s = math.sqrt(max(1e-12, 1 - float(dq[3]) ** 2))
            omega = dq[:3] / s * angle / DT if angle > 1e-9 else np.zeros(3)
            if self._frame_due():
                self._capture()
            self.hand.drive(p0, q0, (p1 - p0) / DT, omega)
            if seg.closure is not None:
                c0, c1 = seg.closure
                self.hand.close(c0 + (c1 - c0) * u1)
            if self.cap_drive is not None:
                self._turn_cap(q0)
            p.stepSimulation(physicsClientId=self.client)
            self.steps += 1
            self.world.steps += 1
        self.pos, self.quat = seg.pose(1.0)
        self.hand.drive(self.pos, self.quat)
        if seg.closure is not None:
            self.closure = seg.closure[1]
        if seg.on_end:
            seg.on_end()

    def _frame_due(self) -> bool:
        return self.steps >= int(round(len(self.frames) * PHYSICS_HZ / self.fps))

    def _capture(self) -> None:
        self.hand.place_upper_arm(self.shoulder)
        cam = self.camera
        _, _, rgba, _, seg = p.getCameraImage(
            cam.width,
            cam.height,
            self.view,
            self.proj,
            renderer=p.ER_TINY_RENDERER,
            physicsClientId=self.client,
            **self.lighting.camera_kwargs(),  # type: ignore[arg-type]
        )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(cam.height, cam.width, 4)[:, :, :3].copy()
        seg = np.asarray(seg).reshape(cam.height, cam.width)
        pixels = int(np.count_nonzero((seg == self.hand.body) | (seg == self.hand.upper_arm)))
        if self.active is not None and self.until is not None and self.until():
            self.active, self.until = None, None
        label = self.active or ("tilt" if self._held_tilt() > TILT_LABEL else "move")
        contact = False
        if self.push_target is not None:
            obj = self.objects[self.push_target]
            touching = bool(p.getContactPoints(self.hand.body, obj.body, physicsClientId=self.client))
            speed = np.linalg.norm(p.getBaseVelocity(obj.body, physicsClientId=self.client)[0])
            contact = touching and bool(speed > 0.015)
        self.frames.append(rgb)
        self.records.append(
            FrameRecord(
                self.steps * DT,
                self.step_index,
                pixels,
                label if pixels else "idle",
                contact,
                {n: self._position(n) for n in self.objects},
                {n: cap_angle(self.client, o) for n, o in self.objects.items() if o.cap_joint is not None},
                {n: self._content_out(o) for n, o in self.objects.items() if o.content},
                math.degrees(self._held_tilt()),
                self._gap(),
                {n: self._body_position(cap) for n, cap in self.caps_off.items()},
            )
        )

    def _gap(self) -> float | None:
        if self.acting_on is None or self.acting_on not in self.objects:
            return None
        points = p.getClosestPoints(
            self.hand.body, self.objects[self.acting_on].body, 0.5, physicsClientId=self.client
        )
        return min((float(c[8]) for c in points), default=0.5)

    def _position(self, name: str) -> tuple[float, float, float]:
        return self._body_position(self.objects[name].body)

    def _body_position(self, body: int) -> tuple[float, float, float]:
        pos = p.getBasePositionAndOrientation(body, physicsClientId=self.client)[0]
        return (float(pos[0]), float(pos[1]), float(pos[2]))

    def _content_out(self, obj: SimObject) -> int:
        """Content spheres no longer inside the bottle (outside its radius around the axis, or below it)."""
        pos, quat = p.getBasePositionAndOrientation(obj.body, physicsClientId=self.client)
        R, g = rot(quat), bottle_geometry(obj.spec)
        out = 0
        for sphere in obj.content:
            s = np.array(p.getBasePositionAndOrientation(sphere, physicsClientId=self.client)[0])
            local = R.T @ (s - np.array(pos))
            if math.hypot(local[0], local[1]) > g.radius + 0.005 or not (-0.01 < local[2] < g.height + 0.01):
                out += 1
        return out

    def _held_tilt(self) -> float:
        if self.held is None or self.objects[self.held.name].spec.shape != "bottle":
            return 0.0
        quat = p.getBasePositionAndOrientation(
            self.objects[self.held.name].body, physicsClientId=self.client
        )[1]
        return math.acos(float(np.clip(rot(quat)[2, 2], -1.0, 1.0)))

    def settle_frames(self, seconds: float) -> None:
        """Hold still (hand where it is) for `seconds`: an idle wait out of view, or a pause."""
        self.run(Segment(seconds, lambda u: (self.pos.copy(), self.quat.copy())))

    # holding

    def collide(self, name: str, enable: bool) -> None:
        obj = self.objects[name]
        n_obj = p.getNumJoints(obj.body, physicsClientId=self.client)
        for a in self.hand.links:
            for b in range(-1, n_obj):
                p.setCollisionFilterPair(
                    self.hand.body, obj.body, a, b, int(enable), physicsClientId=self.client
                )
            for sphere in obj.content:  # fingers that sink into a bottle's wall must not dam its content
                p.setCollisionFilterPair(
                    self.hand.body, sphere, a, -1, int(enable), physicsClientId=self.client
                )

    def attach(self, name: str) -> None:
        obj = self.objects[name]
        hp, hq = self.hand.pose()
        op, oq = p.getBasePositionAndOrientation(obj.body, physicsClientId=self.client)
        ip, iq = p.invertTransform(hp.tolist(), hq.tolist())
        rp, rq = p.multiplyTransforms(ip, iq, op, oq)
        cid = p.createConstraint(
            self.hand.body,
            -1,
            obj.body,
            -1,
            p.JOINT_FIXED,
            [0, 0, 0],
            rp,
            [0, 0, 0],
            rq,
            physicsClientId=self.client,
        )
        p.changeConstraint(cid, maxForce=200.0, physicsClientId=self.client)
        self.held = Held(name, cid, (np.array(rp), np.array(rq)))

    def detach(self) -> None:
        if self.held is not None:
            p.removeConstraint(self.held.constraint, physicsClientId=self.client)
            self.held = None

    def hand_for_object(self, pos: np.ndarray, quat: np.ndarray) -> Pose:
        """The palm pose that puts the held object at (pos, quat)."""
        assert self.held is not None
        rp, rq = self.held.hand_to_obj
        ip, iq = p.invertTransform(rp.tolist(), rq.tolist())
        hp, hq = p.multiplyTransforms(pos.tolist(), quat.tolist(), ip, iq)
        return np.array(hp), np.array(hq)

    def object_pose(self, name: str) -> Pose:
        pos, quat = p.getBasePositionAndOrientation(self.objects[name].body, physicsClientId=self.client)
        return np.array(pos), np.array(quat)

    def aabb(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        obj = self.objects[name]
        lo = np.full(3, np.inf)
        hi = np.full(3, -np.inf)
        for link in range(-1, p.getNumJoints(obj.body, physicsClientId=self.client)):
            a, b = p.getAABB(obj.body, link, physicsClientId=self.client)
            lo, hi = np.minimum(lo, a), np.maximum(hi, b)
        return lo, hi

    # the cap

    def _turn_cap(self, quat: np.ndarray) -> None:
        assert self.cap_drive is not None
        bottle, angle0, yaw0 = self.cap_drive
        yaw = _yaw_of(quat)
        target = angle0 + _wrap(yaw - yaw0)
        p.setJointMotorControl2(
            bottle.body,
            bottle.cap_joint,
            p.POSITION_CONTROL,
            targetPosition=target,
            force=0.5,
            physicsClientId=self.client,
        )

    def grip_cap(self, name: str) -> None:
        obj = self.objects[name]
        self.cap_drive = (obj, cap_angle(self.client, obj), _yaw_of(self.hand.pose()[1]))

    def release_cap(self) -> None:
        if self.cap_drive is None:
            return
        bottle = self.cap_drive[0]
        from robot.objects import CAP_FRICTION_TORQUE

        p.setJointMotorControl2(
            bottle.body,
            bottle.cap_joint,
            p.VELOCITY_CONTROL,
            targetVelocity=0.0,
            force=CAP_FRICTION_TORQUE,
            physicsClientId=self.client,
        )
        self.cap_drive = None


def _yaw_of(quat: np.ndarray) -> float:
    R = rot(quat)
    return math.atan2(R[1, 0], R[0, 0])


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


# --- the planner: script steps -> segments ---------------------------------------------------


class _Person:
    """Plans each step's hand motion from the live state, and runs it."""

    def __init__(
        self,
        run: _Run,
        specs: Mapping[str, ObjectSpec],
        steps: Sequence[DemoStep],
        sweeps: Mapping[str, Sweep],
        rng: np.random.Generator,
    ) -> None:
        self.r, self.specs, self.steps, self.sweeps, self.rng = run, specs, steps, sweeps, rng
        self.grasp_closure = 0.6
        self.plan_for = 0  # the step whose poses are being planned (a move plans for the next step)
        self.cache: dict[tuple[object, ...], object] = {}

    def perform(self) -> None:
        for i, step in enumerate(self.steps):
            self.r.step_index = i
            self.r.acting_on = step.args[0] if step.args else None
            self.plan_for = i
            nxt = self.steps[i + 1] if i + 1 < len(self.steps) else None
            getattr(self, f"do_{step.action}")(step, nxt, i)

    def once(self, key: tuple[object, ...], make: Callable[[], object]) -> object:
        """A planned value computed once per step (a move plans what the next step then does)."""
        full = (*key, self.plan_for)
        if full not in self.cache:
            self.cache[full] = make()
        return self.cache[full]

    # timing

    def dur(self, distance: float, minimum: float = 0.25) -> float:
        speed = self.r.speed * float(self.rng.uniform(0.8, 1.2))
        if self.r.held is not None and self.r.objects[self.r.held.name].content:
            speed *= 0.6  # a full bottle is carried gently (its content stays inside)
        return max(minimum, distance / speed + 0.1)

    def go(
        self,
        target: Pose,
        *,
        closure: float | None = None,
        minimum: float = 0.25,
        on_start: Callable[[], None] | None = None,
        on_end: Callable[[], None] | None = None,
        duration: float | None = None,
    ) -> None:
        start = (self.r.pos.copy(), self.r.quat.copy())
        d = float(np.linalg.norm(target[0] - start[0]))
        c = None if closure is None else (self.r.closure, closure)
        self.r.run(Segment(duration or self.dur(d, minimum), line(start, target), c, on_start, on_end))

    def pause(self, lo: float = 0.25, hi: float = 0.7) -> None:
        """A hesitation: the hand stops, drifting by a few millimetres."""
        p0, q0 = self.r.pos.copy(), self.r.quat.copy()
        drift = self.rng.uniform(-0.006, 0.006, 3)
        self.r.run(
            Segment(float(self.rng.uniform(lo, hi)), lambda u: (p0 + drift * math.sin(math.pi * u), q0))
        )

    # where things are

    def top_of_scene(self, without: str | None = None) -> float:
        tops = [
            self.r.aabb(n)[1][2] for n, o in self.r.objects.items() if n != without and o.spec.shape != "zone"
        ]
        return max(tops, default=0.0)

    def travel_height(self) -> float:
        held = self.r.held.name if self.r.held else None
        below = 0.09
        if held:
            below = max(below, self.r.pos[2] - self.r.aabb(held)[0][2] + 0.03)
        return max(0.20, self.top_of_scene(held) + 0.05 + below)

    def travel(self, target: Pose, *, via_pause: bool = False, closure: float | None = None) -> None:
        """Up to a safe height, across (through a random bend), down to `target`."""
        z = max(self.travel_height(), target[0][2])
        if self.r.pos[2] < z - 0.01:
            up = self.r.pos.copy()
            up[2] = z
            self.go((up, slerp(self.r.quat, target[1], 0.25)), minimum=0.3)
        a = self.r.pos.copy()
        b = target[0].copy()
        b[2] = max(z, target[0][2])
        mid = 0.5 * (a + b)
        across = b[:2] - a[:2]
        if np.linalg.norm(across) > 0.1:
            normal = np.array([-across[1], across[0]]) / np.linalg.norm(across)
            mid[:2] += normal * float(self.rng.uniform(-0.08, 0.08))
            mid[2] += float(self.rng.uniform(0.0, 0.06))
            self.go((mid, slerp(self.r.quat, target[1], 0.6)), closure=closure)
            if via_pause:
                self.pause()
        self.go((b, target[1]), closure=closure)
        if np.linalg.norm(b - target[0]) > 1e-4:
            self.go(target, minimum=0.3)

    # approach poses (palm frame at the palm's centre)

    def yaw_towards_person(self, long_axis: float) -> float:
        """A yaw across an object's long axis, with the fingers pointing away from the person (-x)."""
        yaw = long_axis + math.pi / 2
        if math.cos(yaw - math.pi) < 0:
            yaw += math.pi
        return _wrap(yaw)

    def grasp_pose(self, name: str) -> Pose:
        spec = self.specs[name]
        pos, quat = self.r.object_pose(name)
        lo, hi = self.r.aabb(name)
        theta = _yaw_of(quat)
        lx, ly, lz = self.r.hand.palm
        if spec.shape == "bottle":
            g = bottle_geometry(spec)
            yaw = float(self.once(("bottle-yaw", name), lambda: math.pi + float(self.rng.uniform(-0.3, 0.3))))  # type: ignore[arg-type]
            q = thumb_up(yaw, math.radians(10))
            R = rot(q)
            axis_point = np.array([pos[0], pos[1], lo[2] + 0.45 * g.shoulder_z])
            centre = axis_point + R[:, 2] * (g.radius + lz / 2 + 0.004) - R[:, 0] * (lx / 2 - 0.012)
            self.grasp_closure = 0.62
            return centre, q
        if spec.shape in ("open-box", "bowl"):
            # Over the wall that faces the person: fingers reach over it into the container.
            axes = [
                np.array([math.cos(theta + k * math.pi / 2), math.sin(theta + k * math.pi / 2)])
                for k in range(4)
            ]
            extents = [spec.size[0] / 2, spec.size[1] / 2] * 2
            k = int(np.argmax([a[0] for a in axes]))
            a, e = axes[k], extents[k]
            if spec.shape == "bowl":
                e = min(spec.size[0], spec.size[1]) / 2
            yaw = math.atan2(-a[1], -a[0])
            q = palm_down(yaw, math.radians(45))
            R = rot(q)
            wall = np.array([pos[0] + a[0] * e, pos[1] + a[1] * e, hi[2]])
            centre = wall + np.array([0, 0, lz / 2 + 0.02]) - R[:, 0] * (lx / 2 - 0.015)
            centre[2] = max(centre[2], hi[2] + 0.02)
            self.grasp_closure = 0.75
            return centre, q
        yaw = self.yaw_towards_person(theta)
        q = palm_down(yaw, math.radians(30))
        R = rot(q)
        top = np.array([pos[0], pos[1], hi[2]])
        # The curled fingers' tips come down in front of the object's centre; the palm sits above it.
        # Pitched, the palm's front edge hangs lower than its centre: lift it by that much.
        drop = (lx / 2) * math.sin(math.radians(30))
        centre = top + np.array([0.0, 0.0, lz / 2 + 0.006 + drop]) - R[:, 0] * 0.02
        width = 2 * self.extent_along(name, yaw)
        self.grasp_closure = float(np.clip(0.75 - 3.0 * width, 0.4, 0.65))
        return centre, q

    def above(self, pose: Pose, dz: float) -> Pose:
        return pose[0] + np.array([0.0, 0.0, dz]), pose[1]

    # steps

    def do_idle(self, step: DemoStep, nxt: DemoStep | None, i: int) -> None:
        self.r.settle_frames(float(self.rng.uniform(0.3, 1.0)))

    def next_pose(self, nxt: DemoStep | None) -> Pose | None:
        """Where the hand must be for the next step to begin (None: leave the view)."""
        if nxt is None or nxt.action in ("idle", "move"):
            return None
        self.plan_for += 1
        try:
            return self._pose_for(nxt)
        finally:
            self.plan_for -= 1

    def _pose_for(self, nxt: DemoStep) -> Pose:
        a = nxt.args
        if nxt.action == "pick":
            return self.above(self.grasp_pose(a[0]), 0.09)
        if nxt.action == "place":
            return self.above(self.place_pose(a[0], a[1]), 0.09)
        if nxt.action == "push":
            return self.above(self.push_start(a[0], a[1]), 0.08)
        if nxt.action == "tilt":
            return self.pour_start(a[0], a[1])
        if nxt.action == "rotate":
            return self.above(self.cap_pose(a[0], 0.0), 0.08)
        raise AssertionError(nxt.action)

    def do_move(self, step: DemoStep, nxt: DemoStep | None, i: int) -> None:
        if nxt is not None and nxt.action == "move":
            return  # consecutive moves are one
        target = self.next_pose(nxt)
        if target is None:
            if nxt is None:  # a closing move that stays in view: drift back towards the person
                q = self.r.quat
                end = np.array([0.75, float(self.r.pos[1]) * 0.5, self.travel_height()])
                self.go((end, q), minimum=0.6)
                return
            out = self.r.park.copy()
            up = self.r.pos.copy()
            up[2] = max(self.travel_height(), up[2])
            self.go((up, self.r.quat), minimum=0.3)
            self.go((out, palm_down(math.pi, math.radians(25))), minimum=0.8)
            return
        hesitate = bool(self.rng.uniform() < 0.3)
        self.travel(target, via_pause=hesitate)

    def do_pick(self, step: DemoStep, nxt: DemoStep | None, i: int) -> None:
        name = step.args[0]
        r = self.r
        r.collide(name, False)
        grasp = self.grasp_pose(name)
        self.go(grasp, minimum=0.45)
        lo0 = r.aabb(name)[0][2]
        obj_name = name

        def start() -> None:
            r.active = "pick"
            r.until = lambda: r.aabb(obj_name)[0][2] - lo0 >= CLEAR

        self.r.run(
            Segment(
                float(self.rng.uniform(0.35, 0.6)),
                line(grasp, grasp),
                (r.closure, self.grasp_closure),
                on_start=start,
                on_end=lambda: r.attach(obj_name),
            )
        )
        self.go(self.above(grasp, float(self.rng.uniform(0.10, 0.15))), minimum=0.5)
        if r.active == "pick":
            raise DemonstrationError(f"step {i + 1} `{step}`: {name} did not come up with the hand")

    def support_top(self, dest: str, name: str) -> tuple[np.ndarray, float]:
        """Where on `dest` the object goes: the spot (x, y) and the height of the surface there."""
        if dest == TABLE:
            return self.free_spot(name), 0.0
        spec = self.specs[dest]
        pos, _ = self.r.object_pose(dest)
        lo, hi = self.r.aabb(dest)
        xy = self.room_in(dest, name)
        if spec.shape in ("open-box", "bowl"):
            return xy, lo[2] + float(spec.extra.get("wall", 0.006))
        if spec.shape == "zone":
            return xy, 0.001
        return xy, hi[2]

    def shared(self, dest: str) -> bool:
        """Does the script put more than one thing into `dest`?"""
        return sum(s.action == "place" and s.args[1] == dest for s in self.steps) > 1

    def room_in(self, dest: str, name: str) -> np.ndarray:
        """Where in `dest` the object goes: the middle when it is the one thing the script puts there;
        else beside what already lies there, as a person fills a box (robot.skills.packing's order,
        from one end), and the middle again when there is no room left (a heap)."""
        pos, quat = self.r.object_pose(dest)
        if not self.shared(dest):
            return pos[:2].copy()  # the only thing put there: in the middle
        spec = self.specs[dest]
        yaw = _yaw_of(quat)
        c, s = math.cos(yaw), math.sin(yaw)
        wall = float(spec.extra.get("wall", 0.006)) if spec.shape in ("open-box", "bowl") else 0.0
        inner = [0.5 * float(spec.size[0]) - wall, 0.5 * float(spec.size[1]) - wall]
        if spec.shape in ("bowl", "plate"):  # the square within the rim
            inner = [0.7 * min(inner)] * 2
        occupied = []
        for other, obj in self.r.objects.items():
            if other in (name, dest) or obj.spec.shape == "zone":
                continue
            d = self.r.object_pose(other)[0][:2] - pos[:2]
            x, y = c * d[0] + s * d[1], -s * d[0] + c * d[1]
            if abs(x) < inner[0] and abs(y) < inner[1]:
                hx, hy = 0.5 * float(obj.spec.size[0]), 0.5 * float(obj.spec.size[1])
                occupied.append(Rect.turned(x, y, hx, hy, _yaw_of(self.r.object_pose(other)[1]) - yaw))
        sx, sy = (float(v) for v in self.specs[name].size[:2])
        across = min(sx, sy) if spec.shape == "open-box" else max(sx, sy)  # place lays it along a box
        item = Item(0.5 * max(sx, sy), 0.5 * across, "")  # the fingers close across it, over the rest
        # at the -y wall even alone across the box: the hand goes down the wall beside it
        spot = free_spot(inner[0], inner[1], occupied, item, centre_alone=False)
        if spot is None:
            return pos[:2].copy()
        return pos[:2] + np.array([c * spot[0] - s * spot[1], s * spot[0] + c * spot[1]])

    def free_spot(self, name: str) -> np.ndarray:
        own = self.specs[name].footprint_radius
        for _ in range(200):
            xy = np.array([self.rng.uniform(0.32, 0.68), self.rng.uniform(-0.28, 0.28)])
            ok = True
            for other, obj in self.r.objects.items():
                if other == name or obj.spec.shape == "zone":
                    continue
                opos = self.r.object_pose(other)[0]
                if np.linalg.norm(opos[:2] - xy) < own + obj.spec.footprint_radius + 0.03:
                    ok = False
                    break
            if ok:
                return xy
        return np.array([0.5, 0.0])

    def place_pose(self, name: str, dest: str) -> Pose:
        """The palm pose that sets the held object down on `dest` (1 cm above its surface)."""
        if self.r.held is None:  # planning ahead from a pose not yet held: use the grasp
            raise AssertionError("place without a held object")
        return self.once(("place", name, dest), lambda: self._place_pose(name, dest))  # type: ignore[return-value]

    def _place_pose(self, name: str, dest: str) -> Pose:
        xy, surface = self.support_top(dest, name)
        opos, oquat = self.r.object_pose(name)
        lo, _ = self.r.aabb(name)
        yaw_obj = _yaw_of(oquat)
        R_obj = rot(oquat)
        upright = abs(R_obj[2, 2]) > 0.9
        if dest != TABLE and self.specs[dest].shape == "open-box" and upright:
            # Line the object up with the box's long side, the turn closest to the hand's own.
            box_yaw = _yaw_of(self.r.object_pose(dest)[1])
            choices = [box_yaw + k * math.pi for k in (-1, 0, 1)] + [
                box_yaw + math.pi / 2 + k * math.pi for k in (-1, 0, 1)
            ]
            long_first = self.specs[name].size[0] >= self.specs[name].size[1]
            choices = choices[:3] if long_first else choices[3:]
            yaw_new = min(choices, key=lambda y: abs(_wrap(y - yaw_obj)))
        else:
            yaw_new = yaw_obj
        turn = axis_angle_quat((0, 0, 1), _wrap(yaw_new - yaw_obj))
        new_quat = qmul(turn, oquat)
        height_below = opos[2] - lo[2]
        target = np.array([xy[0], xy[1], surface + height_below + 0.012])
        return self.r.hand_for_object(target, new_quat)

    def do_place(self, step: DemoStep, nxt: DemoStep | None, i: int) -> None:
        name, dest = step.args
        r = self.r
        final = self.place_pose(name, dest)
        state: dict[str, float] = {}

        def start() -> None:
            r.active = "place"
            r.until = lambda: "z" in state and r.hand.pose()[0][2] - state["z"] >= CLEAR

        # Beside what already lies in a box, the fingers go down by its wall: a person's soft hand
        # slides along it where this rigid one would shove the box across the table.
        slide = dest != TABLE and self.specs[dest].shape in ("open-box", "bowl") and self.shared(dest)
        if slide:
            r.collide(dest, False)
        self.go(final, minimum=0.5, on_start=start)
        if self.rng.uniform() < 0.2:
            self.pause(0.2, 0.4)

        def opened() -> None:
            state["z"] = float(r.hand.pose()[0][2])

        r.run(
            Segment(
                float(self.rng.uniform(0.3, 0.5)),
                line(final, final),
                (r.closure, 0.1),
                on_start=r.detach,
                on_end=opened,
            )
        )
        self.go(self.above(final, float(self.rng.uniform(0.09, 0.13))), minimum=0.45)
        r.collide(name, True)
        if slide:
            r.collide(dest, True)
        if r.active == "place":
            raise DemonstrationError(f"step {i + 1} `{step}`: the hand did not rise from {name}")

    # push

    def push_geometry(self, name: str, dest: str) -> tuple[float, float]:
        """Direction (rad) and distance (m) of a push."""
        if dest == TABLE:
            sweep = self.sweeps.get(name) or Sweep(math.pi, 0.12)
            return sweep.direction, sweep.distance
        a = self.r.object_pose(name)[0][:2]
        b = self.r.object_pose(dest)[0][:2]
        d = b - a
        gap = self.specs[name].footprint_radius + self.specs[dest].footprint_radius + 0.02
        return math.atan2(d[1], d[0]), max(0.04, float(np.linalg.norm(d)) - gap)

    def extent_along(self, name: str, direction: float) -> float:
        spec = self.specs[name]
        theta = _yaw_of(self.r.object_pose(name)[1])
        c, s = abs(math.cos(direction - theta)), abs(math.sin(direction - theta))
        return c * spec.size[0] / 2 + s * spec.size[1] / 2

    def push_start(self, name: str, dest: str) -> Pose:
        direction, _ = self.push_geometry(name, dest)
        q = palm_down(direction, math.radians(35))
        R = rot(q)
        tip = self.r.hand.tip_offset(0.35)
        pos = self.r.object_pose(name)[0]
        lo, hi = self.r.aabb(name)
        d = np.array([math.cos(direction), math.sin(direction), 0.0])
        z = float(np.clip(0.5 * (hi[2] - lo[2]), 0.012, 0.035))
        tip_world = np.array([pos[0], pos[1], z]) - d * (self.extent_along(name, direction) + 0.025)
        return tip_world - R @ tip, q

    def do_push(self, step: DemoStep, nxt: DemoStep | None, i: int) -> None:
        name, dest = step.args
        r = self.r
        start = self.push_start(name, dest)
        direction, distance = self.push_geometry(name, dest)
        d = np.array([math.cos(direction), math.sin(direction), 0.0])
        self.go(start, closure=0.35, minimum=0.4)
        r.push_target = name
        v = float(self.rng.uniform(0.10, 0.2))
        total = distance + 0.025
        if self.rng.uniform() < 0.3:  # push, stop a moment, push on
            part = float(self.rng.uniform(0.35, 0.65))
            mid = (start[0] + d * total * part, start[1])
            self.go(mid, duration=total * part / v + 0.2)
            self.pause(0.2, 0.5)
            self.go((start[0] + d * total, start[1]), duration=total * (1 - part) / v + 0.2)
        else:
            self.go((start[0] + d * total, start[1]), duration=total / v + 0.3)
        back = self.r.pos - d * 0.02
        self.go((back, self.r.quat), minimum=0.25)
        r.push_target = None
        self.go(self.above((self.r.pos, self.r.quat), 0.1), minimum=0.4)

    # tilt

    def pour_geometry(self, name: str, dest: str) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
        """(axis, direction the mouth swings, container top, container centre) for a pour."""
        axis = np.array([-1.0, float(self.rng.uniform(-0.25, 0.25)), 0.0])
        axis /= np.linalg.norm(axis)
        top = rot(axis_angle_quat(axis, math.radians(90)))[:, 2]
        swing = np.array([top[0], top[1], 0.0])
        swing /= np.linalg.norm(swing)
        lo, hi = self.r.aabb(dest)
        centre = self.r.object_pose(dest)[0]
        return axis, swing, float(hi[2]), centre

    def pour_start(self, name: str, dest: str) -> Pose:
        return self.pour_plan(name, dest)[0]

    def pour_plan(self, name: str, dest: str) -> tuple[Any, ...]:
        def make() -> tuple[Any, ...]:
            axis, swing, top, centre = self.pour_geometry(name, dest)
            g = bottle_geometry(self.specs[name])
            upright = self.upright_quat(name)
            bottom = np.array([centre[0], centre[1], top + 0.06]) - swing * (0.5 * g.height + 0.02)
            return (self.r.hand_for_object(bottom, upright), axis, swing, top, centre, bottom, upright)

        return self.once(("pour", name, dest), make)  # type: ignore[return-value]

    def upright_quat(self, name: str) -> np.ndarray:
        _, q = self.r.object_pose(name)
        return axis_angle_quat((0, 0, 1), _yaw_of(q))

    def do_tilt(self, step: DemoStep, nxt: DemoStep | None, i: int) -> None:
        name, dest = step.args
        start = self.pour_start(name, dest)
        _, axis, swing, top, centre, bottom, upright = self.pour_plan(name, dest)
        g = bottle_geometry(self.specs[name])
        angle = math.radians(float(self.rng.uniform(135.0, 160.0)))
        mouth_end = np.array([centre[0], centre[1], top + 0.07]) + swing * 0.01

        def bottle_at(u: float) -> Pose:
            a = angle * u
            q = qmul(axis_angle_quat(axis, a), upright)
            mouth0 = bottom + np.array([0, 0, g.height])
            mouth = mouth0 + (mouth_end - mouth0) * u
            base = mouth - rot(q) @ np.array([0.0, 0.0, g.height])
            return self.r.hand_for_object(base, q)

        if np.linalg.norm(self.r.pos - start[0]) > 1e-3:
            self.go(start, minimum=0.3)
        self.r.run(Segment(float(self.rng.uniform(0.8, 1.3)), bottle_at))
        self.pause(0.6, 1.1)  # content runs out while the bottle is held over the container
        back = bottle_at(0.0)
        self.r.run(
            Segment(float(self.rng.uniform(0.8, 1.2)), line((self.r.pos.copy(), self.r.quat.copy()), back))
        )

    # rotate

    def cap_pose(self, name: str, turn: float) -> Pose:
        """Palm over the cap, fingers down round it; `turn` rad of wrist turn about the bottle's axis."""
        spec = self.specs[name]
        g = bottle_geometry(spec)
        pos, quat = self.r.object_pose(name)
        lo, _ = self.r.aabb(name)
        axis = np.array([pos[0], pos[1], lo[2] + g.height])
        yaw = float(self.once(("cap-yaw", name), lambda: math.pi + float(self.rng.uniform(-0.3, 0.3)))) + turn  # type: ignore[arg-type]
        q = palm_down(yaw, math.radians(55))
        R = rot(q)
        lx, _, lz = self.r.hand.palm
        centre = axis + np.array([0.0, 0.0, lz / 2 + 0.018]) - R[:, 0] * (lx / 2 - 0.01)
        return centre, q

    def do_rotate(self, step: DemoStep, nxt: DemoStep | None, i: int) -> None:
        name = step.args[0]
        r = self.r
        r.collide(name, False)
        strokes = 2 if self.rng.uniform() < 0.75 else 3
        sweep = math.radians(float(self.rng.uniform(100.0, 130.0)))
        state: dict[str, float] = {}

        def start() -> None:
            r.active = "rotate"
            r.until = lambda: "z" in state and r.hand.pose()[0][2] - state["z"] >= CLEAR

        a0 = -sweep / 2
        self.go(self.cap_pose(name, a0), minimum=0.45)
        for k in range(strokes):
            grip = self.cap_pose(name, a0)
            self.r.run(
                Segment(
                    float(self.rng.uniform(0.25, 0.4)),
                    line(grip, grip),
                    (r.closure, 0.7),
                    on_start=start if k == 0 else None,
                    on_end=lambda: r.grip_cap(name),
                )
            )
            turn_fn = self._turn_path(name, a0, a0 + sweep)
            self.r.run(Segment(sweep / float(self.rng.uniform(2.5, 4.0)), turn_fn))
            done = self.cap_pose(name, a0 + sweep)
            if k == strokes - 1:  # opening a bottle: the cap comes off in the hand and is set down apart
                self.take_cap(name)
                state["z"] = float(r.hand.pose()[0][2])
                break
            self.r.run(
                Segment(
                    float(self.rng.uniform(0.2, 0.35)), line(done, done), (0.7, 0.15), on_start=r.release_cap
                )
            )
            self.go(self.above(done, 0.012), minimum=0.15)
            self.r.run(
                Segment(
                    sweep / float(self.rng.uniform(3.0, 5.0)), self._turn_path(name, a0 + sweep, a0, 0.012)
                )
            )
            self.go(self.cap_pose(name, a0), minimum=0.15)
        self.go(self.above((r.pos.copy(), r.quat.copy()), 0.10), minimum=0.4)
        self.drop_cap()
        r.collide(name, True)
        if r.active == "rotate":
            raise DemonstrationError(f"step {i + 1} `{step}`: the hand did not rise from the cap")

    def _turn_path(self, name: str, a: float, b: float, dz: float = 0.0) -> Callable[[float], Pose]:
        def at(u: float) -> Pose:
            pose = self.cap_pose(name, a + (b - a) * u)
            return pose[0] + np.array([0.0, 0.0, dz]), pose[1]

        return at

    def take_cap(self, name: str) -> None:
        """The cap comes off in the hand: the bottle's cap link vanishes, a loose cap rides on the hand."""
        r = self.r
        obj = r.objects[name]
        r.release_cap()
        link = obj.cap_joint
        assert link is not None
        state = p.getLinkState(obj.body, link, physicsClientId=r.client)
        g = bottle_geometry(obj.spec)
        p.changeVisualShape(obj.body, link, rgbaColor=[1, 1, 1, 0], physicsClientId=r.client)
        p.setCollisionFilterGroupMask(obj.body, link, 0, 0, physicsClientId=r.client)
        for (
            sphere
        ) in obj.content:  # pair filters too: group masks alone let maximal-coordinate bodies through
            p.setCollisionFilterPair(obj.body, sphere, link, -1, 0, physicsClientId=r.client)
        col = p.createCollisionShape(
            p.GEOM_CYLINDER, radius=g.neck_radius, height=g.cap_height, physicsClientId=r.client
        )
        vis = p.createVisualShape(
            p.GEOM_CYLINDER,
            radius=g.neck_radius,
            length=g.cap_height,
            rgbaColor=[0.9, 0.9, 0.9, 1.0],
            physicsClientId=r.client,
        )
        cap = p.createMultiBody(
            0.01, col, vis, basePosition=state[4], baseOrientation=state[5], physicsClientId=r.client
        )
        for link_h in r.hand.links:
            p.setCollisionFilterPair(r.hand.body, cap, link_h, -1, 0, physicsClientId=r.client)
        p.setCollisionFilterPair(obj.body, cap, -1, -1, 0, physicsClientId=r.client)
        for bl in range(p.getNumJoints(obj.body, physicsClientId=r.client)):
            p.setCollisionFilterPair(obj.body, cap, bl, -1, 0, physicsClientId=r.client)
        hp, hq = r.hand.pose()
        ip, iq = p.invertTransform(hp.tolist(), hq.tolist())
        rp, rq = p.multiplyTransforms(ip, iq, state[4], state[5])
        cid = p.createConstraint(
            r.hand.body, -1, cap, -1, p.JOINT_FIXED, [0, 0, 0], rp, [0, 0, 0], rq, physicsClientId=r.client
        )
        r.loose_caps.append(cid)
        r.caps_off[name] = cap

    def drop_cap(self) -> None:
        """Set the cap down on the table beside the bottle, on the person's side."""
        r = self.r
        spot = r.pos.copy() + np.array([0.12, float(self.rng.uniform(-0.08, 0.08)), 0.0])
        spot[2] = 0.12
        self.go((spot, r.quat), minimum=0.5)
        for cid in r.loose_caps:
            p.removeConstraint(cid, physicsClientId=r.client)
        r.loose_caps.clear()
        self.r.run(
            Segment(
                0.25, line((r.pos.copy(), r.quat.copy()), (r.pos.copy(), r.quat.copy())), (r.closure, 0.15)
            )
        )


# --- the entry point -------------------------------------------------------------------------


def _check_places(world: World, steps: Sequence[DemoStep], seed: int) -> None:
    """Each object placed into a container (and not moved by a later step) is inside it at the end."""
    for i, step in enumerate(steps):
        if step.action != "place" or step.args[1] == TABLE:
            continue
        name, dest = step.args
        if any(s.args and s.args[0] == name for s in steps[i + 1 :]):
            continue
        ok, why = in_heap(world, world.objects[name], world.objects[dest])
        if not ok:  # give it time to come to rest (after the last frame: the video is not changed)
            world.settle(0.5)
            ok, why = in_heap(world, world.objects[name], world.objects[dest])
        if not ok:
            raise DemonstrationError(f"step {i + 1} `{step}`: {why} (seed {seed})")


def push_sweeps(steps: Sequence[DemoStep], rng: np.random.Generator) -> dict[str, Sweep]:
    """Free table each pushed object needs: pushed away from the person, 10..15 cm."""
    out: dict[str, Sweep] = {}
    for step in steps:
        if step.action == "push" and step.args[1] == TABLE and step.args[0] not in out:
            out[step.args[0]] = Sweep(math.pi + float(rng.uniform(-0.5, 0.5)), float(rng.uniform(0.10, 0.15)))
    return out


def run_demonstration(
    specs: Sequence[ObjectSpec],
    steps: Sequence[DemoStep],
    *,
    seed: int = 0,
    camera: str = "side",
    fps: int = 30,
    poses: Mapping[str, ObjectPose] | None = None,
    distractors: Sequence[ObjectSpec] = (),
    jitter: bool = True,
    check_places: bool = True,
) -> DemoResult:
    """Render a person demonstrating `steps` with the objects `specs`; labels per frame.

    With `check_places` every place into a container must leave its object there (read from the
    physics, as the robot's trials are): a cake that bounces out of the box makes a video of another
    script. A data set for the recogniser, which learns primitives and not objects, may skip it."""
    t0 = time.perf_counter()
    if camera not in CAMERAS:
        raise ValueError(f"unknown camera {camera!r}; use one of {', '.join(CAMERA_NAMES)}")
    if fps < 1 or fps > PHYSICS_HZ:
        raise ValueError(f"fps must be 1..{PHYSICS_HZ}, got {fps}")
    check_script(steps, specs)
    rng = np.random.default_rng(seed)
    cam = jittered_camera(camera, rng, 1.0 if jitter else 0.0)
    lighting = Lighting.draw(rng)
    look = HandLook.draw(rng)
    sweeps = push_sweeps(steps, rng)
    scene = place_objects(list(specs), rng, fixed=poses, sweeps=sweeps, optional=list(distractors))
    by_name = {s.name: s for s in [*specs, *distractors]}
    world = make_world()
    world.sleeping = False  # the hand is teleported: it would not wake what it pushes into
    try:
        # The hand is kinematic and carries by constraint: the arm's grasp-grade solver is not needed.
        p.setPhysicsEngineParameter(numSolverIterations=20, physicsClientId=world.client)
        set_arm_config(world.arm, PARK_Q)
        hold_arm(world.arm, PARK_Q)
        colour = draw_table_colour(rng)
        p.changeVisualShape(world.table, -1, rgbaColor=[*colour, 1.0], physicsClientId=world.client)
        _tint_work_area(world, colour)
        options = bottle_setup(steps)
        for pose in scene:
            world.spawn(by_name[pose.cls], pose.x, pose.y, pose.theta, **options.get(pose.cls, {}))  # type: ignore[arg-type]
        world.settle(0.3)
        body_y = float(rng.uniform(-0.15, 0.15))
        shoulder = np.array([1.8, body_y + 0.18, 0.5])
        park = np.array([1.3, body_y + 0.1, 0.45])
        hand = build_hand(world.client, look, at=tuple(park))  # type: ignore[arg-type]
        speed = float(rng.uniform(0.45, 0.8))
        run = _Run(world, hand, dict(world.objects), cam, lighting, fps, rng, shoulder, park, speed)
        _park_out_of_view(run)
        if steps[0].action != "idle":  # no opening idle: the hand is already in view
            run.pos = np.array([0.78, body_y * 0.5, 0.30])
            run.hand.drive(run.pos, run.quat)
        person = _Person(run, {s.name: s for s in specs}, steps, sweeps, rng)
        person.perform()
        if steps[-1].action not in ("idle", "move"):
            run.settle_frames(0.3)
        labels = _final_labels(run.records)
        frames = run.frames
        records = run.records
        if steps[-1].action not in ("idle", "move"):  # end with the last primitive
            last = (
                max(k for k, lab in enumerate(labels) if lab == steps[-1].action)
                if steps[-1].action in labels
                else len(labels) - 1
            )
            frames, labels, records = frames[: last + 1], labels[: last + 1], records[: last + 1]
        if check_places:
            _check_places(world, steps, seed)
        want = expected_primitives(steps)
        if collapse(labels) != want:
            raise DemonstrationError(
                f"the video shows {' '.join(collapse(labels))}, the script {' '.join(want)} (seed {seed})"
            )
        return DemoResult(
            frames,
            labels,
            records,
            fps,
            camera,
            cam,
            scene,
            look,
            lighting,
            world.sim_seconds,
            time.perf_counter() - t0,
        )
    finally:
        world.close()


def _final_labels(records: Sequence[FrameRecord]) -> list[str]:
    """Frame labels with each push step's span filled from its first to its last moving contact."""
    labels = [r.label for r in records]
    spans: dict[int, list[int]] = {}
    for k, r in enumerate(records):
        if r.push_contact:
            spans.setdefault(r.step, []).append(k)
    for ks in spans.values():
        for k in range(min(ks), max(ks) + 1):
            if labels[k] != "idle":
                labels[k] = "push"
    return labels


def _park_out_of_view(run: _Run) -> None:
    """Move the waiting place further out until no pixel of the person shows."""
    for _ in range(8):
        run.hand.drive(run.park, run.quat)
        run.pos = run.park.copy()
        run.hand.place_upper_arm(run.shoulder)
        cam = run.camera
        _, _, _, _, seg = p.getCameraImage(
            cam.width, cam.height, run.view, run.proj, renderer=p.ER_TINY_RENDERER, physicsClientId=run.client
        )
        seg = np.asarray(seg)
        if not np.any((seg == run.hand.body) | (seg == run.hand.upper_arm)):
            return
        run.park = run.park + np.array([0.2, 0.0, 0.1])
        run.shoulder = run.shoulder + np.array([0.2, 0.0, 0.1])


def _tint_work_area(world: World, colour: tuple[float, float, float]) -> None:
    """The light patch on the table that marks the work area follows the table's colour."""
    lighter = [min(1.0, c * 1.12 + 0.03) for c in colour]
    for body in range(p.getNumBodies(physicsClientId=world.client)):
        uid = p.getBodyUniqueId(body, physicsClientId=world.client)
        if uid == world.table:
            continue
        data = p.getVisualShapeData(uid, physicsClientId=world.client)
        if (
            len(data) == 1
            and data[0][2] == p.GEOM_BOX
            and abs(data[0][3][2] - 0.0004) < 1e-5
            and data[0][3][0] > 0.3
        ):
            p.changeVisualShape(uid, -1, rgbaColor=[*lighter, 1.0], physicsClientId=world.client)
