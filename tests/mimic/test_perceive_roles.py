"""`mimic perceive` naming the demonstration's objects, and `--steps-out` as a user meets it."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from mimic.demo_roles import UNKNOWN, steps_script
from mimic.demonstrations import load_script

REPO = Path(__file__).resolve().parents[2]


def mimic(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mimic", *args], capture_output=True, text=True, timeout=600, cwd=REPO
    )


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """pick-place as the person shows it (seed 0: the apple onto the plate), 15 fps."""
    folder = tmp_path_factory.mktemp("demo")
    video = folder / "pick-place.mp4"
    done = mimic("sim", "demonstrate", "--task", "pick-place", "-o", str(video), "--seed", "0", "--fps", "15")
    assert done.returncode == 0, done.stderr
    return video


@pytest.mark.slow
def test_a_rendered_demonstration_names_its_objects_and_round_trips(demo: Path, tmp_path: Path) -> None:
    steps = tmp_path / "steps.yaml"
    done = mimic("perceive", str(demo), "--json", "--steps-out", str(steps))
    assert done.returncode == 0, done.stderr
    doc = json.loads(done.stdout)
    acting = [(s["primitive"], s["object"], s["target"]) for s in doc["segments"] if s["primitive"] != "move"]
    assert acting == [("idle", None, None), ("pick", "apple", None), ("place", "apple", "plate")]
    assert all(0.0 <= s["object_score"] <= 1.0 for s in doc["segments"])
    # the file is a demonstration script: the task parser's steps, the catalog's checks, the robot's order
    script = load_script(steps)
    assert script.names == ["apple", "plate"]
    assert script.step_texts() == ["idle", "move", "pick apple", "move", "place apple plate"]
    assert f"wrote {steps}" in done.stderr and "warning" not in done.stderr


@pytest.mark.slow
def test_no_roles_leaves_them_null(demo: Path) -> None:
    done = mimic("perceive", str(demo), "--json", "--no-roles")
    assert done.returncode == 0, done.stderr
    segments = json.loads(done.stdout)["segments"]
    assert all(s["object"] is None and s["target"] is None for s in segments)
    assert all("object_score" not in s for s in segments)


@pytest.mark.parametrize(
    ("name", "says"),
    [
        ("missing/steps.yaml", "does not exist"),
        ("steps.txt", "use a .yaml file name"),
        ("a-folder.yaml", "it is a directory"),
    ],
)
def test_a_bad_steps_out_is_refused_before_any_work(tmp_path: Path, name: str, says: str) -> None:
    (tmp_path / "a-folder.yaml").mkdir()
    video = tmp_path / "never-read.mp4"  # refused before the video is even opened
    out = tmp_path / name
    done = mimic("perceive", str(video), "--steps-out", str(out))
    assert done.returncode == 2, done.stderr
    assert says in done.stderr and str(out) in done.stderr
    assert "Traceback" not in done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-folder.yaml"]  # nothing half-written


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write anywhere")
def test_an_unwritable_folder_is_refused(tmp_path: Path) -> None:
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        done = mimic("perceive", str(tmp_path / "x.mp4"), "--steps-out", str(locked / "steps.yaml"))
    finally:
        locked.chmod(0o700)
    assert done.returncode == 2 and "permission denied" in done.stderr
    assert not list(locked.iterdir())


def test_an_unknown_object_is_a_fixme_the_parser_refuses(tmp_path: Path) -> None:
    segments = [
        {"primitive": "idle", "start": 0, "end": 10, "object": None, "target": None},
        {"primitive": "move", "start": 10, "end": 30, "object": None, "target": None},
        {"primitive": "pick", "start": 30, "end": 40, "object": "banana", "target": None},
        {"primitive": "move", "start": 40, "end": 50, "object": None, "target": None},
        {"primitive": "place", "start": 50, "end": 60, "object": "banana", "target": None},
    ]
    seen = [{"class": "banana", "score": 0.8}, {"class": "cup", "score": 0.4}]
    text, warnings = steps_script(segments, "demo.mp4", seen)
    assert len(warnings) == 1 and "step 5" in warnings[0] and "target" in warnings[0]
    assert f"  - place banana {UNKNOWN}  # {UNKNOWN}:" in text
    assert "cup (0.40)" in text  # seen, never acted on: offered in a comment
    path = tmp_path / "steps.yaml"
    path.write_text(text)
    from kb.errors import KBError

    with pytest.raises(KBError) as err:
        load_script(path)
    line = 1 + text.splitlines().index(next(t for t in text.splitlines() if t.startswith("  - place")))
    assert str(err.value).startswith(f"{path}:{line}:") and UNKNOWN in str(err.value)  # names the line
    # mended by hand, it loads
    path.write_text(text.replace(f"place banana {UNKNOWN}", "place banana table"))
    assert load_script(path).step_texts()[-1] == "place banana table"


def test_a_fully_known_demonstration_has_no_fixme() -> None:
    segments = [
        {"primitive": "idle", "start": 0, "end": 5, "object": None, "target": None},
        {"primitive": "move", "start": 5, "end": 9, "object": None, "target": None},
        {"primitive": "push", "start": 9, "end": 20, "object": "carrot", "target": "table"},
    ]
    text, warnings = steps_script(segments, "demo.mp4")
    assert warnings == [] and UNKNOWN not in text
    assert "objects: [carrot]" in text and "  - push carrot table" in text


@pytest.mark.slow
def test_known_demonstration_classes_limit_the_roles(demo: Path) -> None:
    done = mimic("perceive", str(demo), "--json", "--objects", "apple,plate")
    assert done.returncode == 0, done.stderr
    named = {s[k] for s in json.loads(done.stdout)["segments"] for k in ("object", "target")} - {None}
    assert named <= {"apple", "plate", "table"} and "apple" in named


def test_an_unknown_objects_class_is_exit_2(tmp_path: Path) -> None:
    done = mimic("perceive", str(tmp_path / "never-read.mp4"), "--objects", "apple,unicorn")
    assert done.returncode == 2 and "unicorn" in done.stderr and "Traceback" not in done.stderr


@pytest.mark.slow
def test_a_place_whose_hand_has_already_risen_away_is_read_on_what_it_was_let_go_on(tmp_path: Path) -> None:
    # pick-place's seed-2 demonstration at mimic eval's 30 fps: by the place's last frames the hand
    # is far above the apple it set on the plate, and the place was read as on the table.
    video = tmp_path / "pick-place-2.mp4"
    done = mimic("sim", "demonstrate", "--task", "pick-place", "-o", str(video), "--seed", "2", "--fps", "30")
    assert done.returncode == 0, done.stderr
    done = mimic("perceive", str(video), "--json", "--objects", "plate,apple")
    assert done.returncode == 0, done.stderr
    place = [s for s in json.loads(done.stdout)["segments"] if s["primitive"] == "place"]
    assert [(s["object"], s["target"]) for s in place] == [("apple", "plate")]
