"""`python -m bench grounding`: role grounding beside the paper's P(o|a) grounding, on the seven
tasks and on variations of their workspaces (more or fewer items, an extra container, a
distractor), every plan checked by an independent validator (unified-planning's
SequentialPlanValidator on the exported PDDL).

A plan is *right* when the goal it brings about is one a person would accept for that workspace:
`VARIATIONS` writes those goals down by hand, from what the demonstration means ("every item into
the box, then the box to the person"), never from a planner's output.
"""

from __future__ import annotations

import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
DOMAINS = ROOT / "domains"
DOMAIN_FILE = DOMAINS / "manipulation.pddl"
H = "human-hand"


def _in(items: str, box: str) -> set[str]:
    return {f"(in {i} {box})" for i in items.split()}


@dataclass(frozen=True)
class Variation:
    name: str
    task: str
    objects: tuple[str, ...]
    accept: tuple[frozenset[str], ...]  # goals a person accepts (each with `(handempty)` added)


def _v(name: str, task: str, objects: str, *goals: set[str]) -> Variation:
    accept = tuple(frozenset(g | {"(handempty)"}) for g in goals)
    return Variation(name, task, tuple(objects.split()), accept)


C1_BASE = _in("apple toy-train corn", "plastic-box") | {f"(at-hand plastic-box {H})"}
VARIATIONS: tuple[Variation, ...] = (
    # complex-1: three items into the box, then the box to the person
    _v("complex-1", "complex-1", f"plastic-box apple toy-train corn {H}", C1_BASE),
    _v(
        "complex-1 +1 item",
        "complex-1",
        f"plastic-box apple toy-train corn pear {H}",
        C1_BASE | _in("pear", "plastic-box"),
    ),
    _v(
        "complex-1 +2 items",
        "complex-1",
        f"plastic-box apple toy-train corn pear lemon {H}",
        C1_BASE | _in("pear lemon", "plastic-box"),
    ),
    _v(
        "complex-1 2 items",
        "complex-1",
        f"plastic-box pear lemon {H}",
        _in("pear lemon", "plastic-box") | {f"(at-hand plastic-box {H})"},
    ),
    _v(
        "complex-1 1 item",
        "complex-1",
        f"plastic-box pear {H}",
        _in("pear", "plastic-box") | {f"(at-hand plastic-box {H})"},
    ),
    _v(
        "complex-1 extra box",
        "complex-1",
        f"plastic-box paper-box apple corn {H}",
        _in("apple corn", "paper-box") | {f"(at-hand paper-box {H})"},
    ),
    _v("complex-1 extra basket", "complex-1", f"plastic-box basket apple toy-train corn {H}", C1_BASE),
    _v(
        "complex-1 distractor bottle",
        "complex-1",
        f"plastic-box apple toy-train corn blue-bottle {H}",
        C1_BASE,
    ),
    _v("complex-1 distractor plate", "complex-1", f"plastic-box plate apple toy-train corn {H}", C1_BASE),
    # pick-place: the apple onto the plate
    _v("pick-place", "pick-place", "plastic-box banana", _in("banana", "plastic-box")),
    _v(
        "pick-place +1 item",
        "pick-place",
        "plastic-box banana orange",
        _in("banana", "plastic-box"),
        _in("orange", "plastic-box"),
    ),
    _v("pick-place extra tray", "pick-place", "plastic-box tray banana", _in("banana", "tray")),
    _v(
        "pick-place distractor bottle",
        "pick-place",
        "plastic-box banana blue-bottle",
        _in("banana", "plastic-box"),
    ),
    # deliver-object: the ginger to the person
    _v("deliver-object", "deliver-object", f"grape {H}", {f"(at-hand grape {H})"}),
    _v("deliver-object +carrot", "deliver-object", f"grape carrot {H}", {f"(at-hand carrot {H})"}),
    _v("deliver-object distractor box", "deliver-object", f"grape paper-box {H}", {f"(at-hand grape {H})"}),
    # pour-water: the black bottle into the paper box, put down
    _v("pour-water", "pour-water", "paper-box blue-bottle", {"(poured blue-bottle paper-box)"}),
    _v(
        "pour-water extra bowl",
        "pour-water",
        "paper-box bowl blue-bottle",
        {"(poured blue-bottle paper-box)"},
    ),
    _v(
        "pour-water distractor banana",
        "pour-water",
        "paper-box blue-bottle banana",
        {"(poured blue-bottle paper-box)"},
    ),
    _v(
        "pour-water two bottles",
        "pour-water",
        "paper-box blue-bottle black-bottle",
        {"(poured black-bottle paper-box)"},
    ),
    # complex-2: open the bottle, pour into the box, put it down, deliver the box
    _v(
        "complex-2",
        "complex-2",
        f"blue-bottle paper-box {H}",
        {"(opened blue-bottle)", "(poured blue-bottle paper-box)", f"(at-hand paper-box {H})"},
    ),
    _v(
        "complex-2 distractor apple",
        "complex-2",
        f"blue-bottle paper-box apple {H}",
        {"(opened blue-bottle)", "(poured blue-bottle paper-box)", f"(at-hand paper-box {H})"},
    ),
    _v(
        "complex-2 extra box",
        "complex-2",
        f"blue-bottle plastic-box paper-box {H}",
        {"(opened blue-bottle)", "(poured blue-bottle paper-box)", f"(at-hand paper-box {H})"},
    ),
    # open-bottle and push-away
    _v("open-bottle", "open-bottle", "paper-box blue-bottle", {"(opened blue-bottle)"}),
    _v(
        "open-bottle two bottles",
        "open-bottle",
        "paper-box blue-bottle black-bottle",
        {"(opened black-bottle)"},
    ),
    _v("push-away", "push-away", "grape croissant", {"(pushed croissant)"}),
    _v("push-away +carrot", "push-away", "grape croissant carrot", {"(pushed carrot)"}),
)
POOL = ("apple", "toy-train", "corn", "pear", "lemon")  # complex-1's grid: items taken in this order


