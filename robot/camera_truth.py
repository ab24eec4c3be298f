"""A camera's RGB image of the cell and its ground truth, read from pybullet's segmentation buffer.

`render_truth(world, camera)` renders once with `ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX` and
turns the buffer into an instance label image: 0 for everything of no interest (the table, its
markers, the arm, distractors), k for the k-th visible object. Every link of an object's body (a
bottle's neck and cap) and its content spheres belong to that object. Each visible object gets its
true pose from the physics state: (x, y) the centre of its footprint (the geometric centre dropped
onto the table, so a sphere that rolled is still right), z its lowest point, theta the yaw of its
long (x) axis wrapped to (-pi/2, pi/2], plus its visible pixel count, mask mean (u, v) and bbox.

Lighting and the camera are parameters, so data sets can vary them; `park_arm` folds the arm out of
the top camera's view of the work area first, as a real robot would before taking a picture.
"""

from __future__ import annotations

import math
from collections.abc import Collection
from dataclasses import dataclass, field, replace

import numpy as np
import pybullet as p

from robot.arm import CAMERA_CLEAR_Q, hold_arm, set_arm_config, set_gripper_opening
from robot.objects import SimObject
from robot.world import TOP_CAMERA, Camera, World

_BODY_BITS = (1 << 24) - 1  # the segmentation value is body + ((link + 1) << 24)


@dataclass(frozen=True)
class Lighting:
    """The tiny renderer's light; None leaves pybullet's default (what `World.render` shows)."""

    direction: tuple[float, float, float] | None = None
    colour: tuple[float, float, float] | None = None
    shadow: bool = False
    ambient: float | None = None
    diffuse: float | None = None
    specular: float | None = None

    def kwargs(self) -> dict[str, object]:
        kw: dict[str, object] = {"shadow": int(self.shadow)}
        if self.direction is not None:
            kw["lightDirection"] = list(self.direction)
        if self.colour is not None:
            kw["lightColor"] = list(self.colour)
        if self.ambient is not None:
            kw["lightAmbientCoeff"] = self.ambient
        if self.diffuse is not None:
            kw["lightDiffuseCoeff"] = self.diffuse
        if self.specular is not None:
            kw["lightSpecularCoeff"] = self.specular
        return kw


DEFAULT_LIGHTING = Lighting()


@dataclass(frozen=True)
class ObjectTruth:
    """One visible object: `id` is its label in the mask image."""

    id: int
    cls: str
    instance: str
    x: float
    y: float
    z: float
    theta: float
    height: float
    pixels: int
    pixel: tuple[float, float]
    bbox: tuple[int, int, int, int]  # u0, v0, u1, v1; u1 and v1 one past the last pixel

    def to_json(self) -> dict[str, object]:
        return {
            "id": self.id,
            "class": self.cls,
            "instance": self.instance,
            "x": round(self.x, 5),
            "y": round(self.y, 5),
            "z": round(self.z, 5),
            "theta": round(self.theta, 5),
            "height": round(self.height, 5),
            "pixels": self.pixels,
            "pixel": [round(self.pixel[0], 2), round(self.pixel[1], 2)],
            "bbox": list(self.bbox),
        }


@dataclass
class Truth:
    """An image's ground truth: the camera that took it, the label image, the visible objects."""

    camera: Camera
    masks: np.ndarray  # (H, W) uint16, 0 = nothing of interest, k = objects[k - 1]
    objects: list[ObjectTruth] = field(default_factory=list)

    def camera_params(self) -> dict[str, object]:
        c = self.camera
        return {
            "eye": [round(v, 6) for v in c.eye],
            "target": [round(v, 6) for v in c.target],
            "up": [round(v, 6) for v in c.up],
            "fov": round(c.fov, 6),
        }


def class_of(instance: str) -> str:
    """`apple#2` is an apple (the planner's instance names)."""
    return instance.split("#", 1)[0]


def park_arm(world: World) -> None:
    """Fold the arm back behind its base, out of the top camera's view of the work area."""
    set_arm_config(world.arm, CAMERA_CLEAR_Q)
    set_gripper_opening(world.arm, 0.0)
    hold_arm(world.arm, CAMERA_CLEAR_Q)


def jitter_camera(
    camera: Camera, rng: np.random.Generator, shift: float = 0.002, roll_deg: float = 0.2
) -> Camera:
    """The camera moved by up to `shift` m (eye and target each) and rolled by up to `roll_deg`."""
    eye = np.array(camera.eye) + rng.uniform(-shift, shift, 3)
    target = np.array(camera.target) + rng.uniform(-shift, shift, 3)
    axis = target - eye
    axis /= np.linalg.norm(axis)
    up = np.array(camera.up, dtype=float)
    a = math.radians(float(rng.uniform(-roll_deg, roll_deg)))
    # Rodrigues: turn the up vector about the optical axis.
    up = up * math.cos(a) + np.cross(axis, up) * math.sin(a) + axis * float(axis @ up) * (1 - math.cos(a))
    return replace(
        camera,
        eye=tuple(float(v) for v in eye),  # type: ignore[arg-type]
        target=tuple(float(v) for v in target),  # type: ignore[arg-type]
        up=tuple(float(v) for v in up),  # type: ignore[arg-type]
    )


def render(
    world: World, camera: Camera = TOP_CAMERA, lighting: Lighting = DEFAULT_LIGHTING
) -> tuple[np.ndarray, np.ndarray]:
    """(RGB image (H, W, 3) uint8, body id per pixel (H, W) int, -1 where nothing) from `camera`."""
    view, proj = camera.matrices()
    _, _, rgba, _, seg = p.getCameraImage(
        camera.width,
        camera.height,
        view,
        proj,
        renderer=p.ER_TINY_RENDERER,
        flags=p.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX,
        physicsClientId=world.client,
        **lighting.kwargs(),  # type: ignore[arg-type]
    )
    rgb = np.asarray(rgba, dtype=np.uint8).reshape(camera.height, camera.width, 4)[:, :, :3]
    seg = np.asarray(seg, dtype=np.int64).reshape(camera.height, camera.width)
    bodies = np.where(seg >= 0, seg & _BODY_BITS, -1)
    return np.ascontiguousarray(rgb), bodies


def render_truth(
    world: World,
    camera: Camera = TOP_CAMERA,
    lighting: Lighting = DEFAULT_LIGHTING,
    *,
    unlabelled: Collection[str] = (),
) -> tuple[np.ndarray, Truth]:
    """The RGB image and its truth; objects named in `unlabelled` (distractors) count as background."""
    rgb, bodies = render(world, camera, lighting)
    masks = np.zeros(bodies.shape, dtype=np.uint16)
    truth = Truth(camera, masks)
    for name, obj in world.objects.items():
        if name in unlabelled:
            continue
        visible = np.isin(bodies, [obj.body, *obj.content])
        count = int(visible.sum())
        if count == 0:
            continue
        k = len(truth.objects) + 1
        masks[visible] = k
        vs, us = np.nonzero(visible)
        x, y, z, theta = footprint_pose(world.client, obj)
        truth.objects.append(
            ObjectTruth(
                id=k,
                cls=class_of(name),
                instance=name,
                x=x,
                y=y,
                z=z,
                theta=theta,
                height=obj.spec.height,
                pixels=count,
                pixel=(float(us.mean()), float(vs.mean())),
                bbox=(int(us.min()), int(vs.min()), int(us.max()) + 1, int(vs.max()) + 1),
            )
        )
    return rgb, truth


def footprint_pose(client: int, obj: SimObject) -> tuple[float, float, float, float]:
    """(x, y, z, theta) of an object as it lies now: footprint centre, lowest point, long-axis yaw."""
    pos, quat = p.getBasePositionAndOrientation(obj.body, physicsClientId=client)
    rot = np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)
    half = 0.5 * np.array(obj.spec.size, dtype=float)
    centre = np.array(pos) + rot @ np.array([0.0, 0.0, half[2]])
    z = float(centre[2] - _half_extent_down(obj.spec.shape, half, rot[2]))
    theta = wrap_half_turn(math.atan2(rot[1, 0], rot[0, 0]))
    return float(centre[0]), float(centre[1]), z, theta


def _half_extent_down(shape: str, half: np.ndarray, row: np.ndarray) -> float:
    """How far the shape reaches below its centre, given the world-z row of its rotation."""
    if shape in ("sphere", "ellipsoid"):
        return float(np.sqrt(np.sum((row * half) ** 2)))
    if shape == "capsule":
        r = min(half[1], half[2])
        return float(abs(row[0]) * (half[0] - r) + r)
    return float(np.sum(np.abs(row) * half))


def wrap_half_turn(a: float) -> float:
    """An axis direction (mod pi) as an angle in (-pi/2, pi/2]."""
    a = math.fmod(a, math.pi)
    if a > math.pi / 2:
        a -= math.pi
    elif a <= -math.pi / 2:
        a += math.pi
    return a
