"""The simulated cell: a table, the UR5 + gripper, a camera above, a person's hand zone, objects.

Frames: the arm's base (UR `base`, DH frame 0) is the world origin, the table top is z = 0, the
work area lies in front of the robot (x 0.3..0.7 m, y -0.3..0.3 m). The camera hangs 1.0 m above
the table looking straight down (600x600, as in the paper); the hand zone, where a person takes
what the robot hands over, is a marked patch at the table's side.

Physics runs at 240 Hz in its own pybullet client (DIRECT unless `gui=True`), with more solver
iterations than the default so that a friction grasp holds.
"""

from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass, field

import numpy as np
import pybullet as p

from robot.arm import Arm, hold_arm, load_arm, pose_matrix
from robot.errors import RobotError
from robot.objects import ObjectSpec, SimObject, spawn_object
from robot.scenes import HAND_ZONE_CENTRE, WORK_AREA

PHYSICS_HZ = 240
# The gripper pads' contact settings, set here over robot.arm's (1.5 with bullet's friction anchor)
# so that a sensitivity run can vary them (bench/physics.py). pybullet multiplies the two bodies'
# coefficients: pad x object (1.0) = 1.0, rubber on plastic or fruit. The anchor is off: it pins
# a contact point against drift and so held more than Coulomb friction allows (a 50 N*m cap
# thread turned); without it the pads slip at mu * 40 N, as an RG2's do.
PAD_FRICTION = 1.0
PAD_FRICTION_ANCHOR = False
TABLE_SIZE = (1.30, 1.40, 0.05)  # x, y, thickness (m)
TABLE_CENTRE = (0.35, 0.0)
CAMERA_HEIGHT = 1.0  # m above the table
IMAGE_SIZE = 600


class WorldError(RobotError, RuntimeError):
    """The cell cannot be built here (no display for a window, no physics client)."""


@dataclass(frozen=True)
class Camera:
    """A pinhole camera: eye, target, up vector, vertical field of view (deg), image size."""

    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float]
    fov: float = 50.0
    width: int = IMAGE_SIZE
    height: int = IMAGE_SIZE

    def intrinsics(self) -> tuple[float, float, float, float]:
        """Pinhole fx, fy, cx, cy in pixels (square pixels, principal point at the centre)."""
        f = (self.height / 2) / math.tan(math.radians(self.fov) / 2)
        return f, f, self.width / 2, self.height / 2

    def project(self, xyz: tuple[float, float, float] | np.ndarray) -> tuple[float, float]:
        """Pixel (u right, v down) where a world point appears in this camera's image."""
        view = np.array(p.computeViewMatrix(self.eye, self.target, self.up)).reshape(4, 4).T  # column-major
        x, y, z, _ = view @ np.array([*map(float, xyz), 1.0])
        fx, fy, cx, cy = self.intrinsics()
        return cx + fx * x / -z, cy - fy * y / -z

    def matrices(self) -> tuple[list[float], list[float]]:
        view = p.computeViewMatrix(self.eye, self.target, self.up)
        proj = p.computeProjectionMatrixFOV(self.fov, self.width / self.height, 0.05, 5.0)
        return list(view), list(proj)


# Image top = +x (away from the robot); the 56 deg view takes in the work area and the hand zone.
TOP_CAMERA = Camera(eye=(0.5, 0.0, CAMERA_HEIGHT), target=(0.5, 0.0, 0.0), up=(1.0, 0.0, 0.0), fov=56.0)
SIDE_CAMERA = Camera(
    eye=(1.45, -0.95, 0.75), target=(0.42, -0.08, 0.05), up=(0.0, 0.0, 1.0), fov=45.0, width=640, height=480
)
CAMERAS = {"top": TOP_CAMERA, "side": SIDE_CAMERA}


