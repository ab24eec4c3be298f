"""The wiring from a task to the steps the robot runs: key primitives + objects + kb → a plan.

`mimic plan` and `mimic sim run` both come through `plan_primitives`, so what a dry run explains is
what the simulation executes. Heavy parts load lazily: the knowledge base from its cache, the
domain once per file version (planner.domain caches it).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from mimic.tasks import GroundStep, Task
    from planner.plan import Plan
    from planner.role_plan import Demonstration


def plan_primitives(
    primitives: Sequence[str],
    objects: Sequence[str],
    domains: Path,
    *,
    domain_file: Path | None = None,
    cache_dir: Path | None = None,
    generalize: bool = True,
    repair: bool = True,
) -> Plan:
    """Ground a key-primitive sequence on detected objects with the knowledge base."""
    from kb.api import KnowledgeBase
    from planner.domain import load_domain
    from planner.plan import make_plan

    domain = load_domain(domain_file or Path(domains) / "manipulation.pddl")
    kb = KnowledgeBase.load(Path(domains), None, cache_dir)
    return make_plan(list(primitives), list(objects), kb, domain, generalize=generalize, repair=repair)


def plan_task(
    task: Task,
    objects: Sequence[str] | None,
    domains: Path,
    *,
    grounding: str | None = None,
    domain_file: Path | None = None,
    cache_dir: Path | None = None,
    generalize: bool = True,
    repair: bool = True,
) -> Plan:
    """Plan a task file's demonstration on `objects` (default: its workspace).

    `grounding` "roles" binds the demonstration's roles (planner.role_plan), "paper" grounds its
    primitives by P(o|a) alone; None means roles where the demonstration gives steps, else paper."""
    from kb.api import KnowledgeBase
    from planner.domain import load_domain
    from planner.errors import PlanInputError
    from planner.role_plan import make_role_plan

    objs = list(objects) if objects is not None else task.workspace_objects
    demo = task.demonstration()
    chosen = grounding or ("roles" if demo is not None else "paper")
    if chosen == "paper":
        return plan_primitives(
            task.primitives,
            objs,
            domains,
            domain_file=domain_file,
            cache_dir=cache_dir,
            generalize=generalize,
            repair=repair,
        )
    if demo is None:
        raise PlanInputError(
            f"{task.path}: the demonstration gives only `primitives`: no roles to ground by",
            "add `steps:` to its demonstration (`steps: [idle, move, pick apple, move, place apple plate]`)"
            " or use --grounding paper",
            "L008",
        )
    domain = load_domain(domain_file or Path(domains) / "manipulation.pddl")
    kb = KnowledgeBase.load(Path(domains), None, cache_dir)
    return make_role_plan(demo, objs, kb, domain, generalize=generalize)


def demonstration_from_segments(segments: Sequence[Mapping[str, Any]]) -> Demonstration | None:
    """The demonstration a perceived video shows (`mimic perceive`'s `segments`), for role grounding;
    None while perception cannot tell an acting segment's objects (then the paper's grounding)."""
    from planner.domain import ACTING_PARAMS
    from planner.role_plan import Demonstration

    if not segments:  # no segments, no roles: not an empty demonstration
        return None
    steps: list[tuple[str, tuple[str, ...]]] = []
    for seg in segments:
        primitive = str(seg.get("primitive"))
        arity = len(ACTING_PARAMS.get(primitive, ()))
        args = tuple(str(seg[k]) for k in ("object", "target")[:arity] if seg.get(k) is not None)
        if len(args) != arity:
            return None
        steps.append((primitive, args))
    objects = tuple(dict.fromkeys(a for _, args in steps for a in args if a != "table"))
    return Demonstration(objects, tuple(steps))


def executable_steps(plan: Plan) -> list[GroundStep]:
    """The plan's steps that act on objects, as the robot's skill requests; a failed plan raises."""
    from mimic.tasks import GroundStep
    from planner.ground import PASSIVE

    # idle and move only carry the hand through free space: each acting skill plans its own approach.
    plan.require_valid()
    return [GroundStep(s.action, tuple(s.args)) for s in plan.steps if s.action not in PASSIVE]
