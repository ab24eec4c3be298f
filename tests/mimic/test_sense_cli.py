"""`mimic sense` as a user meets it: a rendered scene sensed back, the JSON shape, scene files, errors."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
BUNDLED_MODEL = REPO / "perception" / "models" / "segmenter.pt"
CAMERA = REPO / "domains" / "cameras" / "top.yaml"
SCENE = """version: 1
seed: null
objects:
  - {class: apple, x: 0.42, y: 0.12, theta: 0.0}
  - {class: apple#2, x: 0.42, y: 0.191, theta: 0.0}
  - {class: banana, x: 0.60, y: -0.15, theta: 0.5}
  - {class: blue-bottle, x: 0.62, y: 0.20, theta: 0.0}
  - {class: plastic-box, x: 0.38, y: -0.16, theta: -0.3}
  - {class: green-block, x: 0.52, y: 0.03, theta: 0.4}
"""


def mimic(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mimic", *args], capture_output=True, text=True, timeout=300, cwd=cwd
    )


@pytest.fixture(scope="module")
def rendered(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("sense")
    scene = folder / "scene.yaml"
    scene.write_text(SCENE)
    image, truth = folder / "top.png", folder / "top.truth.json"
    made = mimic("sim", "render", "--scene", str(scene), "-o", str(image), "--truth", str(truth))
    assert made.returncode == 0, made.stderr
    return {"folder": folder, "scene": scene, "image": image, "truth": truth}


def sense(*args: str) -> tuple[subprocess.CompletedProcess[str], dict | None]:
    result = mimic("sense", *args)
    doc = json.loads(result.stdout) if result.returncode == 0 and "--json" in args else None
    return result, doc


def check_shape(doc: dict) -> None:
    assert set(doc) <= {"image", "detector", "objects", "unknown_classes", "ignored"}
    for o in doc.get("ignored", []):
        assert set(o) == {"class", "score", "why"}
    assert {"image", "detector", "objects"} <= set(doc)
    for o in doc["objects"]:
        assert set(o) - {"sides"} == {"class", "instance", "x", "y", "theta", "score", "pixel"}
        assert "sides" not in o or (o["theta"] is None and -math.pi / 4 < o["sides"] <= math.pi / 4)
        assert isinstance(o["x"], float) and isinstance(o["y"], float) and 0 <= o["score"] <= 1
        assert o["theta"] is None or -math.pi / 2 < o["theta"] <= math.pi / 2
        assert len(o["pixel"]) == 2


def test_oracle_senses_the_scene_back(rendered: dict[str, Path]) -> None:
    out = rendered["folder"] / "sensed.yaml"
    result, doc = sense(
        str(rendered["image"]),
        "--detector",
        "oracle",
        "--truth",
        str(rendered["truth"]),
        "--scene-out",
        str(out),
        "--show",
        str(rendered["folder"] / "fig4.png"),
        "--json",
    )
    assert result.returncode == 0, result.stderr
    assert doc is not None
    check_shape(doc)
    assert doc["detector"] == "oracle"
    by_instance = {o["instance"]: o for o in doc["objects"]}
    assert set(by_instance) == {"apple", "apple#2", "banana", "blue-bottle", "plastic-box", "green-block"}
    assert by_instance["apple"]["theta"] is None and by_instance["blue-bottle"]["theta"] is None
    assert "sides" not in by_instance["apple"]  # round: no sides either
    # a cube has no main axis, but its sides' yaw (mod a quarter turn) is what a grasp needs
    block = by_instance["green-block"]
    assert block["theta"] is None and abs(block["sides"] - 0.4) < math.radians(3)
    truth = {
        "apple": (0.42, 0.12),
        "banana": (0.60, -0.15),
        "blue-bottle": (0.62, 0.20),
        "plastic-box": (0.38, -0.16),
        "green-block": (0.52, 0.03),
    }
    for name, (x, y) in truth.items():
        if name == "apple":  # which apple is `apple` follows the scores: either may be first
            got = min(
                math.hypot(by_instance[a]["x"] - x, by_instance[a]["y"] - y) for a in ("apple", "apple#2")
            )
        else:
            got = math.hypot(by_instance[name]["x"] - x, by_instance[name]["y"] - y)
        assert got < 0.008, (name, got)
    assert abs(by_instance["banana"]["theta"] - 0.5) < math.radians(3)
    from mimic.scenes import read_scene

    scene, _ = read_scene(out)
    assert sorted(scene.names) == sorted(by_instance)
    assert scene.get("apple").theta == 0.0  # no axis: theta 0 in a scene file
    assert scene.get("green-block").theta == pytest.approx(block["sides"])  # a square: its sides
    assert (rendered["folder"] / "fig4.png").stat().st_size > 1000


def test_colour_detector_gives_the_same_shape(rendered: dict[str, Path]) -> None:
    result, doc = sense(str(rendered["image"]), "--detector", "colour", "--json")
    assert result.returncode == 0, result.stderr
    assert doc is not None
    check_shape(doc)
    assert doc["detector"] == "colour"
    assert {"apple", "plastic-box"} <= {o["class"] for o in doc["objects"]}


@pytest.mark.skipif(not BUNDLED_MODEL.exists(), reason="no bundled segmenter yet")
def test_learned_detector_is_the_default(rendered: dict[str, Path]) -> None:
    result, doc = sense(str(rendered["image"]), "--json")
    assert result.returncode == 0, result.stderr
    assert doc is not None
    check_shape(doc)
    assert doc["detector"] == "learned"
    classes = [o["class"] for o in doc["objects"]]
    assert {"apple", "blue-bottle", "plastic-box"} <= set(classes)
    assert classes.count("apple") == 2  # two touching apples are two instances
    apples = [(o["x"], o["y"]) for o in doc["objects"] if o["class"] == "apple"]
    for x, y in ((0.42, 0.12), (0.42, 0.191)):
        assert min(math.hypot(x - ax, y - ay) for ax, ay in apples) < 0.005


def test_one_colour_image_has_no_objects(tmp_path: Path) -> None:
    import cv2

    blank = tmp_path / "blank.png"
    cv2.imwrite(str(blank), np.full((600, 600, 3), 90, np.uint8))
    for detector in ("colour",) + (("learned",) if BUNDLED_MODEL.exists() else ()):
        result, doc = sense(str(blank), "--detector", detector, "--json")
        assert result.returncode == 0, result.stderr
        assert doc is not None and doc["objects"] == []
    result, _ = sense(str(blank), "--detector", "colour", "--scene-out", str(tmp_path / "s.yaml"))
    assert result.returncode == 0 and "not written" in result.stderr
    assert not (tmp_path / "s.yaml").exists()


@pytest.mark.parametrize(
    ("make", "args", "words"),
    [
        (lambda d: (d / "x.png").write_text("hello"), ["x.png"], "not an image"),
        (lambda d: None, ["missing.png"], "image not found"),
        (
            lambda d: (d / "m.pt").write_bytes(b"junk"),
            ["IMG", "--model", "m.pt"],
            "not a readable model file",
        ),
        (
            lambda d: (d / "c.yaml").write_text(CAMERA.read_text().replace("height: 600", "height: x")),
            ["IMG", "--calibration", "c.yaml"],
            "c.yaml:4: error[C003]: height must be a positive whole number",
        ),
        (lambda d: None, ["IMG", "--detector", "sift"], "unknown detector"),
        (lambda d: None, ["IMG", "--detector", "oracle"], "needs --truth"),
        (lambda d: None, ["IMG", "--scene-out", "nowhere/s.yaml"], "does not exist"),
    ],
)
def test_bad_input_is_exit_2_with_a_clear_message(
    rendered: dict[str, Path], tmp_path: Path, make, args, words
) -> None:  # type: ignore[no-untyped-def]
    make(tmp_path)
    argv = [
        str(rendered["image"])
        if a == "IMG"
        else (str(tmp_path / a) if not a.startswith("-") and a not in ("sift", "oracle") else a)
        for a in args
    ]
    result = (
        mimic("sense", *argv, "--detector", "colour", "--json")
        if "--detector" not in args and "--model" not in args
        else mimic("sense", *argv, "--json")
    )
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert words in result.stderr
    assert "Traceback" not in result.stderr
    if result.stdout.strip():  # with --json a script gets one document: the error
        assert "error" in json.loads(result.stdout)


def test_bundled_top_camera_file_matches_the_simulated_camera(tmp_path: Path) -> None:
    from mimic.sense import TOP_CAMERA_FILE, write_top_camera

    fresh = tmp_path / "top.yaml"
    write_top_camera(fresh)
    assert fresh.read_text() == TOP_CAMERA_FILE.read_text(), "regenerate with mimic.sense.write_top_camera()"


def test_a_model_that_never_saw_a_catalog_class_says_so(rendered: dict[str, Path], tmp_path: Path) -> None:
    import torch

    from perception.model_file import save_model
    from perception.segmenter import SegmenterConfig, build_network

    torch.manual_seed(0)  # an untrained network: its weights drawn the same way every run
    cfg = SegmenterConfig(("apple", "banana"), size=64, widths=(8, 8, 8, 8, 8))
    save_model(tmp_path / "two.pt", "segmenter", 1, cfg.to_doc(), build_network(cfg).state_dict())
    result, doc = sense(str(rendered["image"]), "--model", str(tmp_path / "two.pt"), "--json")
    assert result.returncode == 0, result.stderr
    assert doc is not None
    check_shape(doc)
    assert "tomato" in doc["unknown_classes"] and "apple" not in doc["unknown_classes"]
    assert "never learned" in result.stderr and "tomato" in result.stderr


def test_train_segmenter_bad_input(tmp_path: Path) -> None:
    result = mimic("train", "segmenter", "--data", str(tmp_path / "none"), "-o", str(tmp_path / "m.pt"))
    assert result.returncode == 2 and "does not exist" in result.stderr
    two = ("--data", str(tmp_path), "--data", str(tmp_path / "gone"))
    result = mimic("train", "segmenter", *two, "-o", str(tmp_path / "m.pt"))
    assert result.returncode == 2 and "gone does not exist" in result.stderr
    result = mimic("train", "segmenter", "--data", str(tmp_path), "-o", str(tmp_path / "m.bin"))
    assert result.returncode == 2 and "must end in .pt" in result.stderr
    result = mimic("train", "segmenter", "--data", str(tmp_path), "-o", str(tmp_path / "m.pt"))
    assert result.returncode == 2 and "no manifest.json" in result.stderr
    result = mimic(
        "train", "segmenter", "--data", str(tmp_path), "-o", str(tmp_path / "m.pt"), "--epochs", "0"
    )
    assert result.returncode == 2 and "give --init" in result.stderr


@pytest.mark.slow
def test_train_segmenter_cli_writes_model_and_metrics(tmp_path: Path) -> None:
    sys.path.insert(0, str(REPO / "tests" / "perception"))
    from test_segmenter import write_dataset

    write_dataset(tmp_path / "data", 10)
    out = tmp_path / "seg.pt"
    result = mimic(
        "train",
        "segmenter",
        "--data",
        str(tmp_path / "data"),
        "-o",
        str(out),
        "--epochs",
        "2",
        "--size",
        "64",
        "--threads",
        "1",
        "--json",
    )
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    assert doc["classes"] == ["blue-bar", "red-disc"] and doc["epochs_run"] == 2
    assert out.is_file() and json.loads(out.with_suffix(".json").read_text())["model"] == str(out)
    metrics = json.loads((tmp_path / "data" / "runs" / "segmenter" / "metrics.json").read_text())
    assert len(metrics["epochs"]) == 2
    # --epochs 0: the same weights, the object margin and height factors fitted anew
    refit = tmp_path / "refit.pt"
    args = ("--data", str(tmp_path / "data"), "--init", str(out), "-o", str(refit), "--epochs", "0")
    result = mimic("train", "segmenter", *args, "--size", "64", "--json")
    assert result.returncode == 0, result.stderr
    assert isinstance(json.loads(result.stdout)["fg_margin"], float)
    import torch

    a, b = (torch.load(p, weights_only=True) for p in (out, refit))
    assert all(torch.equal(a["state_dict"][k], b["state_dict"][k]) for k in a["state_dict"])
    assert b["config"]["trained"]["refitted_on"] == str(tmp_path / "data")


def test_cut_objects_and_the_robots_own_base_are_left_out_and_said() -> None:
    import cv2

    from mimic.sense import catalog_classes, poses, top_camera_calibration
    from perception.detectors import Detection

    cal = top_camera_calibration()

    def disc(u: int, v: int, r: int) -> np.ndarray:
        layer = np.zeros((cal.height, cal.width), np.uint8)
        cv2.circle(layer, (u, v), r, 1, -1)
        return layer > 0

    base_u, base_v = (int(round(c)) for c in cal.project([0.0, 0.0, 0.0]))
    block = np.zeros((cal.height, cal.width), np.uint8)
    cv2.fillPoly(block, [cv2.boxPoints(((420.0, 250.0), (34.0, 34.0), 15.0)).astype(np.int32)], 1)
    block = block > 0  # a square outline the network took for an apple
    detections = [
        Detection("apple", disc(300, 300, 20), 0.9, {"cut": False}),
        Detection("apple", disc(5, 300, 20), 0.9, {"cut": True}),  # half out of view: its centre is wrong
        Detection("human-hand", disc(590, 340, 50), 0.8, {"cut": True}),  # a zone at the edge: kept
        Detection("bowl", disc(base_u, base_v - 15, 12), 0.6, {"cut": False}),  # the robot's base
        Detection("apple", block, 0.6, {"cut": False, "classes": {"apple": 0.55, "red-block": 0.4}}),
    ]
    ignored: list[dict] = []
    seen = poses(detections, {c.name: c for c in catalog_classes()}, cal, {}, ignored)
    assert sorted(o.cls for o in seen) == ["apple", "human-hand", "red-block"]
    assert [(i["class"], i["why"].split(" (")[0]) for i in ignored] == [
        ("apple", "cut by the image border"),
        ("bowl", "on the robot's own base"),
    ]
