"""The shipped recogniser on each of the seven tasks' own demonstrations, rendered with fresh seeds.

Slow (each render is about half a minute here): `make test-slow`. A demonstration of a task must
perceive as the task file's primitive list, as the issue asks.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from mimic.tasks import load_task

REPO = Path(__file__).resolve().parents[2]
TASKS = sorted(p.stem for p in (REPO / "domains" / "tasks").glob("*.yaml"))


def mimic(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mimic", *args], capture_output=True, text=True, timeout=600, cwd=REPO
    )


@pytest.mark.slow
@pytest.mark.parametrize("task", TASKS)
def test_a_tasks_demonstration_perceives_as_its_primitives(task: str, tmp_path: Path) -> None:
    video = tmp_path / f"{task}.mp4"
    made = mimic("sim", "demonstrate", "--task", task, "-o", str(video), "--seed", "7071", "--fps", "15")
    assert made.returncode == 0, made.stderr
    result = mimic("perceive", str(video), "--json")
    assert result.returncode == 0, result.stderr
    expected = load_task(task, REPO / "domains").primitives
    assert json.loads(result.stdout)["key_primitives"] == expected
