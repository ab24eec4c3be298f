"""Every plan checked by an independent validator that applies preconditions and effects
(unified-planning's SequentialPlanValidator), and solved again by Fast Downward from the same
exported problem: the off-the-shelf plan must reach the same goal."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from bench.planner import LONG_OBJECTS, LONG_PRIMITIVES
from kb.api import KnowledgeBase
from mimic.tasks import list_tasks, load_task
from planner.domain import Domain
from planner.export import write_pddl
from planner.plan import Plan, make_plan

up = pytest.importorskip("unified_planning.shortcuts")
DOMAINS = Path(__file__).resolve().parents[2] / "domains"
DOMAIN_FILE = DOMAINS / "manipulation.pddl"
C1 = "idle move pick move place move pick move place move pick move place move pick move place".split()

CASES = [(n, None, None) for n in list_tasks(DOMAINS)] + [
    ("four-items", C1, ["plastic-box", "apple", "toy-train", "corn", "pear", "human-hand"]),
    ("repaired", ["idle", "move", "place"], ["plastic-box", "banana"]),
    ("twins", ["pick", "place", "pick", "place"], ["apple", "apple", "plastic-box"]),
    ("long-40x30", LONG_PRIMITIVES, LONG_OBJECTS),
]


def _up_problem(folder: Path) -> tuple[Any, Any]:
    from unified_planning.io import PDDLReader

    up.get_environment().credits_stream = None
    reader = PDDLReader()
    problem = reader.parse_problem(str(folder / "domain.pddl"), str(folder / "problem.pddl"))
    return reader, problem


def _validate(problem: Any, plan: Any) -> Any:
    from unified_planning.engines import SequentialPlanValidator

    return SequentialPlanValidator().validate(problem, plan)


def _export(name: str, prims, objs, kb: KnowledgeBase, domain: Domain, tmp_path: Path) -> tuple[Plan, Path]:
    if prims is None:
        task = load_task(name, DOMAINS)
        prims, objs = task.primitives, task.workspace_objects
    plan = make_plan(prims, objs, kb, domain)
    assert plan.valid, plan.errors
    write_pddl(plan, tmp_path, DOMAIN_FILE, domain.name)
    return plan, tmp_path


@pytest.mark.parametrize(("name", "prims", "objs"), CASES, ids=[c[0] for c in CASES])
def test_plan_is_valid_for_an_independent_validator(
    name: str,
    prims: list[str] | None,
    objs: list[str] | None,
    kb: KnowledgeBase,
    domain: Domain,
    tmp_path: Path,
) -> None:
    from unified_planning.engines import ValidationResultStatus

    plan, folder = _export(name, prims, objs, kb, domain, tmp_path)
    reader, problem = _up_problem(folder)
    ours = reader.parse_plan(problem, str(folder / "plan.pddl"))
    assert len(ours.actions) == len(plan.steps)
    assert _validate(problem, ours).status == ValidationResultStatus.VALID


def test_validator_rejects_a_broken_plan(kb: KnowledgeBase, domain: Domain, tmp_path: Path) -> None:
    """The check above can fail: the same plan with its two steps swapped is refused."""
    from unified_planning.engines import ValidationResultStatus

    _, folder = _export("pick-place", None, None, kb, domain, tmp_path)
    lines = (folder / "plan.pddl").read_text().splitlines()
    (folder / "plan.pddl").write_text("\n".join([lines[1], lines[0]]) + "\n")
    reader, problem = _up_problem(folder)
    broken = reader.parse_plan(problem, str(folder / "plan.pddl"))
    assert _validate(problem, broken).status == ValidationResultStatus.INVALID


@pytest.mark.parametrize(("name", "prims", "objs"), CASES, ids=[c[0] for c in CASES])
def test_fast_downward_reaches_the_same_goal(
    name: str,
    prims: list[str] | None,
    objs: list[str] | None,
    kb: KnowledgeBase,
    domain: Domain,
    tmp_path: Path,
) -> None:
    from unified_planning.engines import PlanGenerationResultStatus, ValidationResultStatus

    plan, folder = _export(name, prims, objs, kb, domain, tmp_path)
    _, problem = _up_problem(folder)
    with up.OneshotPlanner(name="fast-downward") as planner:
        result = planner.solve(problem)
    assert result.status in (
        PlanGenerationResultStatus.SOLVED_SATISFICING,
        PlanGenerationResultStatus.SOLVED_OPTIMALLY,
    )
    # Valid on the problem means: every precondition held and the (same) goal holds at the end.
    assert _validate(problem, result.plan).status == ValidationResultStatus.VALID
    assert len(result.plan.actions) <= len(plan.steps)
