"""The simulated trials run the plan grounded by the demonstration's roles, on the workspace given."""

from __future__ import annotations

from mimic.config import BUNDLED_DOMAINS
from mimic.simulate import ground
from mimic.tasks import load_task


def steps_of(task: str, objects: list[str]) -> list[tuple[str, tuple[str, ...]]]:
    spec = load_task(BUNDLED_DOMAINS / "tasks" / f"{task}.yaml")
    return [(s.action, tuple(s.args)) for s in ground(spec, objects, BUNDLED_DOMAINS)]


def test_two_items_go_into_the_box_then_the_box_to_the_person() -> None:
    steps = steps_of("complex-1", ["plastic-box", "pear", "lemon", "human-hand"])
    assert steps == [
        ("pick", ("pear",)),
        ("place", ("pear", "plastic-box")),
        ("pick", ("lemon",)),
        ("place", ("lemon", "plastic-box")),
        ("pick", ("plastic-box",)),
        ("place", ("plastic-box", "human-hand")),
    ]


def test_four_items_all_go_in_before_the_delivery() -> None:
    steps = steps_of("complex-1", ["plastic-box", "pear", "lemon", "apple", "banana", "human-hand"])
    placed = [args[0] for action, args in steps if action == "place" and args[1] == "plastic-box"]
    assert sorted(placed) == ["apple", "banana", "lemon", "pear"]
    assert steps[-1] == ("place", ("plastic-box", "human-hand"))
