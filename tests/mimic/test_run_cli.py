"""`mimic run`, `mimic demo` and `mimic plan --demo` through the command line: documents, exit
codes, report folders that are whole or absent."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
VIDEO = REPO / "domains" / "demos" / "pick-place.mp4"


def mimic(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mimic", *args], capture_output=True, text=True, timeout=600, cwd=cwd
    )


def leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def test_the_bundled_video_is_in_the_package() -> None:
    assert VIDEO.is_file() and VIDEO.stat().st_size > 10_000


def test_a_missing_video_is_bad_input(tmp_path: Path) -> None:
    out = mimic("run", "--demo", str(tmp_path / "nope.mp4"), "--task", "pick-place")
    assert out.returncode == 2, out.stderr
    assert "nope.mp4" in out.stderr


def test_an_unreadable_video_is_bad_input_and_writes_no_report(tmp_path: Path) -> None:
    bad = tmp_path / "garbage.mp4"
    bad.write_bytes(b"this is not a video at all")
    report = tmp_path / "report"
    out = mimic("run", "--demo", str(bad), "--task", "pick-place", "--report", str(report), "--json")
    assert out.returncode == 2, out.stderr
    doc = json.loads(out.stdout)
    assert "garbage.mp4" in (doc["error"]["file"] or "") + doc["error"]["message"]
    assert not report.exists()
    assert leftovers(tmp_path) == []


def test_a_report_folder_with_other_files_is_refused_untouched(tmp_path: Path) -> None:
    report = tmp_path / "mine"
    report.mkdir()
    (report / "thesis.tex").write_text("precious", encoding="utf-8")
    out = mimic("run", "--demo", str(VIDEO), "--task", "pick-place", "--report", str(report))
    assert out.returncode == 2
    assert "not a mimic report" in out.stderr
    assert sorted(p.name for p in report.iterdir()) == ["thesis.tex"]
    assert (report / "thesis.tex").read_text(encoding="utf-8") == "precious"


def test_an_unknown_fault_is_bad_input() -> None:
    out = mimic("run", "--demo", str(VIDEO), "--task", "pick-place", "--fault", "earthquake")
    assert out.returncode == 2
    assert "unknown fault" in out.stderr


def test_primitives_that_cannot_be_grounded_in_the_workspace_fail_with_the_reason() -> None:
    # A pick and a place, and nothing on the table to place into.
    out = mimic("run", "--demo", str(VIDEO), "--objects", "tomato", "--json")
    assert out.returncode == 1, out.stderr
    doc = json.loads(out.stdout)
    assert doc["success"] is False
    assert doc["cause"] == "grounding"
    assert "plan" in doc["reason"]


def test_plan_demo_is_the_dry_run() -> None:
    out = mimic("plan", "--demo", str(VIDEO), "--objects", "banana,plastic-box", "--json")
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc["valid"] is True
    acting = [(s["action"], s["args"]) for s in doc["steps"] if s["action"] not in ("idle", "move")]
    assert acting == [("pick", ["banana"]), ("place", ["banana", "plastic-box"])]
    assert doc["demo"]["key_primitives"] == ["idle", "move", "pick", "move", "place"]


@pytest.mark.slow
def test_run_writes_the_document_and_a_whole_report(tmp_path: Path) -> None:
    report = tmp_path / "report"
    out = mimic(
        "run", "--demo", str(VIDEO), "--task", "pick-place", "--seed", "1", "--report", str(report), "--json"
    )
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc["success"] is True
    assert set(doc) >= {"demo", "sensed", "plan", "steps", "success", "reason"}
    assert all(set(s) >= {"action", "args", "ok", "reason", "replans"} for s in doc["steps"])
    names = sorted(p.name for p in report.iterdir())
    assert names == ["execution.gif", "explanation.md", "primitives.png", "run.json", "workspace.png"]
    text = (report / "explanation.md").read_text(encoding="utf-8")
    assert "![the workspace as sensed](workspace.png)" in text and "SUCCESS" in text
    assert json.loads((report / "run.json").read_text(encoding="utf-8"))["success"] is True
    assert leftovers(tmp_path) == []
    again = mimic("run", "--demo", str(VIDEO), "--task", "pick-place", "--seed", "1", "--report", str(report))
    assert again.returncode == 0, again.stderr  # a report replaces the report it finds
    assert leftovers(tmp_path) == []


@pytest.mark.slow
def test_mimic_demo_is_the_main_job(tmp_path: Path) -> None:
    out = mimic("demo", "--out", str(tmp_path / "demo"))
    assert out.returncode == 0, out.stderr
    assert "SUCCESS" in out.stderr
    assert (tmp_path / "demo" / "explanation.md").is_file()
    assert (tmp_path / "demo" / "workspace.png").is_file()
