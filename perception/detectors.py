"""Detectors: an RGB image in, `Detection(cls, mask, score)` per object out, chosen by name.

    detector = make_detector("learned", classes, model=path)   # or "colour", or "oracle" (truth=...)
    detections = detector.detect(image)                         # image: (H, W, 3) uint8 RGB

- learned: the instance segmenter (perception.segmenter), trained on rendered scenes.
- colour: the OpenCV baseline: each pixel takes the nearest catalog colour or one of the table's
  own colours (k-means), then each colour's connected blobs get the class whose size fits best.
- oracle: the simulator's segmentation buffer read from a truth.json (for tests and diagnosis).

`classes` are plain values (`ClassInfo`) that mimic/ builds from the catalog; perception never
reads the catalog itself.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from perception.errors import PerceptionInputError

ROUND_SHAPES = ("sphere", "cylinder", "bottle", "plate", "bowl")


@dataclass(frozen=True)
class ClassInfo:
    """What perception needs of a catalog class: its name, shape, size [x, y, z] (m), colour rgb 0..1."""

    name: str
    shape: str
    size: tuple[float, float, float]
    colour: tuple[float, float, float]

    @property
    def has_axis(self) -> bool:
        """Round footprints and square ones have no main axis (theta is null for them)."""
        if self.shape in ROUND_SHAPES:
            return False
        return not math.isclose(self.size[0], self.size[1], rel_tol=0.02)

    @property
    def height(self) -> float:
        return float(self.size[2])


@dataclass
class Detection:
    """One object in the image: its class, its visible mask (H, W) bool, a score in 0..1."""

    cls: str
    mask: np.ndarray
    score: float
    extra: dict[str, Any] = field(default_factory=dict)


class Detector(Protocol):
    name: str

    def detect(self, image: np.ndarray) -> list[Detection]: ...


# --- oracle: the truth masks ------------------------------------------------------------------------


@dataclass(frozen=True)
class TruthObject:
    id: int
    cls: str
    instance: str
    x: float
    y: float
    z: float
    theta: float
    height: float
    pixels: int


@dataclass
class Truth:
    """A truth.json (robot.camera_truth writes them) with its label image."""

    path: Path
    image: Path
    masks: np.ndarray  # (H, W) int, 0 nothing, k the object with id k
    objects: list[TruthObject]
    camera: dict[str, Any] | None = None  # the camera that took it (eye, target, up, fov) when given

    def mask_of(self, obj: TruthObject) -> np.ndarray:
        return self.masks == obj.id


def load_truth(path: Path | str) -> Truth:
    """Read a truth.json and its masks PNG; any problem is exit 2 naming the file."""
    import cv2

    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise PerceptionInputError(
            f"cannot read the truth file ({exc.__class__.__name__}: {str(exc)[:120]})",
            "give --truth a truth.json written by `mimic sim render --truth`",
            "D001",
            str(path),
        ) from None
    try:
        objects = [
            TruthObject(
                int(o["id"]),
                str(o["class"]),
                str(o["instance"]),
                float(o["x"]),
                float(o["y"]),
                float(o.get("z", 0.0)),
                float(o["theta"]),
                float(o.get("height", 0.0)),
                int(o["pixels"]),
            )
            for o in doc["objects"]
        ]
        masks_path = path.parent / doc["masks"]
        image_path = path.parent / doc["image"]
    except (KeyError, TypeError, ValueError) as exc:
        raise PerceptionInputError(
            f"truth file lacks or mangles a field ({exc.__class__.__name__}: {exc})",
            "it needs image, masks and objects with id, class, instance, x, y, theta, pixels",
            "D002",
            str(path),
        ) from None
    masks = cv2.imread(str(masks_path), cv2.IMREAD_UNCHANGED)
    if masks is None or masks.ndim != 2:
        raise PerceptionInputError(
            f"cannot read the masks image {masks_path.name} named by the truth file",
            "it must be a 16-bit one-channel PNG beside the truth.json",
            "D003",
            str(path),
        )
    cam = doc.get("camera_params") or (doc["camera"] if isinstance(doc.get("camera"), dict) else None)
    return Truth(path, image_path, masks.astype(np.int32), objects, cam)


class OracleDetector:
    """The truth masks as detections, score 1 (objects the catalog lacks are skipped)."""

    name = "oracle"

    def __init__(self, truth: Truth, known: Sequence[str] | None = None, min_pixels: int = 1) -> None:
        self.truth = truth
        self.known = set(known) if known is not None else None
        self.min_pixels = min_pixels

    def detect(self, image: np.ndarray) -> list[Detection]:
        if image.shape[:2] != self.truth.masks.shape:
            raise PerceptionInputError(
                f"the image is {image.shape[1]}x{image.shape[0]} but its truth masks are "
                f"{self.truth.masks.shape[1]}x{self.truth.masks.shape[0]}",
                "give the truth.json rendered with this image",
                "D004",
                str(self.truth.path),
            )
        out = []
        for obj in self.truth.objects:
            if self.known is not None and obj.cls not in self.known:
                continue
            mask = self.truth.mask_of(obj)
            if int(mask.sum()) >= self.min_pixels:
                out.append(Detection(obj.cls, mask, 1.0, {"truth_id": obj.id}))
        return out


# --- colour: the OpenCV baseline --------------------------------------------------------------------

L_WEIGHT = 0.3  # shading changes lightness far more than hue: weigh L less
COLOUR_SCALE = 12.0  # Lab units of colour mismatch that cost as much as a factor e in area
MERGE_LAB = 14.0  # classes whose colours are this close (Lab units) share pixels; size tells them apart
MIN_BLOB_PIXELS = 40
BACKGROUND_SHARE = 0.06  # a k-means cluster holding this share of the image is table, not object


class ColourDetector:
    """Nearest-colour pixel labels, connected blobs, the class of the best-fitting size."""

    name = "colour"

    def __init__(self, classes: Sequence[ClassInfo], pixels_per_metre: float) -> None:
        import cv2

        self.classes = [c for c in classes if c.shape != "zone" or c.name != "table"]
        self.ppm = pixels_per_metre
        rgb = np.array([[c.colour for c in self.classes]], np.float32)
        self.lab = cv2.cvtColor(rgb, cv2.COLOR_RGB2LAB).reshape(-1, 3)  # float input: L 0..100
        # groups of classes with near-identical colours: one prototype each
        self.groups: list[list[int]] = []
        for i in range(len(self.classes)):
            for g in self.groups:
                if _lab_distance(self.lab[g[0]], self.lab[i]) < MERGE_LAB:
                    g.append(i)
                    break
            else:
                self.groups.append([i])

    def detect(self, image: np.ndarray) -> list[Detection]:
        import cv2

        lab = cv2.cvtColor(image.astype(np.float32) / 255.0, cv2.COLOR_RGB2LAB)
        h, w = lab.shape[:2]
        flat = lab.reshape(-1, 3)
        sample = flat[:: max(1, flat.shape[0] // 6000)].astype(np.float32)
        k = 5
        criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 20, 0.5)
        cv2.setRNGSeed(0)
        _, labels, centres = cv2.kmeans(sample, k, None, criteria, 2, cv2.KMEANS_PP_CENTERS)
        share = np.bincount(labels.ravel(), minlength=k) / labels.size
        background = centres[share >= BACKGROUND_SHARE]
        protos = np.concatenate([np.array([self.lab[g[0]] for g in self.groups]), background]).astype(
            np.float32
        )
        weight = np.array([L_WEIGHT, 1.0, 1.0], np.float32)
        x, q = flat * weight, protos * weight
        # |x - q|^2 = |x|^2 - 2 x.q + |q|^2; |x|^2 is the same for every prototype: one matrix product
        nearest = ((q * q).sum(1)[None, :] - 2.0 * (x @ q.T)).argmin(axis=1).reshape(h, w)
        # thin marks (the hand zone's outline) and speckles go; then blobs of any object colour
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (5, 5))
        fg = cv2.morphologyEx((nearest < len(self.groups)).astype(np.uint8), cv2.MORPH_OPEN, kernel)
        n, comp, stats, _ = cv2.connectedComponentsWithStats(fg, connectivity=8)
        out = []
        for j in range(1, n):
            x0, y0, bw, bh, area = (int(v) for v in stats[j])
            if area < MIN_BLOB_PIXELS:
                continue
            cut = x0 == 0 or y0 == 0 or x0 + bw == w or y0 + bh == h  # the sensor judges those
            mask = comp == j
            best, fit = self._best_class(mask, lab)  # touching objects stay one blob: the baseline's limit
            if fit > 0.1:
                out.append(Detection(self.classes[best].name, mask, round(fit, 4), {"cut": cut}))
        return out

    def _best_class(self, mask: np.ndarray, lab: np.ndarray) -> tuple[int, float]:
        """The class whose colour (the blob's median), expected area and elongation fit best; a fit 0..1."""
        vs, us = np.nonzero(mask)
        area = us.size
        cov = np.cov(np.stack([us, vs]).astype(float)) if us.size > 2 else np.eye(2)
        ev = np.sort(np.linalg.eigvalsh(cov))
        elong = math.sqrt(max(ev[1], 1e-6) / max(ev[0], 1e-6))
        colour = np.median(lab[vs, us], axis=0)
        best, best_cost = 0, math.inf
        for i, c in enumerate(self.classes):
            sx, sy, sz = c.size
            scale = self.ppm / max(1e-3, 1.0 - 0.5 * sz)  # nearer the camera looks bigger (1 m camera)
            expected = max(1.0, sx * sy * scale * scale * (math.pi / 4 if c.shape != "box" else 1.0))
            cost = (
                _lab_distance(colour, self.lab[i]) / COLOUR_SCALE
                + abs(math.log(area / expected))
                + 0.5 * abs(math.log(elong / max(1.0, sx / max(sy, 1e-3))))
            )
            if cost < best_cost:
                best, best_cost = i, cost
        return best, math.exp(-best_cost)


def _lab_distance(a: np.ndarray, b: np.ndarray) -> float:
    d = (np.asarray(a, float) - np.asarray(b, float)) * np.array([L_WEIGHT, 1.0, 1.0])
    return float(np.sqrt((d * d).sum()))


# --- the registry -----------------------------------------------------------------------------------


def _learned(classes: Sequence[ClassInfo], **kw: Any) -> Detector:
    from perception.segmenter import LearnedDetector

    return LearnedDetector.from_file(kw["model"], **{k: v for k, v in kw.items() if k in ("threads",)})


def _colour(classes: Sequence[ClassInfo], **kw: Any) -> Detector:
    return ColourDetector(classes, float(kw.get("pixels_per_metre", 564.0)))


def _oracle(classes: Sequence[ClassInfo], **kw: Any) -> Detector:
    truth = kw.get("truth")
    if truth is None:
        raise PerceptionInputError(
            "the oracle detector needs the image's truth", "give --truth truth.json", "D005"
        )
    return OracleDetector(truth if isinstance(truth, Truth) else load_truth(truth), [c.name for c in classes])


DETECTORS: dict[str, Callable[..., Detector]] = {"learned": _learned, "colour": _colour, "oracle": _oracle}


def make_detector(name: str, classes: Sequence[ClassInfo], **kw: Any) -> Detector:
    """The detector called `name` (one of DETECTORS), built for these classes."""
    if name not in DETECTORS:
        raise PerceptionInputError(
            f"unknown detector {name!r}", f"choose one of {', '.join(DETECTORS)}", "D006"
        )
    return DETECTORS[name](classes, **kw)
