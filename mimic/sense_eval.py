"""How well `sense` sees: detectors measured against a scene data set's truth, per class.

`evaluate(data_dir, split, detectors)` runs each detector on the same images of one split and
matches its detections to the true objects by mask IoU (one to one, greedily from the best pair,
IoU >= 0.5). A true object with fewer than MIN_PIXELS visible pixels is ignored (finding it is no
credit, missing it no fault). Per class: precision and recall (a match of the wrong class is both a
miss and a false detection), the visible mask IoU's median, the footprint centre error (mm) median
and 95th percentile, and the theta error mod pi (deg) median for classes with a main axis. Each
image is sensed with the camera that took it (its truth's camera_params), as a calibrated real
camera would be.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

MIN_PIXELS = 50  # visible pixels below which a true object is too hidden to count
MATCH_IOU = 0.5


@dataclass
class ClassStats:
    tp: int = 0
    fp: int = 0
    fn: int = 0
    iou: list[float] = field(default_factory=list)
    centre_mm: list[float] = field(default_factory=list)
    theta_deg: list[float] = field(default_factory=list)
    confused: dict[str, int] = field(default_factory=dict)  # true objects of this class taken for another

    def to_json(self) -> dict[str, Any]:
        return {
            "n": self.tp + self.fn,
            "tp": self.tp,
            "fp": self.fp,
            "fn": self.fn,
            "precision": _ratio(self.tp, self.tp + self.fp),
            "recall": _ratio(self.tp, self.tp + self.fn),
            "iou_median": _q(self.iou, 0.5, 4),
            "centre_mm_median": _q(self.centre_mm, 0.5, 2),
            "centre_mm_p95": _q(self.centre_mm, 0.95, 2),
            "theta_deg_median": _q(self.theta_deg, 0.5, 2),
            "taken_for": dict(sorted(self.confused.items(), key=lambda kv: -kv[1])),
        }

    def add(self, other: ClassStats) -> None:
        self.tp += other.tp
        self.fp += other.fp
        self.fn += other.fn
        self.iou += other.iou
        self.centre_mm += other.centre_mm
        self.theta_deg += other.theta_deg
        for k, v in other.confused.items():
            self.confused[k] = self.confused.get(k, 0) + v


def _ratio(a: int, b: int) -> float | None:
    return round(a / b, 4) if b else None


def _q(values: Sequence[float], q: float, digits: int) -> float | None:
    return round(float(np.quantile(values, q)), digits) if values else None


@dataclass
class DetectorReport:
    detector: str
    images: int
    seconds: float
    per_class: dict[str, ClassStats]

    def total(self) -> ClassStats:
        out = ClassStats()
        for s in self.per_class.values():
            out.add(s)
        return out

    def to_json(self) -> dict[str, Any]:
        per = {c: s.to_json() for c, s in sorted(self.per_class.items())}
        prec = [v["precision"] for v in per.values() if v["precision"] is not None]
        rec = [v["recall"] for v in per.values() if v["recall"] is not None]
        return {
            "detector": self.detector,
            "images": self.images,
            "images_per_s": round(self.images / self.seconds, 2) if self.seconds else None,
            "all": self.total().to_json(),
            "min_class_precision": min(prec) if prec else None,
            "min_class_recall": min(rec) if rec else None,
            "per_class": per,
        }


def match(pred: Sequence[np.ndarray], truth: Sequence[np.ndarray]) -> list[tuple[int, int, float]]:
    """(pred index, truth index, IoU) pairs, one to one, greedily from the highest IoU >= MATCH_IOU."""
    if not pred or not truth:
        return []
    pa = np.array([p.sum() for p in pred], float)
    ta = np.array([t.sum() for t in truth], float)
    inter = np.zeros((len(pred), len(truth)))
    for j, t in enumerate(truth):
        ys, xs = np.nonzero(t)
        for i, p in enumerate(pred):
            inter[i, j] = p[ys, xs].sum()
    iou = inter / np.maximum(1.0, pa[:, None] + ta[None, :] - inter)
    pairs = []
    used_p, used_t = set(), set()
    for flat in np.argsort(-iou, axis=None):
        i, j = divmod(int(flat), len(truth))
        if iou[i, j] < MATCH_IOU:
            break
        if i in used_p or j in used_t:
            continue
        used_p.add(i)
        used_t.add(j)
        pairs.append((i, j, float(iou[i, j])))
    return pairs


def score_image(sensed: Sequence[Any], truth: Any, has_axis: dict[str, bool]) -> dict[str, ClassStats]:
    """Per-class counts and errors for one image (sensed: mimic.sense.SensedObject)."""
    from perception.pose import axis_error

    stats: dict[str, ClassStats] = {}

    def of(cls: str) -> ClassStats:
        return stats.setdefault(cls, ClassStats())

    objs = truth.objects
    tmasks = [truth.mask_of(o) for o in objs]
    ignored = {j for j, o in enumerate(objs) if o.pixels < MIN_PIXELS}
    pairs = match([s.mask for s in sensed], tmasks)
    matched_p = {i: (j, iou) for i, j, iou in pairs}
    matched_t = {j for _, j, _ in pairs}
    for i, s in enumerate(sensed):
        if i not in matched_p:
            of(s.cls).fp += 1
            continue
        j, iou = matched_p[i]
        if j in ignored:
            continue
        t = objs[j]
        if s.cls != t.cls:
            of(s.cls).fp += 1
            of(t.cls).fn += 1
            of(t.cls).confused[s.cls] = of(t.cls).confused.get(s.cls, 0) + 1
            continue
        st = of(t.cls)
        st.tp += 1
        st.iou.append(iou)
        st.centre_mm.append(1000.0 * math.hypot(s.x - t.x, s.y - t.y))
        if has_axis.get(t.cls) and s.theta is not None:
            st.theta_deg.append(math.degrees(axis_error(s.theta, t.theta)))
    for j, t in enumerate(objs):
        if j not in matched_t and j not in ignored:
            of(t.cls).fn += 1
    return stats


def evaluate(
    data_dir: Path,
    split: str,
    detectors: Sequence[str],
    make_sensor: Callable[..., Any],
    *,
    limit: int | None = None,
    progress: Callable[[str, int, int], None] | None = None,
) -> list[DetectorReport]:
    """Each detector on the same images of `split`; make_sensor(name, calibration=, truth=) builds one."""
    from mimic.sense import calibration_of_truth, read_image
    from perception.detectors import OracleDetector, load_truth
    from perception.train_segmenter import read_manifest

    items = [i for i in read_manifest(Path(data_dir)) if i.split == split][: limit or None]
    if not items:
        from perception.errors import PerceptionInputError

        raise PerceptionInputError(
            f"the data set has no {split!r} images",
            "render a data set with `mimic dataset scenes`",
            "S110",
            str(data_dir),
        )
    images = [(read_image(i.image), load_truth(i.truth), calibration_of_truth(i.truth)) for i in items]
    reports = []
    for name in detectors:
        sensor = make_sensor(name, truth=images[0][1])
        has_axis = {c: info.has_axis for c, info in sensor.classes.items()}
        per: dict[str, ClassStats] = {}
        seconds = 0.0
        for k, (image, truth, cal) in enumerate(images):
            sensor.calibration = cal
            if name == "oracle":
                sensor.detector = OracleDetector(truth, list(sensor.classes))
            t0 = time.perf_counter()
            result = sensor.sense_array(image, str(truth.image))
            seconds += time.perf_counter() - t0
            for cls, st in score_image(result.objects, truth, has_axis).items():
                per.setdefault(cls, ClassStats()).add(st)
            if progress:
                progress(name, k + 1, len(images))
        reports.append(DetectorReport(name, len(images), seconds, per))
    return reports


def table(reports: Sequence[DetectorReport]) -> str:
    """A plain-text table per detector (the one `mimic sense --evaluate` prints without --json)."""
    lines = []
    for r in reports:
        doc = r.to_json()
        lines.append(f"{r.detector}: {r.images} images, {doc['images_per_s']} images/s")
        lines.append(
            f"  {'class':<14}{'n':>5}{'prec':>8}{'recall':>8}{'IoU':>7}{'c50mm':>7}{'c95mm':>7}{'th50°':>7}"
        )
        for cls, s in [*doc["per_class"].items(), ("ALL", doc["all"])]:
            lines.append(
                f"  {cls:<14}{s['n']:>5}{_f(s['precision']):>8}{_f(s['recall']):>8}{_f(s['iou_median']):>7}"
                f"{_f(s['centre_mm_median'], 1):>7}{_f(s['centre_mm_p95'], 1):>7}"
                f"{_f(s['theta_deg_median'], 1):>7}"
            )
    return "\n".join(lines)


def _f(v: float | None, digits: int = 3) -> str:
    return "-" if v is None else f"{v:.{digits}f}"
