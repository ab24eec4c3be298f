"""The planner's front door: key primitives + workspace objects + knowledge base → a `Plan`.

    plan = make_plan(["idle", "move", "pick", "move", "place"], ["plastic-box", "banana"], kb)

Grounds the sequence (planner.ground), repeats demonstrated patterns (planner.generalize), simulates
the symbolic state step by step from the domain's effects, and derives the goal the demonstration
implies. A sequence that cannot become a valid plan gives a Plan with status FAILED and the
precondition that failed; `require_valid()` turns that into NoPlanError (exit 1).
"""

from __future__ import annotations

import difflib
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from enum import Enum
from typing import Any

from planner.compiled import static_predicates
from planner.domain import DEFAULT_DOMAIN, Domain, load_domain
from planner.errors import NoPlanError, PlanInputError
from planner.generalize import fit_run, grow_run, pair_runs
from planner.ground import ACTING, PASSIVE, Grounder, key_primitives
from planner.ranking import Evidence, Scorer
from planner.results import Grounded, GroundingResult, GroundStatus, Key, Origin
from planner.scene import Scene, build_scene
from planner.state import GroundAtom, State, apply, check, show

PRIMITIVES = (*PASSIVE, *ACTING)
# Fluents a demonstration means to bring about; the goal is those it made true, plus an empty hand.
GOAL_PREDICATES = ("in", "at-hand", "ontable", "poured", "opened", "pushed")


class PlanStatus(Enum):
    VALID = "valid"  # as recognised
    REPAIRED = "repaired"  # valid after the smallest change to the recognised sequence
    FAILED = "failed"  # no valid plan


@dataclass(frozen=True)
class Step:
    action: str
    args: tuple[str, ...]
    preconditions: tuple[str, ...]  # ground, all hold before the step
    effects: tuple[str, ...]  # the ones that fired
    origin: Origin
    primitive_index: int | None  # 1-based index in the recognised sequence; None if added
    p: float  # joint probability of this step's roles
    evidence: tuple[Evidence, ...]
    note: str = ""
    role: str = ""  # role grounding: the demonstration's role this step's objects were bound by

    @property
    def call(self) -> str:
        return f"{self.action}({', '.join(self.args)})"


@dataclass
class Plan:
    status: PlanStatus
    primitives: list[str]
    scene: Scene
    steps: list[Step] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)
    failed: tuple[str, ...] = ()  # the preconditions that failed, when FAILED
    repairs: list[str] = field(default_factory=list)
    generalized: list[str] = field(default_factory=list)
    goal: list[str] = field(default_factory=list)
    goal_atoms: list[GroundAtom] = field(default_factory=list)
    final_state: list[str] = field(default_factory=list)
    expansions: int = 0
    search: str = "exact"  # "beam" when the sequence was too long for the exact search (planner.ground)
    grounding: str = "paper"  # "roles" when bound by the demonstration's roles (planner.role_plan)
    roles: list[str] = field(default_factory=list)  # role grounding: "role: demonstrated -> bound"

    @property
    def valid(self) -> bool:
        return self.status is not PlanStatus.FAILED

    @property
    def joint_p(self) -> float:
        p = 1.0
        for s in self.steps:
            p *= s.p
        return p

    def require_valid(self) -> Plan:
        if not self.valid:
            raise NoPlanError(
                "no valid plan: " + "; ".join(self.errors),
                "check the recognised primitives and the detected objects",
                "L001",
            )
        return self


