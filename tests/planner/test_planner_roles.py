"""Role grounding: the roles read from a demonstration's steps, their binding to a workspace, the
command line, and the variation report (both groundings, every plan through unified-planning)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bench.grounding import ALL, VARIATIONS, report
from kb.api import KnowledgeBase
from mimic.cli import main
from mimic.tasks import load_task
from planner.domain import Domain
from planner.explain import plan_json
from planner.role_plan import Demonstration, make_role_plan
from planner.roles import Kind, derive_roles

DOMAINS = Path(__file__).resolve().parents[2] / "domains"
C1 = load_task("complex-1", DOMAINS)


def _demo(name: str) -> Demonstration:
    demo = load_task(name, DOMAINS).demonstration()
    assert demo is not None
    return demo


def test_complex_1_has_one_repeated_role_and_a_container_that_is_delivered() -> None:
    demo = _demo("complex-1")
    roles = derive_roles(demo.steps, {"human-hand": Kind(person=True)})
    by = {r.members: r for r in roles}
    items = by[("carambola", "croissant", "cake")]
    assert items.repeated and items.words == ("item",) and items.block == (0, 6)
    assert by[("paper-box",)].words == ("container", "delivered")
    assert by[("human-hand",)].words == ("recipient",)


def test_complex_2_roles() -> None:
    demo = _demo("complex-2")
    kinds = {"human-hand": Kind(person=True), "table": Kind(surface=True)}
    words = {r.members: r.words for r in derive_roles(demo.steps, kinds)}
    assert words[("black-bottle",)] == ("opened", "vessel", "put down")
    assert words[("paper-box",)] == ("poured into", "delivered")


def test_interleaved_items_are_not_one_repeated_role() -> None:
    steps = (
        ("pick", ("apple",)),
        ("pick", ("pear",)),
        ("place", ("apple", "box")),
        ("place", ("pear", "box")),
    )
    roles = derive_roles(steps, {})
    assert not any(r.repeated for r in roles)


@pytest.mark.parametrize(
    ("objects", "inside"),
    [
        (
            ["plastic-box", "apple", "toy-train", "corn", "pear", "human-hand"],
            {"apple", "toy-train", "corn", "pear"},
        ),
        (["plastic-box", "pear", "lemon", "human-hand"], {"pear", "lemon"}),
    ],
    ids=["four items", "two items"],
)
def test_complex_1_every_item_into_the_box_then_the_box_to_the_person(
    objects: list[str], inside: set[str], kb: KnowledgeBase, domain: Domain
) -> None:
    plan = make_role_plan(_demo("complex-1"), objects, kb, domain)
    assert plan.valid, plan.errors
    calls = [s.call for s in plan.steps]
    assert calls[-2:] == ["pick(plastic-box)", "place(plastic-box, human-hand)"]
    assert {s.args[0] for s in plan.steps if s.action == "place" and s.args[1] == "plastic-box"} == inside
    assert len(calls) == 2 * len(inside) + 2
    # each step says which role bound its objects
    assert all(s.role.startswith("roles: ") for s in plan.steps)
    assert "the container every item went into" in plan.steps[-1].role


def test_no_generalize_keeps_the_demonstrated_count(kb: KnowledgeBase, domain: Domain) -> None:
    objects = ["plastic-box", "apple", "toy-train", "corn", "pear", "human-hand"]
    plan = make_role_plan(_demo("complex-1"), objects, kb, domain, generalize=False)
    assert sum(1 for s in plan.steps if s.action == "pick") == 4  # three items and the box


def test_a_role_nothing_can_play_is_a_clear_failure(kb: KnowledgeBase, domain: Domain) -> None:
    plan = make_role_plan(_demo("complex-1"), ["apple", "pear", "human-hand"], kb, domain)
    assert not plan.valid
    assert "nothing that can be the container every item went into" in plan.errors[0]


def test_a_repeated_role_with_nothing_to_bind_is_a_failure_not_an_empty_plan(
    kb: KnowledgeBase, domain: Domain
) -> None:
    steps = (
        ("pick", ("apple",)),
        ("place", ("apple", "plate")),
        ("pick", ("pear",)),
        ("place", ("pear", "plate")),
    )
    plan = make_role_plan(
        Demonstration(("apple", "pear", "plate"), steps), ["plate", "blue-bottle"], kb, domain
    )
    assert not plan.valid and "an item put into a container" in plan.errors[0]
    plan = make_role_plan(Demonstration(("apple", "pear", "plate"), steps), ["plate", "lemon"], kb, domain)
    assert [s.call for s in plan.steps] == ["pick(lemon)", "place(lemon, plate)"]


def test_steps_naming_objects_the_demonstration_lacks_are_refused(kb: KnowledgeBase) -> None:
    from planner.errors import PlanInputError

    demo = Demonstration(("apple",), (("pick", ("pear",)),))
    with pytest.raises(PlanInputError) as info:
        make_role_plan(demo, ["apple"], kb)
    assert info.value.exit_code == 2 and "pear" in str(info.value)


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as info:
        main(list(argv))
    out, err = capsys.readouterr()
    return int(info.value.code or 0), out, err


def test_plan_task_grounds_by_roles_by_default(capsys: pytest.CaptureFixture[str]) -> None:
    objs = "plastic-box,pear,lemon,human-hand"
    code, out, _ = run(capsys, "plan", "--task", "complex-1", "--objects", objs, "--json")
    doc = json.loads(out)
    assert code == 0 and doc["grounding"] == "roles"
    assert [s["args"][1] for s in doc["steps"] if s["action"] == "place"] == ["plastic-box"] * 2 + [
        "human-hand"
    ]
    assert all("roles: " in s["why"] for s in doc["steps"])
    code, out, _ = run(
        capsys, "plan", "--task", "complex-1", "--objects", objs, "--grounding", "paper", "--json"
    )
    assert code == 0 and json.loads(out)["grounding"] == "paper"


def test_primitives_keep_todays_grounding(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "plan", "--primitives", "pick,place", "--objects", "banana,plate", "--json")
    assert code == 0 and json.loads(out)["grounding"] == "paper"


@pytest.mark.parametrize(
    ("argv", "code"),
    [
        (["--primitives", "pick,place", "--objects", "banana,plate", "--grounding", "roles"], "L008"),
        (["--task", "complex-1", "--grounding", "magic"], "L009"),
        (["--task", "complex-1", "--primitives", "pick,place", "--grounding", "roles"], "L010"),
    ],
)
def test_bad_grounding_requests_exit_2(
    capsys: pytest.CaptureFixture[str], argv: list[str], code: str
) -> None:
    got, _, err = run(capsys, "plan", *argv)
    assert got == 2 and f"error[{code}]" in err


def test_a_task_with_only_primitives_cannot_ground_by_roles(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    task = tmp_path / "t.yaml"
    task.write_text(
        "name: t\ndemonstration:\n  primitives: [idle, move, pick, move, place]\n"
        "workspace:\n  objects: [banana, plate]\n",
        encoding="utf-8",
    )
    code, out, _ = run(capsys, "plan", "--task", str(task), "--json")
    assert code == 0 and json.loads(out)["grounding"] == "paper"
    code, _, err = run(capsys, "plan", "--task", str(task), "--grounding", "roles")
    assert code == 2 and "error[L008]" in err and "t.yaml" in err


def test_role_plan_json_keeps_the_design_shape(kb: KnowledgeBase, domain: Domain) -> None:
    doc = plan_json(make_role_plan(_demo("pick-place"), ["plastic-box", "banana"], kb, domain))
    assert {"valid", "errors", "steps"} <= set(doc)
    assert set(doc["steps"][0]) >= {"action", "args", "preconditions", "effects", "why"}


def _check_report(validate: bool) -> None:
    rows = report(check=validate)
    assert len(rows) == 2 * len(ALL) >= 100
    assert all(r.validated for r in rows), [r for r in rows if not r.validated]
    roles = [r for r in rows if r.grounding == "roles"]
    assert all(r.right for r in roles), [r for r in roles if not r.right]
    tasks = {v.task for v in VARIATIONS}
    paper = [r for r in rows if r.grounding == "paper" and r.variation in tasks]
    assert len(paper) == 7 and all(r.right for r in paper), paper
    # the check can fail: the paper's grounding hands the two items to the person
    wrong = {r.variation for r in rows if r.grounding == "paper" and not r.right}
    assert "complex-1 2 items" in wrong


def test_variations_roles_right_everywhere_paper_right_on_the_seven_tasks() -> None:
    """The report bench/grounding.py prints, judged on the plans' goals (the planner's own checks)."""
    _check_report(validate=False)


@pytest.mark.slow
def test_variations_pass_the_independent_validator() -> None:
    """The same report with every plan through unified-planning's validator (about 25 s)."""
    pytest.importorskip("unified_planning.shortcuts")
    _check_report(validate=True)