@dataclass
class World:
    client: int
    arm: Arm
    table: int
    objects: dict[str, SimObject] = field(default_factory=dict)
    dt: float = 1.0 / PHYSICS_HZ
    steps: int = 0  # physics steps taken since the world was built
    hand_zone: tuple[float, float] = HAND_ZONE_CENTRE
    # Objects spawned from now on may sleep at rest (not bottles; see spawn). Off where a kinematic
    # hand acts: teleported into a sleeping object it does not wake it, and the object, woken
    # later deep inside the hand, is thrown (the demonstrating person: complex-1's seed 9).
    sleeping: bool = True

    @property
    def sim_seconds(self) -> float:
        return self.steps * self.dt

    def spawn(self, spec: ObjectSpec, x: float, y: float, theta: float, **kw: object) -> SimObject:
        if spec.name in self.objects:
            raise ValueError(f"an object named {spec.name!r} is already in the world")
        if spec.shape == "zone" and kw.pop("receiving_hand", False):
            from robot.receiving_hand import spawn_receiving_hand

            obj = spawn_receiving_hand(self.client, spec, x, y)
        else:
            obj = spawn_object(self.client, spec, x, y, theta, **kw)  # type: ignore[arg-type]
            # At rest an object may sleep, as the content does: it costs the solver nothing until
            # something that moves touches it (a box on the table is 21 contact points awake). Not
            # a bottle: asleep between rotate's strokes, its freed cap sank over the neck (complex-2
            # seed 12).
            if self.sleeping and spec.shape != "bottle":
                sleepy = p.ACTIVATION_STATE_ENABLE_SLEEPING
                p.changeDynamics(obj.body, -1, activationState=sleepy, physicsClientId=self.client)
        self.objects[spec.name] = obj
        return obj

    def wake(self) -> None:
        """Wake every object: one asleep stays where it is when what held it up is taken away."""
        for obj in self.objects.values():
            bodies = [obj.body, obj.holder, obj.cap_body, *obj.content]
            for body in bodies:
                if body is not None:
                    p.changeDynamics(
                        body, -1, activationState=p.ACTIVATION_STATE_WAKE_UP, physicsClientId=self.client
                    )

    def obstacles(self, *, without: tuple[str, ...] = ()) -> list[int]:
        """Bodies the arm must not hit: the table, every solid object (painted zones and content
        excluded), the fixtures that hold them and caps that came off."""
        bodies = [self.table]
        for name, obj in self.objects.items():
            if obj.holder is not None:
                bodies.append(obj.holder)
            if obj.cap_body is not None:
                bodies.append(obj.cap_body)
            if name not in without and (obj.spec.shape != "zone" or obj.surface_z is not None):
                bodies.append(obj.body)
        return bodies

    def step(self, n: int = 1) -> None:
        threads = [
            o.thread for o in self.objects.values() if o.thread is not None and o.thread.free_cap is None
        ]
        for _ in range(n):
            for thread in threads:  # the helix and the release, every step (robot.objects.Thread)
                thread.update()
            p.stepSimulation(physicsClientId=self.client)
        self.steps += n

    def settle(self, seconds: float = 0.5) -> None:
        """Let the scene come to rest with the arm held where it is."""
        hold_arm(self.arm)
        self.step(int(seconds * PHYSICS_HZ))

    def pose(self, name: str) -> tuple[np.ndarray, float]:
        """(xyz, yaw) of an object's frame."""
        pos, quat = p.getBasePositionAndOrientation(self.objects[name].body, physicsClientId=self.client)
        yaw = p.getEulerFromQuaternion(quat)[2]
        return np.array(pos), float(yaw)

    def holder_matrix(self, name: str) -> np.ndarray | None:
        """The frame (4x4) a bottle stands in when seated in its holder; None without a holder."""
        holder = self.objects[name].holder
        if holder is None:
            return None
        pos, quat = p.getBasePositionAndOrientation(holder, physicsClientId=self.client)
        return pose_matrix(pos, quat)

    def render(self, camera: Camera = TOP_CAMERA) -> np.ndarray:
        """An RGB image (H, W, 3, uint8) from `camera` (the CPU renderer: works headless)."""
        view, proj = camera.matrices()
        _, _, rgba, _, _ = p.getCameraImage(
            camera.width, camera.height, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=self.client
        )
        return np.asarray(rgba, dtype=np.uint8).reshape(camera.height, camera.width, 4)[:, :, :3]

    def close(self) -> None:
        if p.isConnected(self.client):
            p.disconnect(self.client)


