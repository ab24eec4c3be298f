"""`mimic sim demonstrate` and `mimic dataset demos` as a user meets them: files, JSON, exit codes, errors."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from mimic.demo_dataset import TEST_CAMERAS, TEST_POOLS, TRAIN_CAMERAS, TRAIN_POOLS, plan_video
from mimic.tasks import list_tasks, load_task

REPO = Path(__file__).resolve().parents[2]


def mimic(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mimic", *args], capture_output=True, text=True, timeout=600, cwd=cwd
    )


def read_video(path: Path) -> list[Any]:
    import cv2

    cap = cv2.VideoCapture(str(path))
    frames: list[Any] = []
    while True:
        ok, frame = cap.read()
        if not ok:
            return frames
        frames.append(frame)


def read_labels(path: Path) -> list[str]:
    with path.open() as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == ["frame", "primitive"]
    assert [int(r[0]) for r in rows[1:]] == list(range(len(rows) - 1))
    return [r[1] for r in rows[1:]]


def test_a_task_demonstration_renders_a_video_and_its_labels(tmp_path: Path) -> None:
    video, labels = tmp_path / "demo.mp4", tmp_path / "labels.csv"
    run = mimic(
        "sim",
        "demonstrate",
        "--task",
        "push-away",
        "-o",
        str(video),
        "--labels",
        str(labels),
        "--fps",
        "5",
        "--seed",
        "2",
        "--json",
    )
    assert run.returncode == 0, run.stderr
    doc = json.loads(run.stdout)
    assert doc["key_primitives"] == load_task("push-away").primitives == ["idle", "move", "push"]
    assert doc["steps"] == ["idle", "move", "push carrot table"]
    frames = read_video(video)
    assert len(frames) == doc["frames"] == len(read_labels(labels))
    assert frames[0].shape == (240, 360, 3)
    assert read_labels(labels)[0] == "idle"
    assert sum(doc["label_counts"].values()) == doc["frames"]
    assert "pybullet build time" not in run.stderr


def test_a_script_file_renders_and_the_seed_fixes_the_labels(tmp_path: Path) -> None:
    script = tmp_path / "demo.yaml"
    script.write_text(
        "objects: [{class: banana, x: 0.5, y: 0.1, theta: 0.3}]\nsteps: [move, push banana table]\n"
    )
    outs = []
    for name in ("a", "b"):
        labels = tmp_path / f"{name}.csv"
        run = mimic(
            "sim",
            "demonstrate",
            str(script),
            "-o",
            str(tmp_path / f"{name}.mp4"),
            "--labels",
            str(labels),
            "--fps",
            "3",
            "--seed",
            "7",
            "--camera",
            "top",
        )
        assert run.returncode == 0, run.stderr
        outs.append(read_labels(labels))
    assert outs[0] == outs[1] and outs[0][0] == "move" and outs[0][-1] == "push"


BAD_SCRIPTS = [
    ("objects: [banana, unicorn]\nsteps: [idle, move, pick banana]\n", "1:19", "not in the catalog"),
    ("objects: [banana]\nsteps: [idle, move, grab banana]\n", "2:21", "unknown primitive"),
    (
        "objects: [banana]\nsteps: [idle, move, pick apple]\n",
        "2:21",
        "not one of the demonstration's objects",
    ),
    ("objects: [banana, plate]\nsteps: [idle, move, pick plate]\n", "2:21", "cannot be picked up"),
    ("objects: [banana, plate]\nsteps: [idle, move, place banana plate]\n", "2:21", "holds nothing"),
    (
        "objects: [banana]\nsteps: [idle, move, pick banana, place banana table]\n",
        "2:34",
        "must follow a `move`",
    ),
    ("objects: [banana]\nsteps: [idle, move, pick]\n", "2:21", "takes 1 object"),
    ("objects: [banana\nsteps: [idle]\n", "2:6", "invalid YAML"),
    ("objects: [banana]\nstep: [idle]\n", "2:7", "unknown key"),
    ("objects: [banana]\n", "1:1", "missing field 'steps'"),
]


@pytest.mark.parametrize(("text", "where", "words"), BAD_SCRIPTS)
def test_a_bad_script_exits_2_naming_the_place(tmp_path: Path, text: str, where: str, words: str) -> None:
    script = tmp_path / "bad.yaml"
    script.write_text(text)
    run = mimic("sim", "demonstrate", str(script), "-o", str(tmp_path / "x.mp4"))
    assert run.returncode == 2, run.stderr
    assert f"{script}:{where}" in run.stderr
    assert words in run.stderr
    assert "Traceback" not in run.stderr
    assert not (tmp_path / "x.mp4").exists()


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["-o", "x.mp4"], "give a script file or --task"),
        (["--task", "pick-place", "-o", "x.gif"], "use a .mp4 or .avi"),
        (["--task", "pick-place", "-o", "nowhere/x.mp4"], "does not exist"),
        (["--task", "pick-place", "-o", "x.mp4", "--camera", "ceiling"], "unknown camera"),
        (["--task", "no-such-task", "-o", "x.mp4"], "no task named"),
        (["--task", "pick-place", "-o", "x.mp4", "--labels", "l.txt"], ".csv"),
    ],
)
def test_bad_arguments_exit_2(tmp_path: Path, args: list[str], words: str) -> None:
    run = mimic("sim", "demonstrate", *args, cwd=tmp_path)
    assert run.returncode == 2, run.stderr
    assert words in run.stderr and "Traceback" not in run.stderr


def test_every_task_file_gives_steps_that_derive_its_primitives() -> None:
    for name in list_tasks():
        task = load_task(name)
        assert task.demo_steps, name
        assert task.primitives == [s.action for s in task.demo_steps]
        assert task.primitives[0] == "idle"


def test_steps_and_primitives_must_agree(tmp_path: Path) -> None:
    task = tmp_path / "t.yaml"
    task.write_text(
        "name: t\ndemonstration:\n  objects: [apple, plate]\n  steps: [idle, move, pick apple]\n"
        "  primitives: [idle, move, push]\nworkspace: {objects: [apple]}\n"
    )
    run = mimic("sim", "demonstrate", "--task", str(task), "-o", str(tmp_path / "x.mp4"))
    assert run.returncode == 2
    assert f"{task}:5:" in run.stderr and "disagree" in run.stderr
    only = tmp_path / "only.yaml"
    only.write_text(
        "name: o\ndemonstration: {primitives: [idle, move, pick]}\nworkspace: {objects: [apple]}\n"
    )
    assert load_task(only).primitives == ["idle", "move", "pick"] and load_task(only).demo_steps == []
    run = mimic("sim", "demonstrate", "--task", str(only), "-o", str(tmp_path / "x.mp4"))
    assert run.returncode == 2 and "no demonstration `steps`" in run.stderr


def test_the_test_split_never_shares_classes_or_cameras_with_training() -> None:
    shared = {"human-hand"}  # the cell's own mark, in every split
    seen: dict[str, set[str]] = {"train": set(), "val": set(), "test": set()}
    cameras: dict[str, set[str]] = {"train": set(), "val": set(), "test": set()}
    for i in range(300):
        plan = plan_video(0, i)
        seen[plan.split] |= set(plan.objects) | set(plan.distractors)
        cameras[plan.split].add(plan.camera)
    assert not (seen["test"] - shared) & (seen["train"] | seen["val"])
    assert not cameras["test"] & (cameras["train"] | cameras["val"])
    assert cameras["test"] == set(TEST_CAMERAS) and cameras["train"] == set(TRAIN_CAMERAS)
    assert seen["test"] - shared <= {c for pool in TEST_POOLS.values() for c in pool}
    assert seen["train"] - shared <= {c for pool in TRAIN_POOLS.values() for c in pool}
    primitives = {s.split()[0] for i in range(300) for s in plan_video(0, i).steps}
    assert primitives == {"idle", "move", "pick", "place", "push", "tilt", "rotate"}


def test_the_data_set_writes_a_manifest_and_resumes(tmp_path: Path) -> None:
    out = tmp_path / "demos"
    run = mimic(
        "dataset", "demos", "--n", "2", "--seed", "0", "-o", str(out), "--jobs", "1", "--fps", "3", "--json"
    )
    assert run.returncode == 0, run.stderr
    summary = json.loads(run.stdout)
    assert summary["made"] == 2 and summary["skipped"] == 0
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["version"] == 1 and manifest["fps"] == 3
    ids = [v["id"] for v in manifest["videos"]]
    assert ids == ["00000", "00001"]
    for v in manifest["videos"]:
        assert {
            "id",
            "split",
            "video",
            "labels",
            "script",
            "seed",
            "camera",
            "classes",
            "steps",
            "frames",
        } <= set(v)
        labels = read_labels(out / v["labels"])
        assert len(labels) == v["frames"] == len(read_video(out / v["video"]))
        assert (out / v["script"]).read_text().startswith("# mimic demonstration")
    stamp = (out / "train/00000.mp4").stat().st_mtime_ns
    (out / "train/00001.mp4").unlink()  # a video lost: only it is made again
    again = mimic(
        "dataset", "demos", "--n", "2", "--seed", "0", "-o", str(out), "--jobs", "1", "--fps", "3", "--json"
    )
    assert again.returncode == 0, again.stderr
    assert json.loads(again.stdout)["made"] == 1 and json.loads(again.stdout)["skipped"] == 1
    assert (out / "train/00000.mp4").stat().st_mtime_ns == stamp
    remade = json.loads((out / "manifest.json").read_text())["videos"]
    assert [{k: v for k, v in e.items() if k != "seconds"} for e in remade] == [
        {k: v for k, v in e.items() if k != "seconds"} for e in manifest["videos"]
    ]
    other = mimic("dataset", "demos", "--n", "2", "-o", str(out), "--fps", "15")
    assert other.returncode == 2 and "3 fps" in other.stderr


@pytest.mark.slow
@pytest.mark.parametrize("task", list_tasks())
def test_every_task_demonstration_renders_its_primitives(tmp_path: Path, task: str) -> None:
    run = mimic(
        "sim",
        "demonstrate",
        "--task",
        task,
        "-o",
        str(tmp_path / "d.mp4"),
        "--fps",
        "4",
        "--seed",
        "9",
        "--json",
    )
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["key_primitives"] == load_task(task).primitives
