"""Grounding the paper's tasks and a catalog of valid and invalid sequences, with the real kb."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest

from kb.api import KnowledgeBase
from kb.errors import InputError
from mimic.tasks import list_tasks, load_task
from planner.domain import Domain
from planner.errors import NoPlanError, PlanInputError
from planner.plan import Plan, PlanStatus, make_plan
from planner.results import Origin
from planner.role_plan import make_role_plan

DOMAINS = Path(__file__).resolve().parents[2] / "domains"
C1 = "idle move pick move place move pick move place move pick move place move pick move place".split()


def calls(plan: Plan) -> list[str]:
    return [s.call for s in plan.steps]


@pytest.mark.parametrize("name", list_tasks(DOMAINS))
def test_task_plans_as_expected(name: str, kb: KnowledgeBase, domain: Domain) -> None:
    task = load_task(name, DOMAINS)
    if name == "complex-1":
        # The paper's P(o|a) alone sends the grape and the orange to the person (the corpus hands
        # fruit to people): what the demonstration's roles are for (bench/grounding.py: both ways).
        demo = task.demonstration()
        assert demo is not None
        plan = make_role_plan(demo, task.workspace_objects, kb, domain)
    else:
        plan = make_plan(task.primitives, task.workspace_objects, kb, domain)
    assert plan.status is PlanStatus.VALID, plan.errors
    expected = [str(s) for s in task.expected]
    if name == "complex-1":  # the three items may come in any order, each once, before the box goes
        assert Counter(calls(plan)) == Counter(expected)
        assert calls(plan)[-2:] == expected[-2:]
    else:
        assert calls(plan) == expected
    assert all(s.origin is Origin.DEMONSTRATED for s in plan.steps)


def test_pick_place_goal_final_state_and_why(kb: KnowledgeBase, domain: Domain) -> None:
    plan = make_plan(["idle", "move", "pick", "move", "place"], ["plastic-box", "banana"], kb, domain)
    assert plan.goal == ["(in banana plastic-box)", "(handempty)"]
    assert "(in banana plastic-box)" in plan.final_state
    pick, place = plan.steps
    assert pick.primitive_index == 3 and place.primitive_index == 5
    assert "(handempty)" in pick.preconditions and "(holding banana)" in pick.effects
    assert place.evidence[0].given == "banana" and place.evidence[0].role == "target"
    assert pick.evidence[0].examples and ".txt:" in pick.evidence[0].examples[0]
    assert 0 < plan.joint_p <= 1


def test_alias_names_resolve(kb: KnowledgeBase, domain: Domain) -> None:
    plan = make_plan(["pick", "place"], ["plastic box", "Bananas"], kb, domain)
    assert calls(plan) == ["pick(banana)", "place(banana, plastic-box)"]


def test_unknown_class_is_kept_with_backoff(kb: KnowledgeBase, domain: Domain) -> None:
    plan = make_plan(["pick", "place"], ["gizmo", "plastic-box"], kb, domain)
    gizmo = plan.scene.get("gizmo")
    assert not gizmo.known and gizmo.type == "graspable"
    assert plan.valid and calls(plan)[0] == "pick(gizmo)"


def test_two_of_a_class_are_two_instances(kb: KnowledgeBase, domain: Domain) -> None:
    plan = make_plan(["pick", "place", "pick", "place"], ["apple", "apple", "plastic-box"], kb, domain)
    assert plan.scene.names[:2] == ["apple", "apple#2"]
    assert sorted(calls(plan)) == sorted(
        ["pick(apple)", "place(apple, plastic-box)", "pick(apple#2)", "place(apple#2, plastic-box)"]
    )


# --- repairs and refusals -------------------------------------------------------------------------

REPAIRS = [
    # (primitives, objects, expected calls, fragment of the repair note)
    (
        "idle move place",
        "plastic-box banana",
        ["pick(banana)", "place(banana, plastic-box)"],
        "inserted pick(banana)",
    ),
    (
        "idle move tilt",
        "paper-box blue-bottle",
        ["pick(blue-bottle)", "tilt(blue-bottle, paper-box)"],
        "needs (holding blue-bottle)",
    ),
    ("rotate rotate", "blue-bottle", ["rotate(blue-bottle)"], "fails (closed blue-bottle)"),
    (
        "pick pick place",
        "plastic-box banana apple",
        ["pick(apple)", "place(apple, plastic-box)", "pick(banana)", "place(banana, plastic-box)"],
        "inserted place(apple, plastic-box) before primitive #2: pick(banana) needs (handempty)",
    ),
    (
        "pick rotate",
        "blue-bottle",
        ["rotate(blue-bottle)"],
        "dropped pick at primitive #1: so that rotate(blue-bottle) has (handempty) and (ontable blue-bottle)",
    ),
    (
        "pick pick",
        "banana",
        ["pick(banana)"],
        "dropped pick at primitive #2: no pick can happen here: pick(banana), the likeliest, fails (hand",
    ),
]


@pytest.mark.parametrize(("prims", "objs", "expected", "fragment"), REPAIRS)
def test_invalid_sequence_is_repaired(
    kb, domain: Domain, prims: str, objs: str, expected, fragment: str
) -> None:
    plan = make_plan(prims.split(), objs.split(), kb, domain)
    assert plan.status is PlanStatus.REPAIRED
    if expected is not None:
        assert calls(plan) == expected
    assert any(fragment in r for r in plan.repairs), plan.repairs
    assert not any(r.endswith("applies") for r in plan.repairs), plan.repairs  # a reason, not a contradiction
    added = [s for s in plan.steps if s.origin is Origin.INSERTED]
    assert all(s.note and s.primitive_index is None for s in added)


REFUSALS = [
    ("rotate", "banana plastic-box", "no pourable for rotate"),
    ("idle move tilt", "banana plastic-box", "no pourable for tilt"),
    ("push", "human-hand", "push"),
]


@pytest.mark.parametrize(("prims", "objs", "fragment"), REFUSALS)
def test_unrepairable_sequence_is_refused(
    kb: KnowledgeBase, domain: Domain, prims: str, objs: str, fragment: str
) -> None:
    plan = make_plan(prims.split(), objs.split(), kb, domain)
    assert plan.status is PlanStatus.FAILED and not plan.steps
    assert fragment in plan.errors[0]
    with pytest.raises(NoPlanError) as info:
        plan.require_valid()
    assert info.value.exit_code == 1


def test_no_repair_refuses_with_failed_precondition(kb: KnowledgeBase, domain: Domain) -> None:
    plan = make_plan(["idle", "move", "place"], ["plastic-box", "banana"], kb, domain, repair=False)
    assert plan.status is PlanStatus.FAILED
    assert "primitive #3 `place`" in plan.errors[0]
    assert any(f.startswith("(holding ") for f in plan.failed), plan.failed


def test_delivered_box_is_not_used_again(kb: KnowledgeBase, domain: Domain) -> None:
    plan = make_plan(
        ["pick", "place", "pick", "place"],
        ["plastic-box", "human-hand"],
        kb,
        domain,
        repair=False,
        generalize=False,
    )
    assert not plan.valid  # after the hand-over nothing is left on the table to pick
    assert "(ontable" in " ".join(plan.failed)


@pytest.mark.parametrize(
    ("prims", "objs", "fragment"),
    [
        ([], ["banana"], "sequence is empty"),
        (["", " "], ["banana"], "sequence is empty"),
        (["pick", "plaec"], ["banana"], "unknown primitive 'plaec' at position 2"),
        (["idle", "move"], ["banana"], "nothing to plan"),
        (["pick"], [], "no objects detected"),
        (["pick"], ["", ""], "no objects detected"),
        (["pick"], ["ban@na"], "bad object name"),
    ],
)
def test_bad_input_is_exit_2(kb: KnowledgeBase, domain: Domain, prims, objs, fragment: str) -> None:
    with pytest.raises(PlanInputError) as info:
        make_plan(prims, objs, kb, domain)
    assert fragment in info.value.render()
    assert isinstance(info.value, InputError) and info.value.exit_code == 2


def test_close_primitive_name_is_suggested(kb: KnowledgeBase, domain: Domain) -> None:
    with pytest.raises(PlanInputError, match="did you mean 'place'"):
        make_plan(["pick", "plaec"], ["banana"], kb, domain)


# --- repeats ------------------------------------------------------------------------------------


def test_complex_1_with_four_items_puts_four_in_the_box(kb: KnowledgeBase, domain: Domain) -> None:
    objs = ["plastic-box", "apple", "toy-train", "corn", "pear", "human-hand"]
    plan = make_plan(C1, objs, kb, domain)
    into = sorted(s.args[0] for s in plan.steps if s.action == "place" and s.args[1] == "plastic-box")
    assert into == ["apple", "corn", "pear", "toy-train"]
    assert calls(plan)[-2:] == ["pick(plastic-box)", "place(plastic-box, human-hand)"]
    assert plan.generalized and "repeated" in plan.generalized[0]
    repeated = [s for s in plan.steps if s.origin is Origin.REPEATED]
    assert len(repeated) == 2 and all(s.note for s in repeated)


def test_complex_1_with_two_items_puts_two_in_the_box(kb: KnowledgeBase, domain: Domain) -> None:
    plan = make_plan(C1, ["plastic-box", "apple", "toy-train", "human-hand"], kb, domain)
    assert plan.status is PlanStatus.VALID
    assert Counter(calls(plan)) == Counter(
        [
            "pick(apple)",
            "place(apple, plastic-box)",
            "pick(toy-train)",
            "place(toy-train, plastic-box)",
            "pick(plastic-box)",
            "place(plastic-box, human-hand)",
        ]
    )
    assert plan.generalized


def test_no_generalize_keeps_the_demonstrated_count(kb: KnowledgeBase, domain: Domain) -> None:
    objs = ["plastic-box", "apple", "toy-train", "corn", "pear", "human-hand"]
    plan = make_plan(C1, objs, kb, domain, generalize=False)
    assert len(plan.steps) == 8 and not plan.generalized
    assert all(s.origin is Origin.DEMONSTRATED for s in plan.steps)


def test_pick_place_is_not_generalised(kb: KnowledgeBase, domain: Domain) -> None:
    # One pick → place is no repeated pattern: the second fruit stays where it is.
    plan = make_plan(["pick", "place"], ["plastic-box", "banana", "apple"], kb, domain)
    assert len(plan.steps) == 2 and not plan.generalized


def test_long_sequence_falls_back_to_the_beam_and_stays_valid(kb: KnowledgeBase, domain: Domain) -> None:
    from bench.planner import LONG_OBJECTS, LONG_PRIMITIVES

    plan = make_plan(LONG_PRIMITIVES, LONG_OBJECTS, kb, domain, generalize=False)
    assert plan.valid and plan.search == "beam" and len(plan.steps) == 40
    assert [s.action for s in plan.steps] == LONG_PRIMITIVES  # every recognised primitive kept, in order
    small = make_plan(["pick", "place"], ["plastic-box", "banana"], kb, domain)
    assert small.search == "exact"


def test_export_refuses_what_it_cannot_write(kb: KnowledgeBase, domain: Domain, tmp_path: Path) -> None:
    from planner.export import problem_text, write_pddl

    good = make_plan(["pick", "place"], ["apple", "apple", "plastic-box"], kb, domain)
    assert "apple_2" in problem_text(good) and "apple#2" not in problem_text(good)
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    with pytest.raises(InputError, match="cannot create"):
        write_pddl(good, blocker / "out", DOMAINS / "manipulation.pddl")
    failed = make_plan(["rotate"], ["banana"], kb, domain)
    with pytest.raises(InputError, match="no valid plan to export"):
        write_pddl(failed, tmp_path / "out", DOMAINS / "manipulation.pddl")


def test_long_or_crowded_sequences_are_repaired_too(kb: KnowledgeBase, domain: Domain) -> None:
    from bench.planner import LONG_OBJECTS, LONG_PRIMITIVES

    plan = make_plan(["place", *LONG_PRIMITIVES], LONG_OBJECTS, kb, domain, generalize=False)
    assert plan.status is PlanStatus.REPAIRED and len(plan.steps) == 42
    assert plan.steps[0].origin is Origin.INSERTED and plan.steps[0].action == "pick"
    # Eight steps over 30 objects: the exact repair search runs out and the local repair answers.
    prims = ["place", "pick", "pick", "place", "tilt", "rotate", "rotate", "push"]
    crowded = make_plan(prims, LONG_OBJECTS, kb, domain, generalize=False)
    assert crowded.status is PlanStatus.REPAIRED and 1 <= len(crowded.repairs) <= 3
    # The local repair's drop reason comes from the failure's detail, not from parsing its message.
    assert any(
        r.startswith("dropped tilt at primitive #5: no tilt can happen here: tilt(") and "fails (holding" in r
        for r in crowded.repairs
    ), crowded.repairs
    assert [s.action for s in crowded.steps if s.origin is Origin.DEMONSTRATED][-3:] == [
        "rotate",
        "rotate",
        "push",
    ]


def test_a_box_is_not_put_into_the_cup_it_holds(domain: Domain) -> None:
    from planner.state import check

    schema = domain.schemas["place"]
    state = frozenset(
        {("holding", "plastic-box"), ("container", "cup"), ("reachable", "cup"), ("in", "cup", "plastic-box")}
    )
    assert check(schema, ("plastic-box", "cup"), state).failed == ("(not (in cup plastic-box))",)
    assert check(schema, ("plastic-box", "cup"), state - {("in", "cup", "plastic-box")}).ok


def test_catalog_flags_give_pddl_types(kb: KnowledgeBase) -> None:
    from planner.scene import build_scene

    scene = build_scene(["plate", "human-hand", "cup", "blue-bottle", "apple", "bowl"], kb.catalog)
    types = {i.name: i.type for i in scene.instances}
    assert types == {
        "plate": "receptacle",
        "human-hand": "hand",
        "cup": "carrier",
        "blue-bottle": "pourable",
        "apple": "graspable",
        "bowl": "receptacle",
        "table": "surface",
    }
    assert ("closed", "blue-bottle") in scene.init and ("ontable", "human-hand") not in scene.init
    assert ("is-hand", "human-hand") in scene.init and ("is-surface", "table") in scene.init


def test_conditional_effects_apply_as_pddl_says(domain: Domain) -> None:
    from planner.state import apply

    place = domain.schemas["place"]
    held = frozenset(
        {
            ("holding", "apple"),
            ("reachable", "apple"),
            ("reachable", "human-hand"),
            ("container", "human-hand"),
            ("is-hand", "human-hand"),
        }
    )
    after, fired = apply(place, ("apple", "human-hand"), held)
    assert ("at-hand", "apple", "human-hand") in after and ("reachable", "apple") not in after
    assert ("in", "apple", "human-hand") not in after and ("handempty",) in after
    assert "(not (reachable apple))" in fired


def test_search_rules_out_what_cannot_hold(kb: KnowledgeBase, domain: Domain) -> None:
    plan = make_plan(
        ["pick", "place", "pick", "place"],
        ["banana", "plastic-box", "human-hand"],
        kb,
        domain,
        generalize=False,
        repair=False,
    )
    assert calls(plan) == [
        "pick(banana)",
        "place(banana, plastic-box)",
        "pick(plastic-box)",
        "place(plastic-box, human-hand)",
    ]
    # In the box the banana is not picked again; the box does not go into itself; a hand is never picked.
    from planner.state import check

    after_first = plan.scene.init - {("ontable", "banana"), ("handempty",)} | {
        ("in", "banana", "plastic-box"),
        ("handempty",),
    }
    assert "(ontable banana)" in check(domain.schemas["pick"], ("banana",), after_first).failed
    holding_box = after_first - {("handempty",), ("ontable", "plastic-box")} | {("holding", "plastic-box")}
    assert (
        "(not (= plastic-box plastic-box))"
        in check(domain.schemas["place"], ("plastic-box", "plastic-box"), holding_box).failed
    )
    assert not domain.is_subtype(plan.scene.get("human-hand").type, "graspable")
