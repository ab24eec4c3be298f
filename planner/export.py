"""PDDL export: the problem (objects, init from the scene, goal from the demonstration) and the plan.

`apple#2` is written `apple_2` (PDDL names allow no `#`). The domain file is copied next to them,
so that any PDDL planner or validator can be run on the folder as it is.
"""

from __future__ import annotations

from pathlib import Path

from kb.errors import InputError
from kb.yamlio import atomic_write_files, read_text
from planner.plan import Plan
from planner.state import GroundAtom


def pddl_name(name: str) -> str:
    return name.replace("#", "_")


def _atom(atom: GroundAtom) -> str:
    return "(" + " ".join([atom[0], *map(pddl_name, atom[1:])]) + ")"


def problem_text(plan: Plan, domain_name: str = "manipulation", name: str = "mimic-task") -> str:
    by_type: dict[str, list[str]] = {}
    for inst in plan.scene.instances:
        by_type.setdefault(inst.type, []).append(pddl_name(inst.name))
    objects = "\n".join(f"    {' '.join(names)} - {t}" for t, names in sorted(by_type.items()))
    init = "\n".join(f"    {_atom(a)}" for a in sorted(plan.scene.init))
    goal = "\n".join(f"      {_atom(a)}" for a in plan.goal_atoms)
    return (
        f"; written by `mimic plan --pddl-out`: the workspace and the goal its demonstration implies\n"
        f"(define (problem {name})\n  (:domain {domain_name})\n"
        f"  (:objects\n{objects})\n  (:init\n{init})\n  (:goal (and\n{goal})))\n"
    )


def plan_text(plan: Plan) -> str:
    lines = [f"({' '.join([s.action, *map(pddl_name, s.args)])})" for s in plan.steps]
    return "\n".join(lines) + f"\n; cost = {len(lines)} (unit cost)\n"


def write_pddl(plan: Plan, out_dir: Path, domain_path: Path, domain_name: str = "manipulation") -> list[Path]:
    """Write domain.pddl, problem.pddl and plan.pddl into `out_dir` (created if needed), all or none."""
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(
            f"cannot create {out}: {exc.strerror}", "give a folder you can write", "L010"
        ) from None
    if not plan.valid:
        raise InputError(
            "no valid plan to export", "mend the demonstration first (see the errors above)", "L011"
        )
    files = {
        out / "domain.pddl": read_text(domain_path),
        out / "problem.pddl": problem_text(plan, domain_name),
        out / "plan.pddl": plan_text(plan),
    }
    atomic_write_files(files)  # all three or none: never a new problem beside an old plan
    return list(files)
