"""Role grounding: the demonstration's steps bound to the workspace by the roles its objects played.

    plan = make_role_plan(Demonstration(objects, steps), workspace, kb)

The paper grounds each primitive by P(o|a) alone (planner.plan.make_plan), which loses the
demonstration's structure once the workspace differs: two items and a box after complex-1's
demonstration were both handed to the person. Here each role (planner.roles) is bound to one
workspace object, of a type that can play it, preferring the same class, then the same category,
and within that the likeliest by P(o|a) (the joint probability of the steps it takes part in); a
repeated role (the items) is bound to every remaining workspace object of the items' type, ranked
by P(o|a), and its block of steps is done once for each. The first binding whose steps all run
from the initial state is the plan; every step's `why` names the roles it was bound by.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, replace
from typing import Any

from planner.domain import DEFAULT_DOMAIN, Domain, load_domain
from planner.errors import PlanInputError
from planner.ground import Grounder
from planner.plan import Plan, PlanStatus, check_primitives, finish
from planner.ranking import Scorer
from planner.results import Grounded, Origin
from planner.roles import DemoStep, Kind, Role, acting, derive_roles
from planner.scene import Instance, Scene, build_scene
from planner.state import State, apply, check

# Grounding strategies by name (`mimic plan --grounding`): the demonstration's roles, or the paper's
# P(o|a) alone over the key primitives.
GROUNDINGS = ("roles", "paper")
MAX_BINDINGS = 5_000  # assignments of the single roles enumerated; past it, each role's 3 best only
MAX_TRIED = 200  # bindings whose steps are simulated before giving up
NO_MATCH = 99  # the tier of a workspace object that shares no category with the demonstration's


@dataclass(frozen=True)
class Demonstration:
    """What a demonstration showed: its objects and its steps (`("pick", ("apple",))`, `("idle", ())`)."""

    objects: tuple[str, ...]
    steps: tuple[DemoStep, ...]

    @property
    def primitives(self) -> list[str]:
        return [action for action, _ in self.steps]


@dataclass(frozen=True)
class _Bound:
    """One single role's workspace object, and how well it matches the demonstration's."""

    role: Role
    name: str
    tier: int
    category: str | None


class _Binder:
    """Candidates per role in one workspace, and the cost of steps under a binding."""

    def __init__(self, domain: Domain, scene: Scene, shown: Scene, grounder: Grounder, catalog: Any) -> None:
        self.domain, self.scene, self.shown, self.grounder, self.catalog = (
            domain,
            scene,
            shown,
            grounder,
            catalog,
        )

    def fits(self, role: Role, inst: Instance) -> bool:
        """Whether `inst` can play every use of the role (the domain's parameter types)."""
        demo = self.shown.get(role.members[0])
        if demo.is_surface or inst.is_surface:
            return demo.is_surface and inst.is_surface
        if demo.is_hand != inst.is_hand:
            return False
        if "container" in role.words and not inst.container:
            return False
        return all(
            self.domain.is_subtype(inst.type, self.domain.schemas[a].params[p][1]) for a, p in role.uses
        )

    def match(self, role: Role, inst: Instance) -> tuple[int, str | None]:
        """(tier, shared category): 0 the demonstration's class; 1 + how far the nearest category
        both share is from each (plate ~ tray: 1, plate ~ plastic-box: 2, via "container");
        NO_MATCH when they share none."""
        demo = self.shown.get(role.members[0])
        if demo.cls == inst.cls:
            return 0, None
        mine, theirs = self.catalog.ancestors(demo.cls), self.catalog.ancestors(inst.cls)
        shared = sorted((mine.index(c) + theirs.index(c), c) for c in mine if c in theirs)
        return (1 + shared[0][0], shared[0][1]) if shared else (NO_MATCH, None)

    def candidates(self, role: Role) -> list[_Bound]:
        found = []
        for inst in self.scene.instances:
            if self.fits(role, inst):
                tier, category = self.match(role, inst)
                found.append(_Bound(role, inst.name, tier, category))
        return found

    def cost(self, steps: Sequence[DemoStep]) -> float:
        return sum(self.grounder.score(a, args)[0] for a, args in steps)

    def bindings(self, singles: list[Role], acts: list[DemoStep]) -> Iterator[dict[str, _Bound]]:
        """Distinct-object bindings of the single roles, best first: fewest tiers, then likeliest."""
        options = [self.candidates(r) for r in singles]
        empty = next((r for r, o in zip(singles, options, strict=True) if not o), None)
        if empty is not None:
            raise _NoRole(empty)
        size = 1
        for o in options:
            size *= len(o)
        if size > MAX_BINDINGS:  # many roles over a crowded table: each role's 3 best only
            options = [sorted(o, key=lambda b: (b.tier, self._alone(b), b.name))[:3] for o in options]
        members = {r.members[0] for r in singles}
        own = [s for s in acts if all(a in members for a in s[1])]
        scored = []
        for combo in itertools.product(*options):
            names = [b.name for b in combo if not self.scene.get(b.name).is_surface]
            if len(set(names)) != len(names):
                continue
            binding = {b.role.members[0]: b for b in combo}
            steps = [(a, tuple(binding[x].name for x in args)) for a, args in own]
            scored.append(((sum(b.tier for b in combo), self.cost(steps), [b.name for b in combo]), binding))
        scored.sort(key=lambda t: t[0])
        for _, binding in scored:
            yield binding

    def _alone(self, bound: _Bound) -> float:
        """The cost of a role's own uses at P(o|a) without partners (a coarse order for pruning)."""
        return sum(self.grounder.scorer.cost(a, bound.name) for a, p in bound.role.uses if p == 0)

    def items(self, role: Role, taken: set[str], template: list[DemoStep]) -> list[str]:
        """Every free workspace object of the demonstration items' type, likeliest first."""
        kind = self.shown.get(role.members[0]).type
        free = [
            i
            for i in self.scene.instances
            if i.name not in taken and i.type == kind and self.fits(role, i) and not i.is_hand
        ]
        ranked = [(self.cost([_swap(s, "?", i.name) for s in template]), i.name) for i in free]
        return [name for _, name in sorted(ranked)]


class _NoRole(Exception):
    def __init__(self, role: Role) -> None:
        self.role = role


def make_role_plan(
    demo: Demonstration,
    objects: Sequence[str],
    kb: Any,
    domain: Domain | None = None,
    generalize: bool = True,
) -> Plan:
    """The demonstration's steps bound to `objects` by role (see the module's docstring).

    `generalize=False` keeps the demonstrated number of repeats of a repeated role."""
    prims = check_primitives(demo.primitives)
    domain = domain or load_domain(DEFAULT_DOMAIN)
    scene = build_scene(objects, kb.catalog)
    shown = build_scene(demo.objects, kb.catalog)
    unknown = sorted({a for _, args in demo.steps for a in args} - set(shown.names))
    if unknown:
        raise PlanInputError(
            f"the demonstration's steps name {', '.join(unknown)}, which its objects do not list",
            "add them to the demonstration's `objects:`",
            "L007",
        )
    kinds = {i.name: Kind(i.is_hand, i.is_surface) for i in shown.instances}
    roles = derive_roles(demo.steps, kinds)
    grounder = Grounder(domain, scene, Scorer(kb, scene))
    binder = _Binder(domain, scene, shown, grounder, kb.catalog)
    acts = acting(demo.steps)
    repeated = next((r for r in roles if r.repeated), None)
    singles = [r for r in roles if r is not repeated]
    plan = Plan(PlanStatus.FAILED, prims, scene, grounding="roles")
    first_failure = ""
    try:
        for tried, binding in enumerate(binder.bindings(singles, [s for _, s in acts])):
            if tried >= MAX_TRIED:
                break
            steps, notes, items = _expand(acts, binding, repeated, binder, generalize)
            if not steps:
                assert repeated is not None  # only a repeated role can bind to nothing
                plan.errors.append(f"the workspace has nothing that can be {repeated.describe()}")
                return plan
            failure = _runs(steps, scene.init, domain)
            if failure is None:
                plan.generalized = notes
                plan.roles = _role_lines(binding, repeated, items)
                return finish(plan, steps, domain, PlanStatus.VALID)
            first_failure = first_failure or failure
    except _NoRole as missing:
        role = missing.role
        plan.errors.append(
            f"the workspace has nothing that can be {role.describe()}: "
            f"no {shown.get(role.members[0]).type} of the kind the role needs"
        )
        return plan
    plan.errors.append(
        "no binding of the demonstration's roles to the workspace runs: " + (first_failure or "none tried")
    )
    return plan


def _expand(
    acts: list[tuple[int, DemoStep]],
    binding: dict[str, _Bound],
    repeated: Role | None,
    binder: _Binder,
    generalize: bool,
) -> tuple[list[Grounded], list[str], list[str]]:
    """The demonstration's acting steps with the binding substituted, the repeated block once per
    workspace item; a note when the number of repeats changed; the items."""
    names = {d: b.name for d, b in binding.items()}
    why = {b.name: _bound_text(b) for b in binding.values()}
    if repeated is None or repeated.block is None:
        return [_grounded(k, s, names, why, binder) for k, s in acts], [], []
    start, end = repeated.block
    members = repeated.members
    width = (end - start) // len(members)
    template = [_swap(s, members[0], "?") for _, s in acts[start : start + width]]
    template = [(a, tuple(names.get(x, x) for x in args)) for a, args in template]
    items = binder.items(repeated, set(names.values()), template)
    if not generalize:
        items = items[: len(members)]
    for n, item in enumerate(items, start=1):
        why[item] = (
            f"{item}: {repeated.describe()}, item {n} of {len(items)} of that kind "
            f"({binder.scene.get(item).type}) in the workspace, by P(o|a)"
        )
    out = [_grounded(k, s, names, why, binder) for k, s in acts[:start]]
    for j, item in enumerate(items):
        for t in range(width):
            index, step = acts[start + j * width + t] if j < len(members) else (None, template[t])
            swapped = _swap(step, members[j] if j < len(members) else "?", item)
            origin = Origin.DEMONSTRATED if j < len(members) else Origin.REPEATED
            out.append(_grounded(index, swapped, names, why, binder, origin))
    out += [_grounded(k, s, names, why, binder) for k, s in acts[end:]]
    notes = []
    if len(items) != len(members):
        notes.append(
            f"the demonstration did the same with {len(members)} item(s) ({', '.join(members)}); the "
            f"workspace holds {len(items)} of that kind ({', '.join(items) or 'none'}), so the plan does "
            f"it {len(items)} time(s)"
        )
        out = [replace(g, note=notes[0]) if g.origin is Origin.REPEATED else g for g in out]
    return out, notes, items


def _grounded(
    index: int | None,
    step: DemoStep,
    names: dict[str, str],
    why: dict[str, str],
    binder: _Binder,
    origin: Origin = Origin.DEMONSTRATED,
) -> Grounded:
    action, shown_args = step
    args = tuple(names.get(a, a) for a in shown_args)
    cost, evidence = binder.grounder.score(action, args)
    role = "roles: " + "; ".join(why.get(a, a) for a in args)
    return Grounded(action, args, index, origin, cost, evidence, role=role)


def _tier_text(b: _Bound) -> str:
    if b.tier == 0:
        return "the same class"
    if b.category is not None:
        return f"the same category ({b.category}) as {b.role.members[0]}"
    return f"no category of {b.role.members[0]}, but a type that can play the role"


def _bound_text(b: _Bound) -> str:
    return f"{b.name}: {b.role.describe()}, {_tier_text(b)}"


def _role_lines(binding: dict[str, _Bound], repeated: Role | None, items: list[str]) -> list[str]:
    """One line per role: `container + delivered: paper-box -> plastic-box (same category)`."""
    lines = [f"{b.role.name}: {d} -> {b.name} ({_tier_text(b)})" for d, b in binding.items()]
    if repeated is not None:
        lines.append(f"{repeated.name}: {', '.join(repeated.members)} -> {', '.join(items) or 'none'}")
    return lines


def _swap(step: DemoStep, old: str, new: str) -> DemoStep:
    return step[0], tuple(new if a == old else a for a in step[1])


def _runs(steps: list[Grounded], init: State, domain: Domain) -> str | None:
    """None when every step's preconditions hold in turn from `init`, else the first that fails."""
    state = init
    for g in steps:
        schema = domain.schemas[g.action]
        pre = check(schema, g.args, state)
        if not pre.ok:
            return f"{g.action}({', '.join(g.args)}) fails {' and '.join(pre.failed)}"
        state = apply(schema, g.args, state)[0]
    return None
