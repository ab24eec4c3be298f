"""The wiring from a task to the steps the robot runs: key primitives + objects + kb → a plan.

`mimic plan` and `mimic sim run` both come through `plan_primitives`, so what a dry run explains is
what the simulation executes. Heavy parts load lazily: the knowledge base from its cache, the
domain once per file version (planner.domain caches it).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from mimic.tasks import GroundStep
    from planner.plan import Plan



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


def executable_steps(plan: Plan) -> list[GroundStep]:
    """The plan's steps that act on objects, as the robot's skill requests; a failed plan raises."""
    from mimic.tasks import GroundStep
    from planner.ground import PASSIVE

    # idle and move only carry the hand through free space: each acting skill plans its own approach.
    plan.require_valid()
    return [GroundStep(s.action, tuple(s.args)) for s in plan.steps if s.action not in PASSIVE]
