"""Task files: the seven shipped tasks load; every malformed file is refused with file:line:col."""

from __future__ import annotations

from pathlib import Path

import pytest

from kb.errors import InputError, SourceError
from mimic.tasks import GroundStep, list_tasks, load_task

DOMAINS = Path(__file__).resolve().parents[2] / "domains"
PAPER_TASKS = [
    "pick-place",
    "push-away",
    "open-bottle",
    "pour-water",
    "deliver-object",
    "complex-1",
    "complex-2",
]


def test_all_paper_tasks_are_shipped() -> None:
    assert set(PAPER_TASKS) <= set(list_tasks(DOMAINS))


@pytest.mark.parametrize("name", list_tasks(DOMAINS))
def test_every_task_file_loads(name: str) -> None:
    task = load_task(name, DOMAINS)
    assert task.name == name
    assert task.primitives and task.workspace_objects
    assert task.path == DOMAINS / "tasks" / f"{name}.yaml"


def test_pick_place_fields() -> None:
    task = load_task(DOMAINS / "tasks" / "pick-place.yaml", DOMAINS)
    assert task.demo_objects == ["plate", "apple"]
    assert task.primitives == ["idle", "move", "pick", "move", "place"]
    assert task.expected == [GroundStep("pick", ("banana",)), GroundStep("place", ("banana", "plastic-box"))]
    assert task.success[0].predicate == "inside"
    assert task.success[0].params == {"object": "banana", "container": "plastic-box"}


def test_unknown_task_name_lists_known_ones() -> None:
    with pytest.raises(InputError) as info:
        load_task("no-such-task", DOMAINS)
    assert "pick-place" in info.value.render()
    assert info.value.exit_code == 2


GOOD = """\
name: t
demonstration:
  objects: [apple]
  primitives: [idle, move, pick, move, place]
workspace:
  objects: [banana, plastic-box]
expected:
  - pick banana
  - place banana plastic-box
success:
  - {predicate: inside, object: banana, container: plastic-box}
"""

BAD = [
    # (replace this, with that, expected line, message fragment)
    ("primitives: [idle, move, pick", "primitives: [idle, mvoe, pick", 4, "unknown primitive 'mvoe'"),
    ("name: t\n", "name: t\ncolour: red\n", 2, "unknown key 'colour'"),
    ("workspace:\n  objects: [banana, plastic-box]\n", "workspace:\n  objects: []\n", 6, "is empty"),
    ("workspace:\n  objects: [banana, plastic-box]\n", "workspace: {}\n", 5, "missing field 'objects'"),
    ("  - pick banana\n", "  - pick banana apple\n", 8, "takes 1 object"),
    ("  - pick banana\n", "  - grab banana\n", 8, "unknown action 'grab'"),
    ("  - pick banana\n", "  - pick pear\n", 8, "'pear' is not a workspace object"),
    ("  - pick banana\n", "  - 3\n", 8, "must be a string"),
    ("{predicate: inside,", "{predicat: inside,", 11, "missing field 'predicate'"),
    ("container: plastic-box}", "container: [plastic-box]}", 11, "plain value"),
    ("objects: [banana, plastic-box]", "objects: [banana, banana]", 6, "listed twice"),
    ("objects: [banana, plastic-box]", "objects: [Banana!, plastic-box]", 6, "bad object name"),
    ("objects: [apple]", "objects: apple", 3, "must be a list"),
    ("container: plastic-box}", "container: bowl}", 11, "'bowl' is not a workspace object"),
    ("{predicate: inside,", "{predicate: [inside],", 11, "non-empty string"),
    (
        "  - {predicate: inside, object: banana, container: plastic-box}",
        "  - inside",
        11,
        "must be a mapping",
    ),
    ("expected:\n  - pick banana\n  - place banana plastic-box\n", "expected: {}\n", 7, "must be a list"),
    ("name: t", "name: [t]", 1, "non-empty string"),
    ("workspace:\n  objects: [banana, plastic-box]\n", "workspace: 5\n", 5, "must be a mapping"),
]


@pytest.mark.parametrize(("old", "new", "line", "fragment"), BAD)
def test_bad_task_file_is_located(tmp_path: Path, old: str, new: str, line: int, fragment: str) -> None:
    assert old in GOOD
    path = tmp_path / "t.yaml"
    path.write_text(GOOD.replace(old, new, 1))
    with pytest.raises(SourceError) as info:
        load_task(path, DOMAINS)
    assert info.value.location.line == line, info.value.render()
    assert info.value.location.col > 0
    assert fragment in info.value.render()
    assert str(path) in info.value.render()


def test_good_variant_loads(tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text(
        GOOD.replace("objects: [banana, plastic-box]", "objects: [banana, banana#2, plastic-box]")
    )
    task = load_task(path, DOMAINS)
    assert task.workspace_objects == ["banana", "banana#2", "plastic-box"]


def test_empty_file_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text("")
    with pytest.raises(SourceError, match="must be a mapping"):
        load_task(path, DOMAINS)
