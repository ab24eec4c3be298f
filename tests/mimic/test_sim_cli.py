"""`mimic sim run` and `mimic sim scene` as a user meets them: JSON, scene files, exit codes, errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def mimic(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mimic", *args], capture_output=True, text=True, timeout=300, cwd=cwd
    )


def test_run_prints_the_public_json_shape() -> None:
    result = mimic("sim", "run", "--task", "pick-place", "--trials", "1", "--seed", "5", "--json")
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    assert set(doc) == {"task", "trials", "success_rate"}
    assert doc["task"] == "pick-place" and doc["success_rate"] == 1.0
    (trial,) = doc["trials"]
    assert set(trial) == {"seed", "success", "reason", "planning_ms", "sim_seconds"}
    assert trial["seed"] == 5 and trial["success"] is True
    assert "inside plastic-box" in trial["reason"]
    assert trial["planning_ms"] > 0 and trial["sim_seconds"] > 1
    assert "trial 1/1" in result.stderr  # progress goes to stderr, never into the JSON


def test_scene_file_round_trip_and_run_on_it(tmp_path: Path) -> None:
    out = tmp_path / "scene.yaml"
    made = mimic("sim", "scene", "--seed", "3", "-o", str(out), "--task", "deliver-object", "--json")
    assert made.returncode == 0, made.stderr
    text = out.read_text()
    again = mimic(
        "sim", "scene", "--seed", "3", "-o", str(tmp_path / "again.yaml"), "--task", "deliver-object"
    )
    assert again.returncode == 0 and (tmp_path / "again.yaml").read_text() == text  # seeded
    assert "class: grape" in text and "class: human-hand" in text
    doc = json.loads(made.stdout)
    assert {o["class"] for o in doc["objects"]} == {"grape", "human-hand"}
    run = mimic("sim", "run", "--task", "deliver-object", "--scene", str(out), "--json")
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["trials"][0]["success"] is True


def test_a_failed_trial_exits_1_with_its_reason(tmp_path: Path) -> None:
    task = tmp_path / "wrong.yaml"
    task.write_text(
        "name: wrong\ndemonstration: {primitives: [idle, move, pick, move, place]}\n"
        "workspace: {objects: [plastic-box, banana]}\n"
        "expected: [pick banana, place banana plastic-box]\n"
        # The planner puts the banana into the box; this check asks for the opposite.
        "success: [{predicate: inside, object: plastic-box, container: banana}]\n"
    )
    result = mimic(
        "sim", "run", "--task", str(task), "--seed", "1", "--json", "--domains", str(REPO / "domains")
    )
    assert result.returncode == 1, result.stderr
    trial = json.loads(result.stdout)["trials"][0]
    assert trial["success"] is False
    assert trial["reason"].startswith("plastic-box is") and "inside" in trial["reason"], trial["reason"]


SCENE_HEAD = "version: 1\nseed: null\nobjects:\n"


@pytest.mark.parametrize(
    ("body", "where", "words"),
    [
        (
            "  - {class: banana, x: 0.4, y: 0.0, theta: 0.0}\n"
            "  - {class: plastic-box, x: 2.5, y: 0.0, theta: 0}\n",
            ":5:",
            "off the table",
        ),
        ("  - {class: banana, x: 0.4, y: zero, theta: 0.0}\n", ":4:", "y must be a finite number"),
        ("  - {class: banana, x: 0.4, y: 0.0}\n", ":4:", "missing field 'theta'"),
        ("  - {class: banana, x: 0.4, y: 0.0, theta: 0.0, z: 1}\n", ":4:", "unknown key 'z'"),
        ("  - {class: banana, x: 0.4, y: 0.0, theta: 0.0\n", ":", "invalid YAML"),
    ],
)
def test_bad_scene_files_name_the_place(tmp_path: Path, body: str, where: str, words: str) -> None:
    scene = tmp_path / "bad.yaml"
    scene.write_text(SCENE_HEAD + body)
    result = mimic("sim", "run", "--task", "pick-place", "--scene", str(scene))
    assert result.returncode == 2
    assert f"{scene}{where}" in result.stderr and words in result.stderr
    assert "Traceback" not in result.stderr


def test_a_scene_for_another_task_is_refused(tmp_path: Path) -> None:
    scene = tmp_path / "s.yaml"
    scene.write_text(SCENE_HEAD + "  - {class: grape, x: 0.4, y: 0.0, theta: 0.0}\n")
    result = mimic("sim", "run", "--task", "pick-place", "--scene", str(scene))
    assert result.returncode == 2
    assert "missing banana, plastic-box" in result.stderr and "extra grape" in result.stderr


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--task", "no-such-task"], "no task named 'no-such-task'"),
        (["--task", "pick-place", "--trials", "0"], "--trials must be at least 1"),
        (["--task", "pick-place", "--record", "out.avi"], "use a .mp4 or .gif"),
        (["--task", "pick-place", "--record", "/no/such/dir/out.mp4"], "does not exist"),
        (["--task", "pick-place", "--planner", "Dijkstra"], "unknown planner 'Dijkstra'"),
        (["--task", "pick-place", "--camera", "fisheye"], "unknown camera"),
        (["--task", "pick-place", "--time-limit", "0"], "--time-limit must be a positive"),
        (["--task", "pick-place", "--scene", "/no/such/scene.yaml"], "file not found"),
    ],
)
def test_bad_arguments_exit_2(args: list[str], words: str) -> None:
    result = mimic("sim", "run", *args)
    assert result.returncode == 2, result.stderr
    assert words in result.stderr and "Traceback" not in result.stderr
    assert result.stdout == ""


def test_gui_without_a_display_exits_2(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    result = mimic("sim", "run", "--task", "pick-place", "--gui")
    assert result.returncode == 2 and "needs a display" in result.stderr


def test_scene_into_a_missing_folder_exits_2() -> None:
    result = mimic("sim", "scene", "--seed", "1", "-o", "/no/such/dir/scene.yaml")
    assert result.returncode == 2 and "does not exist" in result.stderr


def test_an_unknown_catalog_class_exits_2(tmp_path: Path) -> None:
    task = tmp_path / "t.yaml"
    task.write_text(
        "name: t\ndemonstration: {primitives: [idle]}\nworkspace: {objects: [dragon]}\n"
        "expected: [pick dragon]\n"
    )
    result = mimic("sim", "run", "--task", str(task))
    assert result.returncode == 2 and "'dragon' is not in the catalog" in result.stderr


def test_the_recorder_writes_gif_and_mp4(tmp_path: Path) -> None:
    from robot.record import Recorder
    from robot.world import TOP_CAMERA, make_world

    world = make_world()
    try:
        rec = Recorder(TOP_CAMERA, fps=24)
        for _ in range(3):
            world.step(10)
            rec.capture(world)
        for name in ("a.gif", "a.mp4"):
            path = rec.save(tmp_path / name)
            assert path.stat().st_size > 1000
    finally:
        world.close()


@pytest.mark.slow
def test_run_records_a_video(tmp_path: Path) -> None:
    out = tmp_path / "trial.gif"
    result = mimic("sim", "run", "--task", "push-away", "--record", str(out), "--camera", "top")
    assert result.returncode == 0, result.stderr
    assert out.stat().st_size > 10_000


def test_a_task_that_acts_on_nothing_exits_2(tmp_path: Path) -> None:
    task = tmp_path / "t.yaml"
    task.write_text("name: t\ndemonstration: {primitives: [idle]}\nworkspace: {objects: [banana]}\n")
    result = mimic("sim", "run", "--task", str(task))
    assert result.returncode == 2 and "nothing to plan" in result.stderr


def test_an_unreachable_object_in_a_scene_file_fails_the_trial_with_the_cause(tmp_path: Path) -> None:
    scene = tmp_path / "far.yaml"
    scene.write_text(
        SCENE_HEAD
        + "  - {class: plastic-box, x: 0.5, y: 0.1, theta: 0.0}\n"
        + "  - {class: banana, x: 0.97, y: 0.62, theta: 0}\n"
    )
    result = mimic("sim", "run", "--task", "pick-place", "--scene", str(scene), "--json")
    assert result.returncode == 1
    trial = json.loads(result.stdout)["trials"][0]
    assert not trial["success"] and "unreachable" in trial["reason"] and "no IK solution" in trial["reason"]
