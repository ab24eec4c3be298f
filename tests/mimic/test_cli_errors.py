"""Bad input and failures across commands: exit codes, one JSON document or none, nothing half-written."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def mimic(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mimic", *args], capture_output=True, text=True, timeout=300, cwd=REPO
    )


def test_a_scene_written_onto_a_directory_is_refused(tmp_path: Path) -> None:
    result = mimic("sim", "scene", "--seed", "1", "-o", str(tmp_path))
    assert result.returncode == 2
    assert "E407" in result.stderr and "directory" in result.stderr
    assert list(tmp_path.iterdir()) == []  # no temporary file left behind


def test_a_negative_seed_is_bad_input() -> None:
    for argv in (["sim", "run", "--task", "pick-place"], ["sim", "scene", "-o", "/tmp/never.yaml"]):
        result = mimic(*argv, "--seed", "-1", "--json")
        assert result.returncode == 2, result.stderr
        assert "--seed must be 0 or more" in result.stderr
        error = json.loads(result.stdout)["error"]  # under --json, one error document on stdout
        assert error["code"] == "M105" and "--seed must be 0 or more" in error["message"]


def test_sim_run_json_reports_a_task_with_no_valid_plan(tmp_path: Path) -> None:
    task = tmp_path / "no-bottle.yaml"
    task.write_text(
        "name: no-bottle\ndemonstration: {primitives: [tilt]}\nworkspace: {objects: [banana, bowl]}\n"
    )
    result = mimic("sim", "run", "--task", str(task), "--json")
    assert result.returncode == 1
    doc = json.loads(result.stdout)
    assert doc["trials"] == [] and doc["success_rate"] == 0.0
    assert "no pourable" in doc["reason"] and "error" not in doc


def test_plan_with_an_unwritable_pddl_folder_prints_no_success_document() -> None:
    result = mimic(
        "plan",
        "--primitives",
        "pick,place",
        "--objects",
        "banana,bowl",
        "--pddl-out",
        "/proc/no/such",
        "--json",
    )
    assert result.returncode == 2
    assert list(json.loads(result.stdout)) == ["error"]  # an error document, never a plan's
    assert "cannot create /proc/no/such" in result.stderr
