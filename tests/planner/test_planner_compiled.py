"""The compiled fast path (planner.compiled) agrees with the reference semantics (planner.state):
the same applicable groundings and the same successor states, at every state along each task's plan."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from kb.api import KnowledgeBase
from mimic.tasks import list_tasks, load_task
from planner.compiled import CompiledSchema, static_predicates
from planner.domain import Domain
from planner.ground import ACTING, Grounder
from planner.plan import PlanStatus, make_plan
from planner.ranking import Scorer
from planner.state import applicable, apply

DOMAINS = Path(__file__).resolve().parents[2] / "domains"


@pytest.mark.parametrize("name", list_tasks(DOMAINS))
def test_compiled_agrees_with_reference_along_the_plan(name: str, kb: KnowledgeBase, domain: Domain) -> None:
    task = load_task(name, DOMAINS)
    plan = make_plan(task.primitives, task.workspace_objects, kb, domain)
    assert plan.status is PlanStatus.VALID, plan.errors
    grounder = Grounder(domain, plan.scene, Scorer(kb, plan.scene))
    static = static_predicates(domain)
    assert static == {"container", "is-hand", "is-surface"}
    compiled = {}
    for action in ACTING:
        typed = [grounder.candidates(t) for _, t in domain.schemas[action].params]
        compiled[action] = (CompiledSchema(domain.schemas[action], typed, plan.scene.init, static), typed)
    state = plan.scene.init
    checked = 0
    for step in [*plan.steps, None]:  # every state the plan passes through, the final one too
        for action, (fast, typed) in compiled.items():
            schema = domain.schemas[action]
            reference = {args for args in itertools.product(*typed) if applicable(schema, args, state)}
            assert set(fast.applicable(state)) == reference, (action, sorted(state))
            assert len(fast.applicable(state)) == len(reference)  # no grounding twice
            for args in reference:
                assert fast.successor(args, state) == apply(schema, args, state)[0], (action, args)
                checked += 1
        if step is None:
            break
        fast = compiled[step.action][0]
        assert step.args in fast.applicable(state)
        after = apply(domain.schemas[step.action], step.args, state)[0]
        assert fast.successor(step.args, state) == after
        state = after
    assert checked >= len(plan.steps)  # the plan's own steps at least were compared
