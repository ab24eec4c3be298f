"""A scene's classes and layout are checked at load (mimic.scenes.read_scene with domains): an
unknown class, two overlapping objects, an object in the robot's base are exit 2 at their line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from kb.errors import SourceError
from mimic.scenes import read_scene

ROOT = Path(__file__).resolve().parents[2]
DOMAINS = ROOT / "domains"
HEAD = "version: 1\nseed: null\nobjects:\n"


def _scene(tmp_path: Path, *lines: str) -> Path:
    path = tmp_path / "scene.yaml"
    path.write_text(HEAD + "".join(f"  - {ln}\n" for ln in lines), encoding="utf-8")
    return path


def _refused(path: Path) -> SourceError:
    with pytest.raises(SourceError) as err:
        read_scene(path, DOMAINS)
    return err.value


def test_an_unknown_class_is_blamed_at_its_line_and_column(tmp_path: Path) -> None:
    path = _scene(
        tmp_path, "{class: banana, x: 0.4, y: 0.0, theta: 0.0}", "{class: unicorn, x: 0.5, y: 0.2, theta: 0}"
    )
    err = _refused(path)
    assert (err.code, err.location.line, err.location.col) == ("S010", 5, 13)
    assert "unicorn" in err.message


def test_two_overlapping_objects_are_named(tmp_path: Path) -> None:
    path = _scene(
        tmp_path,
        "{class: banana, x: 0.40, y: 0.0, theta: 0.0}",
        "{class: apple, x: 0.45, y: 0.01, theta: 0.0}",
    )
    err = _refused(path)
    assert err.code == "S012" and "apple overlaps banana" in err.message and err.location.line == 5


def test_a_rotated_box_that_clears_its_neighbour_is_accepted(tmp_path: Path) -> None:
    # banana 0.17 long: turned 90°, it spans y only, and clears an apple 0.08 away in x
    path = _scene(
        tmp_path,
        "{class: banana, x: 0.40, y: 0.0, theta: 1.5708}",
        "{class: apple, x: 0.48, y: 0.0, theta: 0.0}",
    )
    scene, _ = read_scene(path, DOMAINS)
    assert scene.names == ["banana", "apple"]


def test_an_object_standing_in_a_container_is_accepted(tmp_path: Path) -> None:
    path = _scene(
        tmp_path,
        "{class: banana, x: 0.50, y: 0.10, theta: 0.0}",
        "{class: plastic-box, x: 0.50, y: 0.10, theta: 0.0}",
    )
    assert len(read_scene(path, DOMAINS)[0].objects) == 2


def test_an_object_in_the_robot_base_is_refused(tmp_path: Path) -> None:
    err = _refused(_scene(tmp_path, "{class: apple, x: 0.05, y: 0.0, theta: 0.0}"))
    assert err.code == "S011" and "robot's base" in err.message and err.location.line == 4


def test_the_cli_refuses_an_overlap_before_simulating(tmp_path: Path) -> None:
    path = _scene(
        tmp_path,
        "{class: plastic-box, x: 0.50, y: 0.10, theta: 0.0}",
        "{class: banana, x: 0.40, y: -0.15, theta: 0.3}",
        "{class: banana#2, x: 0.41, y: -0.14, theta: 0.3}",
    )
    run = subprocess.run(
        [sys.executable, "-m", "mimic", "sim", "run", "--task", "pick-place", "--scene", str(path)],
        capture_output=True, text=True, cwd=ROOT, timeout=120,
    )  # fmt: skip
    assert run.returncode == 2, run.stderr
    assert f"{path}:6:" in run.stderr and "banana#2 overlaps banana" in run.stderr
    assert "trial" not in run.stderr


@pytest.mark.parametrize("kind", ["missing", "file"])
def test_a_mimic_domains_folder_that_does_not_exist_says_so(tmp_path: Path, kind: str) -> None:
    import os

    folder = tmp_path / "no-such-domains"
    if kind == "file":
        folder.write_text("x", encoding="utf-8")
    env = {**os.environ, "MIMIC_DOMAINS": str(folder), "MIMIC_CACHE_DIR": str(tmp_path / "c")}
    run = subprocess.run(
        [sys.executable, "-m", "mimic", "kb", "query", "pick", "--objects", "banana,apple"],
        capture_output=True, text=True, cwd=tmp_path, timeout=60, env=env,
    )  # fmt: skip
    assert run.returncode == 2
    want = "does not exist" if kind == "missing" else "is a file, not a folder"
    assert f"{folder}: error[E406]: the domains folder (named by $MIMIC_DOMAINS) {want}" in run.stderr
    assert "has no objects.yaml" not in run.stderr
