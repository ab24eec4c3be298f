"""Wiring for `mimic sense`: a workspace image becomes objects with poses in the robot's base frame.

The catalog (kb) gives each class's shape, size and colour; perception receives them as plain
`ClassInfo` values. A detector (learned by default) finds masks; perception.pose turns each mask
into a footprint centre and a yaw through the calibration (the bundled top camera unless one is
given), correcting for the object's height with the height factor fitted when the segmenter was
trained (stored in its model file and beside it in segmenter.json; mid-height when unknown).

Instance names follow the planner: the first of a class is `apple`, then `apple#2`, ... in the
order of decreasing score (ties: smaller x first), and the JSON lists objects in that order.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from mimic.config import BUNDLED_DOMAINS

if TYPE_CHECKING:
    from perception.calibration import Calibration
    from perception.detectors import ClassInfo, Detection

CAMERAS_DIR = BUNDLED_DOMAINS / "cameras"
TOP_CAMERA_FILE = CAMERAS_DIR / "top.yaml"
MODELS_DIR = Path(__file__).resolve().parent.parent / "perception" / "models"
FACTORS_FILE = MODELS_DIR / "segmenter.json"  # the bundled model's height factors and test figures
# pybullet's tiny renderer draws the principal point at (W/2, H/2 - 1) in pixel-index coordinates,
# half a pixel off OpenCV's centre each way (measured: the mask means of 600 rendered objects against
# their true poses; with it the oracle's median centre error drops from 1.2 to 0.55 mm).
RENDERER_OFFSET = (0.5, -0.5)
ONE_COLOUR_RANGE = 3  # an image whose channels all vary by less than this (0..255) shows nothing
# m: a detection centred this near the base frame's z axis is the robot's own base and parked arm
# (a self filter, as MoveIt's for point clouds); the UR5 cannot act there and no scene puts anything
# there (the nearest object in 3,300 rendered scenes stands 0.21 m away)
SELF_RADIUS = 0.18


# --- the bundled top camera --------------------------------------------------------------------------


def top_camera_calibration() -> Calibration:
    """The simulated top camera's calibration, from robot.world.TOP_CAMERA's known pose."""
    from perception.calibration import Calibration
    from robot.world import TOP_CAMERA as cam

    return Calibration.from_camera(
        cam.eye, cam.target, cam.up, cam.fov, cam.width, cam.height, "top", RENDERER_OFFSET
    )


def write_top_camera(path: Path = TOP_CAMERA_FILE) -> None:
    """Write domains/cameras/top.yaml (a test checks that the bundled file matches)."""
    from perception.calibration import write_calibration

    write_calibration(path, top_camera_calibration())


def calibration_of_truth(truth_path: Path, fallback: Calibration | None = None) -> Calibration:
    """The camera that took a rendered image (its truth.json's camera_params), else `fallback`."""
    from perception.calibration import Calibration, load_calibration

    doc = json.loads(Path(truth_path).read_text(encoding="utf-8"))
    params = doc.get("camera_params")
    if not isinstance(params, dict):
        return fallback or load_calibration(TOP_CAMERA_FILE)
    return Calibration.from_camera(
        params["eye"],
        params["target"],
        params["up"],
        float(params["fov"]),
        int(doc.get("width", 600)),
        int(doc.get("height", 600)),
        str(doc.get("camera", "top")),
        RENDERER_OFFSET,
    )


# --- the catalog as plain values -----------------------------------------------------------------------


def catalog_classes(domains: Path = BUNDLED_DOMAINS) -> list[ClassInfo]:
    """Every catalog class a camera can see (the table itself is not an object)."""
    from kb.catalog import load_catalog
    from perception.detectors import ClassInfo

    catalog = load_catalog(Path(domains) / "objects.yaml")
    return [
        ClassInfo(
            c.name,
            c.shape,
            (float(c.size[0]), float(c.size[1]), float(c.size[2])),
            (float(c.colour[0]), float(c.colour[1]), float(c.colour[2])),
        )
        for c in catalog.classes.values()
        if c.name != "table"
    ]


# --- results -------------------------------------------------------------------------------------------


@dataclass
class SensedObject:
    cls: str
    instance: str
    x: float
    y: float
    theta: float | None
    score: float
    pixel: tuple[float, float]
    mask: np.ndarray = field(repr=False)
    image_theta: float | None = None
    sides: float | None = None  # a square footprint's side yaw, (-pi/4, pi/4]: it has no main axis

    @property
    def yaw(self) -> float:
        """The yaw a scene file and the robot use: the main axis, else a square's sides (it is
        grasped across two faces and laid square), else 0."""
        return self.theta if self.theta is not None else self.sides if self.sides is not None else 0.0

    def to_json(self) -> dict[str, Any]:
        doc = {
            "class": self.cls,
            "instance": self.instance,
            "x": round(self.x, 4),
            "y": round(self.y, 4),
            "theta": None if self.theta is None else round(self.theta, 4),
            "score": round(self.score, 4),
            "pixel": [round(self.pixel[0], 2), round(self.pixel[1], 2)],
        }
        if self.sides is not None:
            doc["sides"] = round(self.sides, 4)
        return doc


@dataclass
class SenseResult:
    image: str
    detector: str
    objects: list[SensedObject]
    unknown_classes: list[str] = field(default_factory=list)
    ignored: list[dict[str, Any]] = field(default_factory=list)  # detections left out: class, why

    def to_json(self) -> dict[str, Any]:
        doc: dict[str, Any] = {
            "image": self.image,
            "detector": self.detector,
            "objects": [o.to_json() for o in self.objects],
        }
        if self.unknown_classes:
            doc["unknown_classes"] = self.unknown_classes
        if self.ignored:
            doc["ignored"] = self.ignored
        return doc


# --- the pipeline --------------------------------------------------------------------------------------


def read_image(path: Path) -> np.ndarray:
    """An RGB uint8 image from a file; anything else is exit 2."""
    import cv2

    from perception.errors import PerceptionInputError

    path = Path(path)
    if not path.is_file():
        raise PerceptionInputError("image not found", "give an existing PNG or JPEG file", "S101", str(path))
    data = np.fromfile(str(path), dtype=np.uint8)
    image = cv2.imdecode(data, cv2.IMREAD_COLOR) if data.size else None
    if image is None:
        raise PerceptionInputError(
            "not an image OpenCV can read",
            "give a PNG or JPEG, e.g. from `mimic sim render`",
            "S102",
            str(path),
        )
    return np.ascontiguousarray(image[:, :, ::-1])


def load_factors(path: Path | None = None) -> dict[str, float]:
    """Height factors per class from a segmenter.json (the bundled one by default); {} when none."""
    path = path or FACTORS_FILE
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
        return {str(k): float(v) for k, v in doc.get("height_factors", {}).items()}
    except (OSError, ValueError, AttributeError, TypeError):
        return {}


def poses(
    detections: Sequence[Detection],
    classes: dict[str, ClassInfo],
    cal: Calibration,
    factors: dict[str, float],
    ignored: list[dict[str, Any]] | None = None,
) -> list[SensedObject]:
    """Each detection's pose in the base frame, named and ordered as the planner names instances.

    Left out, and said in `ignored` when given: an object cut by the image border (its centre would
    be wrong; a zone, a fixed mark of the cell such as the person's hand at the image's edge, is
    kept) and anything centred on the robot's own base (SELF_RADIUS). A ball or a cube whose outline
    shows the other kind takes the network's candidate of that kind, and fragments of one object are
    joined first (perception.catalog_checks)."""
    from perception.catalog_checks import checked_class, joined_fragments, seen_whole
    from perception.pose import MID_HEIGHT, mask_pose, side_angle, table_angle, to_table, wrap_quarter

    def leave(det: Detection, why: str) -> None:
        if ignored is not None:
            ignored.append({"class": det.cls, "score": round(float(det.score), 4), "why": why})

    found = joined_fragments(list(detections), classes, cal.pixels_per_metre)
    if not found:
        return []
    detected = np.logical_or.reduce([d.mask for d in found])
    rows = []
    for det in found:
        cls = checked_class(det, classes)
        if cls != det.cls:
            det = replace(det, cls=cls, extra={**det.extra, "network_class": det.cls})
        info = classes.get(det.cls)
        if info is None:
            continue
        if det.extra.get("cut") and info.shape != "zone":
            leave(det, "cut by the image border")
            continue
        pp = mask_pose(seen_whole(det.mask, detected, info), info.has_axis)
        if pp is None:
            continue
        factor = factors.get(det.cls, MID_HEIGHT)
        tp = to_table(pp, cal, info.height, factor)
        if math.hypot(tp.x, tp.y) < SELF_RADIUS:
            leave(det, f"on the robot's own base ({math.hypot(tp.x, tp.y):.2f} m from its axis)")
            continue
        sides = None
        if info.shape == "box" and not info.has_axis and (angle := side_angle(det.mask)) is not None:
            sides = wrap_quarter(table_angle(pp.u, pp.v, angle, cal, factor * info.height))
        rows.append(
            SensedObject(
                det.cls,
                det.cls,
                tp.x,
                tp.y,
                tp.theta,
                float(det.score),
                (pp.u, pp.v),
                det.mask,
                pp.theta,
                sides,
            )
        )
    rows.sort(key=lambda o: (-o.score, o.x, o.y))
    count: dict[str, int] = {}
    for o in rows:
        count[o.cls] = count.get(o.cls, 0) + 1
        o.instance = o.cls if count[o.cls] == 1 else f"{o.cls}#{count[o.cls]}"
    return rows


@dataclass
class Sensor:
    """A detector with everything it needs to turn images into sensed objects."""

    detector: Any
    classes: dict[str, ClassInfo]
    calibration: Calibration
    factors: dict[str, float]
    unknown_classes: list[str]

    def sense_array(self, image: np.ndarray, name: str = "<image>") -> SenseResult:
        from perception.errors import PerceptionInputError

        cal = self.calibration
        if image.shape[1] != cal.width or image.shape[0] != cal.height:
            raise PerceptionInputError(
                f"the image is {image.shape[1]}x{image.shape[0]} but the calibration is for "
                f"{cal.width}x{cal.height}",
                "give the calibration of the camera that took it",
                "S103",
                name,
            )
        if int(np.ptp(image.reshape(-1, 3), axis=0).max()) < ONE_COLOUR_RANGE:
            return SenseResult(name, self.detector.name, [], self.unknown_classes)  # nothing to see
        ignored: list[dict[str, Any]] = []
        objects = poses(self.detector.detect(image), self.classes, cal, self.factors, ignored)
        return SenseResult(name, self.detector.name, objects, self.unknown_classes, ignored)


def make_sensor(
    detector: str = "learned",
    *,
    calibration: Path | Calibration | None = None,
    truth: Path | None = None,
    model: Path | None = None,
    domains: Path = BUNDLED_DOMAINS,
) -> Sensor:
    from perception.calibration import Calibration, load_calibration
    from perception.detectors import make_detector

    infos = catalog_classes(domains)
    classes = {c.name: c for c in infos}
    if isinstance(calibration, Calibration):
        cal = calibration
    else:
        cal = load_calibration(calibration if calibration is not None else TOP_CAMERA_FILE)
    det = make_detector(detector, infos, model=model, truth=truth, pixels_per_metre=cal.pixels_per_metre)
    unknown: list[str] = []
    if detector == "learned":
        factors = det.height_factors  # type: ignore[attr-defined]
        unknown = sorted(set(classes) - set(det.classes))  # type: ignore[attr-defined]
    else:
        factors = load_factors()
    return Sensor(det, classes, cal, factors, unknown)


def sense(image_path: Path, sensor: Sensor) -> SenseResult:
    return sensor.sense_array(read_image(image_path), str(image_path))


# --- outputs -------------------------------------------------------------------------------------------


def write_sensed_scene(path: Path, result: SenseResult) -> list[str]:
    """The scene format mimic/scenes.py reads (theta the object's `yaw`), atomically.

    Returns the warnings: objects sensed off the table are left out (a scene file cannot hold them),
    and with nothing left no file is written (a scene needs one object at least).
    """
    from mimic.scenes import TABLE_X, TABLE_Y, write_scene
    from robot.scenes import ObjectPose, Scene

    warnings, objs = [], []
    for o in result.objects:
        if TABLE_X[0] <= o.x <= TABLE_X[1] and TABLE_Y[0] <= o.y <= TABLE_Y[1]:
            objs.append(ObjectPose(o.instance, o.x, o.y, o.yaw))
        else:
            warnings.append(f"{o.instance} at x {o.x:.3f}, y {o.y:.3f} is off the table: left out of {path}")
    if not objs:
        return [*warnings, f"no objects on the table: {path} not written"]
    write_scene(path, Scene(tuple(objs), None))
    return warnings


def draw_figure(image: np.ndarray, result: SenseResult, path: Path) -> None:
    """The paper's Fig. 4: masks tinted, centres, main axes, class and score; written atomically."""
    import cv2

    out = image.astype(np.float32).copy()
    rng = np.random.default_rng(1)
    for o in result.objects:
        colour = rng.uniform(60, 255, 3)
        out[o.mask] = 0.45 * out[o.mask] + 0.55 * colour
    canvas = np.ascontiguousarray(out.clip(0, 255).astype(np.uint8))
    for o in result.objects:
        u, v = int(round(o.pixel[0])), int(round(o.pixel[1]))
        contours, _ = cv2.findContours(o.mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        cv2.drawContours(canvas, contours, -1, (255, 255, 255), 1)
        if o.image_theta is not None:
            half = 0.5 * math.sqrt(float(o.mask.sum()))
            du, dv = half * math.cos(o.image_theta), half * math.sin(o.image_theta)
            cv2.line(canvas, (int(u - du), int(v - dv)), (int(u + du), int(v + dv)), (0, 0, 0), 2)
        cv2.circle(canvas, (u, v), 4, (0, 0, 0), -1)
        cv2.circle(canvas, (u, v), 2, (255, 255, 255), -1)
        label = f"{o.instance} {o.score:.2f}"
        cv2.putText(canvas, label, (u + 6, v - 6), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 2, cv2.LINE_AA)
        cv2.putText(
            canvas, label, (u + 6, v - 6), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (255, 255, 255), 1, cv2.LINE_AA
        )
    from mimic.render import write_png

    write_png(Path(path), canvas)