def make_world(gui: bool = False) -> World:
    """A fresh cell: its own physics client, the table, the arm at home with the gripper open."""
    if gui and sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
        # pybullet's GUI would print "cannot connect to X server" and end the process.
        raise WorldError("a pybullet window needs a display, and DISPLAY is not set; run without --gui")
    client = p.connect(p.GUI if gui else p.DIRECT)
    if client < 0:
        raise WorldError("pybullet could not open a physics client")
    p.resetSimulation(physicsClientId=client)
    p.setGravity(0, 0, -9.81, physicsClientId=client)
    p.setPhysicsEngineParameter(
        fixedTimeStep=1.0 / PHYSICS_HZ, numSolverIterations=60, numSubSteps=0, physicsClientId=client
    )
    if gui:
        p.configureDebugVisualizer(p.COV_ENABLE_GUI, 0, physicsClientId=client)
        p.resetDebugVisualizerCamera(1.4, 50, -35, (0.45, -0.1, 0.0), physicsClientId=client)
    table = _table(client)
    arm = load_arm(client)
    for link in arm.finger_links:
        p.changeDynamics(
            arm.body,
            link,
            lateralFriction=PAD_FRICTION,
            frictionAnchor=PAD_FRICTION_ANCHOR,
            physicsClientId=client,
        )
    hold_arm(arm)
    world = World(client, arm, table)
    _hand_zone_marker(client, world.hand_zone)
    return world


def _table(client: int) -> int:
    half = [TABLE_SIZE[0] / 2, TABLE_SIZE[1] / 2, TABLE_SIZE[2] / 2]
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client)
    vis = p.createVisualShape(
        p.GEOM_BOX, halfExtents=half, rgbaColor=[0.55, 0.40, 0.30, 1.0], physicsClientId=client
    )
    body = p.createMultiBody(
        0.0, col, vis, basePosition=(TABLE_CENTRE[0], TABLE_CENTRE[1], -half[2]), physicsClientId=client
    )
    p.changeDynamics(body, -1, lateralFriction=0.6, physicsClientId=client)
    # A thin light patch marks the work area in the camera image.
    (x0, x1), (y0, y1) = WORK_AREA
    mark = p.createVisualShape(
        p.GEOM_BOX,
        halfExtents=[(x1 - x0) / 2, (y1 - y0) / 2, 0.0002],
        rgbaColor=[0.62, 0.47, 0.36, 1.0],
        physicsClientId=client,
    )
    p.createMultiBody(
        0.0, -1, mark, basePosition=((x0 + x1) / 2, (y0 + y1) / 2, 0.0002), physicsClientId=client
    )
    return body


def _hand_zone_marker(client: int, centre: tuple[float, float]) -> None:
    """An outline on the table where the person's hand waits (the `human-hand` zone is inside it)."""
    w, h, t = 0.22, 0.17, 0.006
    for dx, dy, sx, sy in ((0, h / 2, w, t), (0, -h / 2, w, t), (w / 2, 0, t, h), (-w / 2, 0, t, h)):
        vis = p.createVisualShape(
            p.GEOM_BOX,
            halfExtents=[sx / 2, sy / 2, 0.0003],
            rgbaColor=[0.95, 0.95, 0.2, 1.0],
            physicsClientId=client,
        )
        p.createMultiBody(
            0.0, -1, vis, basePosition=(centre[0] + dx, centre[1] + dy, 0.0004), physicsClientId=client
        )


def wrap_angle(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi
