"""The setting of a rendered demonstration: cameras, lighting, table colour, object placement.

Everything here is drawn from one `numpy.random.Generator`, so a demonstration's seed fixes it.
Cameras are 360 wide by 240 high (the paper's AP-CNN input). `side` looks across the table from
the robot's right (-y), `front` from high above the robot's base, facing the person, `top`
is robot.world's top camera at the video size; each is jittered per video.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from robot.objects import ObjectSpec
from robot.scenes import HAND_ZONE_CENTRE, WORK_AREA, ObjectPose
from robot.world import TOP_CAMERA, Camera

VIDEO_WIDTH, VIDEO_HEIGHT = 360, 240

CAMERAS: dict[str, Camera] = {
    "side": Camera(
        eye=(0.52, -1.02, 0.58),
        target=(0.55, -0.02, 0.04),
        up=(0.0, 0.0, 1.0),
        fov=44.0,
        width=VIDEO_WIDTH,
        height=VIDEO_HEIGHT,
    ),
    "top": Camera(
        eye=TOP_CAMERA.eye,
        target=TOP_CAMERA.target,
        up=TOP_CAMERA.up,
        fov=TOP_CAMERA.fov,
        width=VIDEO_WIDTH,
        height=VIDEO_HEIGHT,
    ),
    "front": Camera(
        eye=(0.10, 0.0, 1.05),
        target=(0.62, 0.0, 0.0),
        up=(0.0, 0.0, 1.0),
        fov=50.0,
        width=VIDEO_WIDTH,
        height=VIDEO_HEIGHT,
    ),
}
CAMERA_NAMES = tuple(CAMERAS)


def jittered_camera(name: str, rng: np.random.Generator, amount: float = 1.0) -> Camera:
    """The named camera moved a little: eye by up to 6 cm, target by 3 cm, field of view by 3 deg."""
    base = CAMERAS[name]
    eye = np.array(base.eye) + rng.uniform(-0.06, 0.06, 3) * amount
    target = np.array(base.target) + rng.uniform(-0.03, 0.03, 3) * amount
    if name == "top":  # keep it looking straight down, but let it turn a little about the vertical
        eye[:2] = target[:2] + rng.uniform(-0.03, 0.03, 2) * amount
        a = float(rng.uniform(-0.12, 0.12)) * amount
        up = (math.cos(a), math.sin(a), 0.0)
    else:
        up = base.up
    fov = base.fov + float(rng.uniform(-3.0, 3.0)) * amount
    return Camera(tuple(map(float, eye)), tuple(map(float, target)), up, fov, base.width, base.height)  # type: ignore[arg-type]


@dataclass(frozen=True)
class Lighting:
    """getCameraImage's light: direction, colour, and the renderer's ambient/diffuse/specular mix."""

    direction: tuple[float, float, float] = (0.4, -0.3, 1.0)
    colour: tuple[float, float, float] = (1.0, 1.0, 1.0)
    ambient: float = 0.6
    diffuse: float = 0.35
    specular: float = 0.05
    shadow: bool = False

    @staticmethod
    def draw(rng: np.random.Generator) -> Lighting:
        az = float(rng.uniform(-math.pi, math.pi))
        el = float(rng.uniform(math.radians(35), math.radians(85)))
        direction = (math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el))
        tint = rng.uniform(-0.08, 0.08, 3)
        colour = tuple(float(np.clip(1.0 + t, 0.85, 1.0)) for t in tint)
        return Lighting(
            direction,
            colour,  # type: ignore[arg-type]
            float(rng.uniform(0.45, 0.75)),
            float(rng.uniform(0.25, 0.55)),
            float(rng.uniform(0.0, 0.15)),
            bool(rng.uniform() < 0.25),  # shadows double the render time
        )

    def camera_kwargs(self) -> dict[str, object]:
        return {
            "lightDirection": list(self.direction),
            "lightColor": list(self.colour),
            "lightAmbientCoeff": self.ambient,
            "lightDiffuseCoeff": self.diffuse,
            "lightSpecularCoeff": self.specular,
            "shadow": int(self.shadow),
        }


TABLE_COLOURS = (
    (0.55, 0.40, 0.30),  # the cell's own wood
    (0.70, 0.55, 0.38),
    (0.42, 0.30, 0.22),
    (0.62, 0.62, 0.60),
    (0.80, 0.78, 0.74),
    (0.35, 0.37, 0.40),
    (0.48, 0.52, 0.45),
)


def draw_table_colour(rng: np.random.Generator) -> tuple[float, float, float]:
    base = np.array(TABLE_COLOURS[int(rng.integers(0, len(TABLE_COLOURS)))])
    return tuple(float(v) for v in np.clip(base + rng.uniform(-0.05, 0.05, 3), 0.0, 1.0))  # type: ignore[return-value]


# --- placement -------------------------------------------------------------------------------

GAP = 0.035  # m between footprints
TRIES = 400


@dataclass(frozen=True)
class Sweep:
    """Table an object needs free around it: it is pushed `distance` m along `direction` (rad),
    and the hand comes down `behind` m behind it."""

    direction: float
    distance: float
    behind: float = 0.10


def place_objects(
    specs: Sequence[ObjectSpec],
    rng: np.random.Generator,
    *,
    fixed: Mapping[str, ObjectPose] | None = None,
    sweeps: Mapping[str, Sweep] | None = None,
    optional: Sequence[ObjectSpec] = (),
) -> list[ObjectPose]:
    """Poses for every spec (fixed ones kept), then for as many `optional` ones as find room.

    Raises ValueError when a required object finds no room.
    """
    fixed = dict(fixed or {})
    sweeps = dict(sweeps or {})
    placed: list[tuple[ObjectSpec, ObjectPose]] = []
    for spec in specs:
        if spec.name in fixed:
            placed.append((spec, fixed[spec.name]))
        elif spec.shape == "zone":
            placed.append((spec, ObjectPose(spec.name, *HAND_ZONE_CENTRE, 0.0)))
    order = sorted(
        (s for s in specs if s.name not in fixed and s.shape != "zone"), key=lambda s: -s.footprint_radius
    )
    for spec in order:
        pose = _draw(spec, rng, placed, sweeps)
        if pose is None:
            raise ValueError(f"no free place on the table for {spec.name}; use fewer or smaller objects")
        placed.append((spec, pose))
    for spec in optional:
        pose = _draw(spec, rng, placed, sweeps, tries=60)
        if pose is not None:
            placed.append((spec, pose))
    return [pose for _, pose in placed]


def _strip(spec: ObjectSpec, pose: ObjectPose, sweeps: Mapping[str, Sweep]) -> tuple[np.ndarray, np.ndarray]:
    c = np.array([pose.x, pose.y])
    sweep = sweeps.get(spec.name)
    if sweep is None:
        return c, c
    d = np.array([math.cos(sweep.direction), math.sin(sweep.direction)])
    return c - d * sweep.behind, c + d * sweep.distance


def _seg_dist(a0: np.ndarray, a1: np.ndarray, b0: np.ndarray, b1: np.ndarray) -> float:
    ts = np.linspace(0.0, 1.0, 9)
    pa = a0[None] + ts[:, None] * (a1 - a0)[None]
    pb = b0[None] + ts[:, None] * (b1 - b0)[None]
    return float(np.min(np.linalg.norm(pa[:, None] - pb[None], axis=2)))


def _draw(
    spec: ObjectSpec,
    rng: np.random.Generator,
    placed: list[tuple[ObjectSpec, ObjectPose]],
    sweeps: Mapping[str, Sweep],
    tries: int = TRIES,
) -> ObjectPose | None:
    (x0, x1), (y0, y1) = WORK_AREA
    r = spec.footprint_radius
    for _ in range(tries):
        x = float(rng.uniform(x0 + 0.5 * r, x1 - 0.5 * r))
        y = float(rng.uniform(y0 + 0.5 * r, y1 - 0.5 * r))
        pose = ObjectPose(
            spec.name, round(x, 4), round(y, 4), round(float(rng.uniform(-math.pi / 2, math.pi / 2)), 4)
        )
        mine = _strip(spec, pose, sweeps)
        end = mine[1]
        if not (0.12 < end[0] < 0.85 and -0.42 < end[1] < 0.42):
            continue
        ok = True
        for other, opose in placed:
            need = r + other.footprint_radius + GAP
            if other.shape == "zone":
                need = r + other.footprint_radius
            if _seg_dist(*mine, *_strip(other, opose, sweeps)) <= need:
                ok = False
                break
        if ok:
            return pose
    return None
