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
# The shipped recogniser still gets this one wrong (issue 7 stays open for it): the hand setting the
# freed cap down on the table is read as a second rotate (seeds 7071 and 1; 2 and 3 are right).
# Strict, so that a better model that gets it right turns the mark into a failure to be removed.
KNOWN_WRONG = {
    "complex-2": "the cap set down after the rotate is read as a second rotate",
}
TASKS = [
    pytest.param(name, marks=pytest.mark.xfail(strict=True, reason=KNOWN_WRONG[name]))
    if name in KNOWN_WRONG
    else name
    for name in sorted(p.stem for p in (REPO / "domains" / "tasks").glob("*.yaml"))
]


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
