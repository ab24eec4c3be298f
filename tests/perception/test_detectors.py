"""Detectors behind one interface: the colour baseline, the oracle's truth masks, the registry."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from perception.detectors import (
    DETECTORS,
    ClassInfo,
    ColourDetector,
    Detection,
    OracleDetector,
    load_truth,
    make_detector,
)
from perception.errors import PerceptionInputError

PPM = 564.2  # pixels per metre on the table for the top camera
APPLE = ClassInfo("apple", "sphere", (0.07, 0.07, 0.07), (0.80, 0.10, 0.10))
BANANA = ClassInfo("banana", "capsule", (0.16, 0.035, 0.035), (0.95, 0.85, 0.20))
BLOCK = ClassInfo("green-block", "box", (0.05, 0.05, 0.05), (0.10, 0.70, 0.20))
CLASSES = [APPLE, BANANA, BLOCK]


def bgr(c: ClassInfo) -> tuple[int, int, int]:
    r, g, b = (int(255 * v) for v in c.colour)
    return (r, g, b)  # drawn into an RGB array


def workspace() -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """A brown table with an apple, a banana and a green block drawn at their top-camera sizes."""
    image = np.zeros((600, 600, 3), np.uint8)
    image[:] = (140, 102, 76)
    image[150:450, 130:470] = (158, 120, 92)  # the lighter work-area patch
    masks = {}
    layer = np.zeros((600, 600), np.uint8)
    cv2.circle(layer, (200, 300), int(0.035 * PPM / (1 - 0.035)), 1, -1)
    masks["apple"] = layer.astype(bool)
    layer = np.zeros((600, 600), np.uint8)
    cv2.ellipse(layer, (380, 220), (int(0.08 * PPM), int(0.0175 * PPM)), 30, 0, 360, 1, -1)
    masks["banana"] = layer.astype(bool)
    layer = np.zeros((600, 600), np.uint8)
    side = int(0.05 * PPM / (1 - 0.025))
    layer[380 : 380 + side, 330 : 330 + side] = 1
    masks["green-block"] = layer.astype(bool)
    for c in CLASSES:
        image[masks[c.name]] = bgr(c)
    return image, masks


def test_every_detector_is_registered_by_name() -> None:
    assert set(DETECTORS) == {"learned", "colour", "oracle"}
    with pytest.raises(PerceptionInputError, match="unknown detector") as info:
        make_detector("sift", CLASSES)
    assert info.value.exit_code == 2
    with pytest.raises(PerceptionInputError, match="needs the image's truth"):
        make_detector("oracle", CLASSES)


def test_colour_detector_finds_objects_by_colour_and_size() -> None:
    image, masks = workspace()
    det = make_detector("colour", CLASSES, pixels_per_metre=PPM)
    found = det.detect(image)
    assert all(isinstance(d, Detection) and d.mask.shape == (600, 600) and 0 < d.score <= 1 for d in found)
    by_class = {d.cls: d for d in found}
    assert set(by_class) == {"apple", "banana", "green-block"}
    for name, mask in masks.items():
        got = by_class[name].mask
        assert (got & mask).sum() / (got | mask).sum() > 0.85


def test_colour_detector_tells_similar_colours_apart_by_size() -> None:
    tomato = ClassInfo("tomato", "sphere", (0.06, 0.06, 0.06), (0.90, 0.15, 0.10))
    det = ColourDetector([APPLE, tomato], PPM)
    image = np.full((600, 600, 3), (140, 102, 76), np.uint8)
    cv2.circle(image, (200, 300), int(0.035 * PPM / (1 - 0.035)), (204, 26, 26), -1)
    cv2.circle(image, (420, 300), int(0.030 * PPM / (1 - 0.03)), (230, 38, 26), -1)
    found = sorted(det.detect(image), key=lambda d: np.nonzero(d.mask)[1].mean())
    assert [d.cls for d in found] == ["apple", "tomato"]


def test_colour_detector_on_a_blank_table_finds_nothing() -> None:
    det = ColourDetector(CLASSES, PPM)
    assert det.detect(np.full((600, 600, 3), (140, 102, 76), np.uint8)) == []


def write_truth(folder: Path, masks: dict[str, np.ndarray]) -> Path:
    label = np.zeros((600, 600), np.uint16)
    objects = []
    for k, (name, mask) in enumerate(masks.items(), start=1):
        label[mask] = k
        vs, us = np.nonzero(mask)
        objects.append(
            {
                "id": k,
                "class": name,
                "instance": name,
                "x": 0.5,
                "y": 0.0,
                "z": 0.0,
                "theta": 0.0,
                "height": 0.05,
                "pixels": int(mask.sum()),
                "pixel": [float(us.mean()), float(vs.mean())],
                "bbox": [0, 0, 1, 1],
            }
        )
    cv2.imwrite(str(folder / "t.masks.png"), label)
    doc = {
        "version": 1,
        "image": "t.png",
        "camera": "top",
        "width": 600,
        "height": 600,
        "masks": "t.masks.png",
        "objects": objects,
    }
    path = folder / "t.truth.json"
    path.write_text(json.dumps(doc))
    return path


def test_oracle_returns_the_truth_masks(tmp_path: Path) -> None:
    image, masks = workspace()
    truth = load_truth(write_truth(tmp_path, masks))
    det = make_detector("oracle", CLASSES, truth=truth)
    found = det.detect(image)
    assert [d.cls for d in found] == list(masks)
    assert all(np.array_equal(d.mask, masks[d.cls]) and d.score == 1.0 for d in found)
    only = OracleDetector(truth, known=["apple"])
    assert [d.cls for d in only.detect(image)] == ["apple"]
    with pytest.raises(PerceptionInputError, match="truth masks are 600x600") as info:
        det.detect(image[:300])
    assert info.value.exit_code == 2


def test_bad_truth_files(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(PerceptionInputError, match="cannot read the truth file") as info:
        load_truth(bad)
    assert info.value.where == str(bad)
    bad.write_text(json.dumps({"version": 1, "objects": [{"id": 1}]}))
    with pytest.raises(PerceptionInputError, match="lacks or mangles a field"):
        load_truth(bad)
    bad.write_text(json.dumps({"version": 1, "image": "x.png", "masks": "none.png", "objects": []}))
    with pytest.raises(PerceptionInputError, match="cannot read the masks image"):
        load_truth(bad)


def test_round_and_square_classes_have_no_axis() -> None:
    assert not APPLE.has_axis and not BLOCK.has_axis and BANANA.has_axis
    assert ClassInfo("can", "cylinder", (0.066, 0.066, 0.12), (0.8, 0.8, 0.85)).has_axis is False
    assert ClassInfo("sponge", "box", (0.1, 0.06, 0.03), (0.9, 0.9, 0.2)).has_axis is True
