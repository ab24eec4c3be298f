"""A task file's success checks are checked whole when it loads, not after a trial has run:
an unknown predicate, a missing or unknown parameter, a number out of range — each at its line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from kb.errors import SourceError
from kb.yamlio import loads_yaml
from mimic.tasks import parse_task

ROOT = Path(__file__).resolve().parents[2]
HEAD = (
    "name: t\n"
    "demonstration: {primitives: [idle, move, pick, move, place]}\n"
    "workspace: {objects: [plastic-box, banana]}\n"
    "success:\n"
)


def _error(check: str) -> SourceError:
    text = HEAD + f"  - {check}\n"
    with pytest.raises(SourceError) as err:
        parse_task(loads_yaml(text, "t.yaml"), Path("t.yaml"))
    return err.value


@pytest.mark.parametrize(
    ("check", "code", "words"),
    [
        ("{predicate: insde, object: banana, container: plastic-box}", "T014", "unknown success predicate"),
        ("{predicate: inside, object: banana}", "T015", "needs a 'container'"),
        ("{predicate: poured, container: plastic-box}", "T015", "needs a 'object'"),
        ("{predicate: inside, object: banana, container: plastic-box, colour: red}", "T016", "no parameter"),
        ("{predicate: pushed, object: banana, min_distance: .inf}", "T017", "min_distance must be"),
        ("{predicate: pushed, object: banana, min_distance: -1}", "T017", "min_distance must be"),
        ("{predicate: poured, object: banana, container: plastic-box, min_fraction: 1.5}", "T017", "from 0"),
        ("{predicate: cap-turned, object: banana, min_degrees: lots}", "T017", "min_degrees"),
    ],
)
def test_a_bad_success_check_is_refused_at_its_line(check: str, code: str, words: str) -> None:
    err = _error(check)
    assert err.code == code and words in err.message
    assert err.location.line == 5 and err.hint


def test_good_checks_with_their_optional_parameters_load() -> None:
    text = HEAD + (
        "  - {predicate: inside, object: banana, container: plastic-box}\n"
        "  - {predicate: pushed, object: banana, min_distance: 0.1, target: table}\n"
    )
    task = parse_task(loads_yaml(text, "t.yaml"), Path("t.yaml"))
    assert [s.predicate for s in task.success] == ["inside", "pushed"]


def test_plan_refuses_the_task_before_any_trial(tmp_path: Path) -> None:
    task = tmp_path / "bad.yaml"
    task.write_text(HEAD + "  - {predicate: inside, object: banana}\n")
    result = subprocess.run(
        [sys.executable, "-m", "mimic", "sim", "run", "--task", str(task)],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )
    assert result.returncode == 2
    assert f"{task}:5:" in result.stderr and "needs a 'container'" in result.stderr
    assert "trial" not in result.stderr  # refused at load, before a scene was drawn