def check_primitives(primitives: Sequence[str]) -> list[str]:
    """Normalised primitive names, or a PlanInputError naming the bad one and its position."""
    out = [p.strip().lower() for p in primitives if p.strip()]
    if not out:
        raise PlanInputError(
            "the primitive sequence is empty",
            f"give --primitives with some of: {', '.join(PRIMITIVES)}",
            "L002",
        )
    for k, p in enumerate(out, start=1):
        if p not in PRIMITIVES:
            close = difflib.get_close_matches(p, PRIMITIVES, n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            raise PlanInputError(
                f"unknown primitive {p!r} at position {k}",
                f"{hint}known primitives: {', '.join(PRIMITIVES)}",
                "L003",
            )
    if not any(p in ACTING for p in out):
        raise PlanInputError(
            "nothing to plan: no primitive in the sequence acts on an object",
            f"add one of: {', '.join(ACTING)}",
            "L004",
        )
    return out


def make_plan(
    primitives: Sequence[str],
    objects: Sequence[str],
    kb: Any,
    domain: Domain | None = None,
    generalize: bool = True,
    repair: bool = True,
) -> Plan:
    """Ground, repeat, simulate.

    `kb` has `catalog` (resolve, ancestors) and `rank(action, objects, given=None)`: kb.api.KnowledgeBase.
    """
    prims = check_primitives(primitives)
    domain = domain or load_domain(DEFAULT_DOMAIN)
    scene = build_scene(objects, kb.catalog)
    grounder = Grounder(domain, scene, Scorer(kb, scene))
    key = key_primitives(prims)
    result, notes = _ground(key, grounder, generalize, repair)
    plan = Plan(PlanStatus.FAILED, prims, scene, expansions=result.expansions, search=result.search.value)
    if result.status is GroundStatus.FAILED:
        assert result.failure is not None
        plan.errors.append(result.failure.message)
        plan.failed = result.failure.failed
        return plan
    plan.repairs = [r.text() for r in result.repairs]
    steps = [
        replace(g, note=g.note or notes[0]) if g.origin is Origin.REPEATED and notes else g
        for g in result.steps
    ]
    plan.generalized = notes
    return finish(plan, steps, domain, PlanStatus.REPAIRED if result.repairs else PlanStatus.VALID)


def finish(plan: Plan, steps: list[Grounded], domain: Domain, status: PlanStatus) -> Plan:
    """The plan with its steps simulated from the scene's initial state, its final state and goal."""
    final = _simulate(plan, steps, domain)
    plan.status = status
    static = static_predicates(domain)  # facts no action changes say nothing about the outcome
    plan.final_state = sorted(show(a) for a in final if a[0] not in static)
    plan.goal_atoms = implied_goal(plan.scene.init, final)
    plan.goal = [show(a) for a in plan.goal_atoms]
    return plan


def _ground(
    key: Key, grounder: Grounder, generalize: bool, repair: bool
) -> tuple[GroundingResult, list[str]]:
    """Strict grounding, resized to the workspace when the demonstration repeated a pattern, then repair."""

    def strict(k: Key) -> GroundingResult:
        return grounder.ground(k, repair=False)

    result = strict(key)
    if generalize and result.status is GroundStatus.OK:
        grown = grow_run(key, result, lambda k, pins: grounder.ground(k, repair=False, fixed=pins), grounder)
        if grown is not None:
            return grown[1], [grown[2]]
    if result.status is GroundStatus.FAILED and generalize:
        for run in pair_runs(key):
            fitted = fit_run(
                key, run, list(range(run.count - 1, 0, -1)), strict, grounder, same_container=False
            )
            if fitted is not None:
                return fitted[1], [fitted[2]]
    if result.status is GroundStatus.FAILED and repair:
        return grounder.ground(key, repair=True), []
    return result, []


def _simulate(plan: Plan, steps: list[Grounded], domain: Domain) -> State:
    """Apply each step from the initial state, recording its preconditions and effects."""
    state = plan.scene.init
    for g in steps:
        schema = domain.schemas[g.action]
        pre = check(schema, g.args, state)
        if not pre.ok:  # never a plan that silently breaks a precondition
            raise NoPlanError(
                f"internal: {g.action}({', '.join(g.args)}) fails {' and '.join(pre.failed)}",
                "please report this demonstration",
                "L900",
            )
        state, fired = apply(schema, g.args, state)
        plan.steps.append(
            Step(
                g.action,
                g.args,
                pre.held,
                fired,
                g.origin,
                g.primitive_index,
                g.p,
                g.evidence,
                g.note,
                g.role,
            )
        )
    return state


def implied_goal(init: State, final: State) -> list[GroundAtom]:
    """What the demonstration brought about: goal fluents true at the end but not at the start,
    and an empty hand when it ends empty (else a planner may leave the bottle in the gripper)."""
    goal = sorted(a for a in final if a[0] in GOAL_PREDICATES and a not in init)
    if ("handempty",) in final:
        goal.append(("handempty",))
    return goal
