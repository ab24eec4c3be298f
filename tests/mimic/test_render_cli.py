"""`mimic sim render` and `mimic dataset scenes` as a user meets them: files, JSON, resuming, errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
OBJECT_KEYS = {"id", "class", "instance", "x", "y", "z", "theta", "height", "pixels", "pixel", "bbox"}


def read(path: Path, flags: int = cv2.IMREAD_COLOR) -> np.ndarray:
    image = cv2.imread(str(path), flags)
    assert image is not None, path
    return image


def mimic(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mimic", *args], capture_output=True, text=True, timeout=300, cwd=cwd
    )


SCENE = (
    "version: 1\nseed: null\nobjects:\n"
    "  - {class: apple, x: 0.50, y: 0.10, theta: 0.0}\n"
    "  - {class: apple#2, x: 0.50, y: 0.1705, theta: 0.0}\n"
    "  - {class: banana, x: 0.40, y: -0.15, theta: 0.6}\n"
    "  - {class: human-hand, x: 0.42, y: -0.45, theta: 0.0}\n"
)


def test_render_writes_the_image_truth_and_masks(tmp_path: Path) -> None:
    scene = tmp_path / "scene.yaml"
    scene.write_text(SCENE)
    out, truth = tmp_path / "top.png", tmp_path / "top.truth.json"
    result = mimic("sim", "render", "--scene", str(scene), "-o", str(out), "--truth", str(truth), "--json")
    assert result.returncode == 0, result.stderr
    assert "pybullet build time" not in result.stderr
    printed = json.loads(result.stdout)
    doc = json.loads(truth.read_text())
    assert printed["objects"] == doc["objects"]
    assert {"version", "image", "camera", "width", "height", "masks", "objects"} <= set(doc)
    assert (doc["image"], doc["masks"], doc["camera"]) == ("top.png", "top.masks.png", "top")
    assert (doc["width"], doc["height"]) == (600, 600)
    assert doc["camera_params"]["eye"] == [0.5, 0.0, 1.0]
    image = read(out)
    masks = read(tmp_path / doc["masks"], cv2.IMREAD_UNCHANGED)
    assert image.shape == (600, 600, 3) and masks.dtype == np.uint16 and masks.shape == (600, 600)
    objects = {o["instance"]: o for o in doc["objects"]}
    assert set(objects) == {"apple", "apple#2", "banana", "human-hand"}
    for o in doc["objects"]:
        assert set(o) == OBJECT_KEYS
        assert int((masks == o["id"]).sum()) == o["pixels"] > 100
    assert sorted(np.unique(masks)) == [0, *sorted(o["id"] for o in doc["objects"])]
    # Two touching apples: two ids, both where the scene put them.
    a, b = objects["apple"], objects["apple#2"]
    assert a["class"] == b["class"] == "apple" and a["id"] != b["id"]
    assert abs(a["y"] - 0.10) < 0.003 and abs(b["y"] - 0.1705) < 0.003
    assert -np.pi / 2 < objects["banana"]["theta"] <= np.pi / 2


def test_render_from_the_side_and_without_truth(tmp_path: Path) -> None:
    scene = tmp_path / "scene.yaml"
    scene.write_text(SCENE)
    out = tmp_path / "side.png"
    result = mimic("sim", "render", "--scene", str(scene), "--camera", "side", "-o", str(out))
    assert result.returncode == 0, result.stderr
    assert read(out).shape == (480, 640, 3)
    assert not list(tmp_path.glob("*.json"))


@pytest.mark.parametrize(
    ("scene_text", "args", "words"),
    [
        (None, (), "file not found"),
        ("version: 1\nobjects: [\n", (), "scene.yaml:3"),
        (
            "version: 1\nobjects:\n  - {class: apple, x: 0.5, y: 0.0, theta: 0}\n"
            "  - {class: unicorn, x: 0.4, y: 0.1, theta: 0}\n",
            (),
            "scene.yaml:4",
        ),
        ("version: 1\nobjects:\n  - {class: table, x: 0.4, y: 0.1, theta: 0}\n", (), "scene.yaml:3"),
        (SCENE, ("--camera", "front"), "unknown camera"),
        (SCENE, ("-o", "{tmp}/missing/top.png"), "does not exist"),
        (SCENE, ("-o", "{tmp}/top.jpg"), "must end in .png"),
    ],
)
def test_render_refuses_bad_input_with_exit_2(
    tmp_path: Path, scene_text: str | None, args: tuple[str, ...], words: str
) -> None:
    scene = tmp_path / "scene.yaml"
    if scene_text is not None:
        scene.write_text(scene_text)
    extra = [a.replace("{tmp}", str(tmp_path)) for a in args]
    if "-o" not in extra:
        extra += ["-o", str(tmp_path / "top.png")]
    result = mimic("sim", "render", "--scene", str(scene), *extra)
    assert result.returncode == 2, result.stderr
    assert words in result.stderr and "Traceback" not in result.stderr
    assert "error" in result.stderr


def test_an_unknown_class_names_the_catalog_and_a_mend(tmp_path: Path) -> None:
    scene = tmp_path / "scene.yaml"
    scene.write_text("version: 1\nobjects:\n  - {class: unicorn, x: 0.4, y: 0.1, theta: 0}\n")
    result = mimic("sim", "render", "--scene", str(scene), "-o", str(tmp_path / "a.png"))
    assert result.returncode == 2
    assert "unicorn" in result.stderr and "objects.yaml" in result.stderr and "hint:" in result.stderr


def test_dataset_scenes_splits_resumes_and_keeps_its_manifest(tmp_path: Path) -> None:
    out = tmp_path / "scenes"
    first = mimic("dataset", "scenes", "--n", "10", "--seed", "4", "-o", str(out), "--json")
    assert first.returncode == 0, first.stderr
    report = json.loads(first.stdout)
    assert (
        report["made"] == 10
        and report["skipped"] == 0
        and report["splits"] == {"train": 8, "val": 1, "test": 1}
    )
    assert "scene images" in first.stderr  # the progress bar, on stderr
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["version"] == 1 and len(manifest["images"]) == 10
    assert "human-hand" in manifest["classes"] and "table" not in manifest["classes"]
    for entry in manifest["images"]:
        assert {"id", "split", "image", "truth", "seed", "classes"} <= set(entry)
        assert (out / entry["image"]).exists() and entry["image"].startswith(entry["split"] + "/")
        truth = json.loads((out / entry["truth"]).read_text())
        assert truth["seed"] == entry["seed"] == 4 + int(entry["id"])
        assert entry["classes"] == sorted({o["class"] for o in truth["objects"]})
        assert (out / entry["split"] / truth["masks"]).exists()
    test = next(e for e in manifest["images"] if e["split"] == "test")
    assert json.loads((out / test["truth"]).read_text())["style"] == "test"

    # Resume: everything there is kept; a lost image is made again, the same as before.
    lost = out / "train" / "00003.truth.json"
    before = (out / "train" / "00003.png").read_bytes()
    lost.unlink()
    again = mimic("dataset", "scenes", "--n", "11", "--seed", "4", "-o", str(out), "--json")
    assert again.returncode == 0, again.stderr
    report = json.loads(again.stdout)
    assert report["skipped"] == 9 and report["made"] == 2
    assert (out / "train" / "00003.png").read_bytes() == before
    assert len(json.loads((out / "manifest.json").read_text())["images"]) == 11


@pytest.mark.slow
def test_worker_processes_make_the_same_images(tmp_path: Path) -> None:
    one, two = tmp_path / "one", tmp_path / "two"
    assert mimic("dataset", "scenes", "--n", "4", "--seed", "7", "-o", str(one)).returncode == 0
    result = mimic("dataset", "scenes", "--n", "4", "--seed", "7", "-o", str(two), "--jobs", "2")
    assert result.returncode == 0, result.stderr
    assert "pybullet build time" not in result.stderr
    for i in range(4):
        name = f"train/{i:05d}"
        assert (one / f"{name}.png").read_bytes() == (two / f"{name}.png").read_bytes()
        assert (one / f"{name}.masks.png").read_bytes() == (two / f"{name}.masks.png").read_bytes()
    assert (one / "manifest.json").read_text() == (two / "manifest.json").read_text()


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (("--n", "0"), "--n must be at least 1"),
        (("--n", "2", "--seed", "-1"), "--seed must be 0 or more"),
        (("--n", "2", "--jobs", "0"), "--jobs must be at least 1"),
    ],
)
def test_dataset_refuses_bad_numbers(tmp_path: Path, args: tuple[str, ...], words: str) -> None:
    result = mimic("dataset", "scenes", *args, "-o", str(tmp_path / "d"))
    assert result.returncode == 2 and words in result.stderr


def test_dataset_refuses_a_file_an_unwritable_folder_and_another_seed(tmp_path: Path) -> None:
    a_file = tmp_path / "file"
    a_file.write_text("x")
    result = mimic("dataset", "scenes", "--n", "1", "-o", str(a_file))
    assert result.returncode == 2 and "it is a file" in result.stderr
    out = tmp_path / "d"
    assert mimic("dataset", "scenes", "--n", "1", "--seed", "1", "-o", str(out)).returncode == 0
    other = mimic("dataset", "scenes", "--n", "1", "--seed", "2", "-o", str(out))
    assert other.returncode == 2 and "--seed 1" in other.stderr and "hint:" in other.stderr
    under_a_file = mimic("dataset", "scenes", "--n", "1", "-o", str(a_file / "d"))
    assert under_a_file.returncode == 2 and "cannot write" in under_a_file.stderr


def test_a_focused_data_set_starts_every_scene_with_its_classes(tmp_path: Path) -> None:
    out = tmp_path / "bottles"
    focus = ("--focus", "blue-bottle,black-bottle")
    made = mimic("dataset", "scenes", "--n", "4", "--seed", "3", *focus, "-o", str(out))
    assert made.returncode == 0, made.stderr
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["focus"] == ["black-bottle", "blue-bottle"]
    for entry in manifest["images"]:
        assert {"black-bottle", "blue-bottle"} & set(entry["classes"]), entry
    # Resuming with another focus (or none) would mix two kinds of data in one folder: refused.
    other = mimic("dataset", "scenes", "--n", "5", "--seed", "3", "-o", str(out))
    assert other.returncode == 2 and "--focus black-bottle,blue-bottle" in other.stderr
    unknown = mimic("dataset", "scenes", "--n", "1", "--focus", "unicorn", "-o", str(tmp_path / "u"))
    assert unknown.returncode == 2 and "--focus unicorn" in unknown.stderr
    assert "black-bottle" in unknown.stderr  # the hint names the classes there are
    assert not (tmp_path / "u").exists()
