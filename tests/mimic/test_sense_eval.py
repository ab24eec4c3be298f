"""The sensing evaluation: matching by mask IoU, per-class counts, errors, confusions, ignored objects."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from mimic.sense import SensedObject
from mimic.sense_eval import ClassStats, DetectorReport, match, score_image
from perception.detectors import Truth, TruthObject


def box(r0: int, c0: int, n: int = 20) -> np.ndarray:
    m = np.zeros((100, 100), bool)
    m[r0 : r0 + n, c0 : c0 + n] = True
    return m


def truth_of(objects: list[tuple[str, np.ndarray, float, float, float]]) -> Truth:
    masks = np.zeros((100, 100), np.int32)
    objs = []
    for k, (cls, m, x, y, th) in enumerate(objects, start=1):
        masks[m] = k
        objs.append(TruthObject(k, cls, cls, x, y, 0.0, th, 0.05, int(m.sum())))
    return Truth(Path("t.json"), Path("t.png"), masks, objs)


def sensed(cls: str, m: np.ndarray, x: float, y: float, th: float | None) -> SensedObject:
    vs, us = np.nonzero(m)
    return SensedObject(cls, cls, x, y, th, 0.9, (float(us.mean()), float(vs.mean())), m, th)


def test_match_is_one_to_one_by_iou() -> None:
    a, b = box(0, 0), box(0, 30)
    pairs = match([b, a, box(60, 60)], [a, b])
    assert sorted((i, j) for i, j, _ in pairs) == [(0, 1), (1, 0)]
    assert all(iou == 1.0 for *_, iou in pairs)


def test_counts_errors_and_confusions() -> None:
    truth = truth_of(
        [
            ("banana", box(0, 0), 0.5, 0.0, 0.2),
            ("apple", box(0, 40), 0.6, 0.1, 0.0),
            ("tomato", box(50, 0), 0.4, -0.1, 0.0),
            ("grape", box(80, 80, 5), 0.45, 0.2, 0.0),  # 25 pixels: too hidden to count
        ]
    )
    found = [
        sensed("banana", box(0, 0), 0.502, 0.0, 0.2 + math.radians(2)),
        sensed("tomato", box(0, 40), 0.6, 0.1, None),  # an apple taken for a tomato
        sensed("grape", box(80, 80, 5), 0.45, 0.2, None),  # matches the ignored grape: no credit, no fault
        sensed("cup", box(50, 60), 0.3, 0.0, None),  # nothing there
    ]
    stats = score_image(found, truth, {"banana": True, "apple": False, "tomato": False, "grape": True})
    assert (stats["banana"].tp, stats["banana"].fp, stats["banana"].fn) == (1, 0, 0)
    assert abs(stats["banana"].centre_mm[0] - 2.0) < 1e-6 and abs(stats["banana"].theta_deg[0] - 2.0) < 1e-6
    assert stats["apple"].fn == 1 and stats["apple"].confused == {"tomato": 1}
    assert stats["tomato"].fp == 1 and stats["tomato"].fn == 1  # its own was missed
    assert stats["cup"].fp == 1
    assert "grape" not in stats
    report = DetectorReport("x", 1, 0.5, stats)
    doc = report.to_json()
    assert doc["per_class"]["banana"]["precision"] == 1.0 and doc["per_class"]["apple"]["recall"] == 0.0
    assert doc["per_class"]["apple"]["taken_for"] == {"tomato": 1}
    assert doc["images_per_s"] == 2.0
    total = report.total()
    assert isinstance(total, ClassStats) and total.tp == 1 and total.fn == 2 and total.fp == 2