def test_role_plans_of_complex_1_pass_the_independent_validator(kb: KnowledgeBase, domain: Domain) -> None:
    pytest.importorskip("unified_planning.shortcuts")
    from bench.grounding import validated

    for objects in (
        ["plastic-box", "pear", "lemon", "human-hand"],
        ["plastic-box", "paper-box", "apple", "human-hand"],
    ):
        plan = make_role_plan(_demo("complex-1"), objects, kb, domain)
        assert plan.valid and validated(plan, domain.name)


def test_a_perceived_video_with_objects_grounds_by_roles(kb: KnowledgeBase, domain: Domain) -> None:
    from mimic.pipeline import demonstration_from_segments

    seg = [
        {"primitive": "idle", "object": None, "target": None},
        {"primitive": "pick", "object": "apple", "target": None},
        {"primitive": "place", "object": "apple", "target": "plate"},
    ]
    demo = demonstration_from_segments(seg)
    assert demo == Demonstration(
        ("apple", "plate"), (("idle", ()), ("pick", ("apple",)), ("place", ("apple", "plate")))
    )
    plan = make_role_plan(demo, ["plastic-box", "tray", "banana"], kb, domain)
    assert [s.call for s in plan.steps] == ["pick(banana)", "place(banana, tray)"]
    # until perception can tell an acting segment's objects, there is no demonstration to read
    assert demonstration_from_segments([{**seg[2], "target": None}]) is None