def generated() -> tuple[Variation, ...]:
    """complex-1 over 0-5 items, with or without an extra basket, with or without a bottle as a
    distractor: the accepted goal is every item in the box and the box at the person (the task's
    meaning), whatever else stands on the table."""
    out = []
    for n in range(len(POOL) + 1):
        for extra in ("", "basket"):
            for distractor in ("", "blue-bottle"):
                items = " ".join(POOL[:n])
                objects = " ".join(w for w in ("plastic-box", extra, items, distractor, H) if w)
                goal = (_in(items, "plastic-box") if n else set()) | {f"(at-hand plastic-box {H})"}
                name = (
                    f"complex-1 grid {n} item(s)"
                    + (f" +{extra}" if extra else "")
                    + (f" +{distractor}" if distractor else "")
                )
                out.append(_v(name, "complex-1", objects, goal))
    return tuple(out)


ALL = VARIATIONS + generated()
GROUNDINGS = ("roles", "paper")


@dataclass(frozen=True)
class Row:
    variation: str
    grounding: str
    valid: bool  # the planner made a plan
    validated: bool  # the independent validator accepts it
    right: bool  # its goal is one `accept` lists
    steps: str
    ms: float


def plan_of(v: Variation, grounding: str) -> Any:
    """The plan `mimic plan --task TASK --objects ... --grounding G` makes."""
    from mimic.pipeline import plan_task
    from mimic.tasks import load_task

    task = load_task(v.task, DOMAINS)
    return plan_task(task, list(v.objects), DOMAINS, grounding=grounding, domain_file=DOMAIN_FILE)


def validated(plan: Any, domain_name: str) -> bool:
    """unified-planning's SequentialPlanValidator on the exported domain, problem and plan."""
    from unified_planning.engines import SequentialPlanValidator, ValidationResultStatus
    from unified_planning.io import PDDLReader
    from unified_planning.shortcuts import get_environment

    from planner.export import write_pddl

    get_environment().credits_stream = None
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        write_pddl(plan, folder, DOMAIN_FILE, domain_name)
        reader = PDDLReader()
        problem = reader.parse_problem(str(folder / "domain.pddl"), str(folder / "problem.pddl"))
        ours = reader.parse_plan(problem, str(folder / "plan.pddl"))
        if len(ours.actions) != len(plan.steps):
            return False
        return bool(SequentialPlanValidator().validate(problem, ours).status == ValidationResultStatus.VALID)


def report(variations: tuple[Variation, ...] = ALL, check: bool = True) -> list[Row]:
    """Both groundings on every variation; `check` runs the independent validator on each plan."""
    from planner.domain import load_domain

    domain = load_domain(DOMAIN_FILE)
    rows = []
    for v in variations:
        for grounding in GROUNDINGS:
            t = time.perf_counter()
            plan = plan_of(v, grounding)
            ms = (time.perf_counter() - t) * 1e3
            ok = plan.valid and (not check or validated(plan, domain.name))
            right = plan.valid and frozenset(plan.goal) in v.accept
            steps = " ".join(s.call for s in plan.steps) if plan.valid else "; ".join(plan.errors)
            rows.append(Row(v.name, grounding, plan.valid, ok, right and ok, steps, ms))
    return rows


def main(argv: list[str]) -> int:
    check = "--no-validate" not in argv
    rows = report(check=check)
    print(f"| variation | {' | '.join(GROUNDINGS)} |")
    print("| --- |" + " --- |" * len(GROUNDINGS))
    by = {(r.variation, r.grounding): r for r in rows}
    for v in ALL:
        cells = []
        for g in GROUNDINGS:
            r = by[(v.name, g)]
            cells.append(
                ("right" if r.right else "WRONG" if r.valid else "no plan")
                + ("" if r.validated else ", not validated")
            )
        print(f"| {v.name} | {' | '.join(cells)} |")
    for g in GROUNDINGS:
        mine = [r for r in rows if r.grounding == g]
        base = [r for r in mine if r.variation in {v.task for v in VARIATIONS}]
        print(
            f"{g}: right {sum(r.right for r in mine)}/{len(mine)} (seven tasks {sum(r.right for r in base)}/"
            f"{len(base)}), "
            + (
                f"validated {sum(r.validated for r in mine)}/{len(mine)}, "
                if check
                else "validator not run, "
            )
            + f"median {sorted(r.ms for r in mine)[len(mine) // 2]:.0f} ms a plan"
        )
    if "-v" in argv:
        for r in rows:
            print(f"{r.variation} [{r.grounding}]: {r.steps}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
