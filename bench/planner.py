"""Planner benchmark: grounding + validation of the seven paper tasks and of a 40-step sequence over
30 objects, side by side with Fast Downward (unified-planning) solving the same exported problem.

    .venv/bin/python -m bench planner [--repeat=N] [--no-baseline]

Targets (issue 3): under 5 ms per task, under 100 ms for the long sequence. "Grounding +
validation" is `make_plan` with the domain and the knowledge base loaded: the search over the whole
sequence, the repeats, and the step-by-step simulation that checks every precondition. The
baseline is the wall time of `OneshotPlanner(name="fast-downward").solve` on the problem
`--pddl-out` writes (it spawns the translator and the search, as a user of it would).
"""

from __future__ import annotations

import math
import os
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from planner.plan import Plan

ROOT = Path(__file__).resolve().parents[1]
DOMAINS = ROOT / "domains"

# 30 workspace objects (the table comes on top): bottles, containers, a hand and plain items.
LONG_OBJECTS = [
    "black-bottle",
    "blue-bottle",
    "blue-bottle",
    "plastic-box",
    "paper-box",
    "bowl",
    "plate",
    "cup",
    "basket",
    "tray",
    "human-hand",
] + [
    "apple",
    "banana",
    "carrot",
    "grape",
    "croissant",
    "ginger",
    "carambola",
    "cake",
    "toy-train",
    "corn",
    "pear",
    "mango",
    "orange",
    "lemon",
    "tomato",
    "potato",
    "cucumber",
    "bread",
    "sponge",
]
# 40 key primitives: three open-and-pour segments, twelve pick → place, four pushes.
LONG_PRIMITIVES = ["rotate", "pick", "tilt", "place"] * 3 + ["pick", "place"] * 12 + ["push"] * 4


def _cases() -> list[tuple[str, list[str], list[str], bool]]:
    from mimic.tasks import list_tasks, load_task

    out = []
    for name in list_tasks(DOMAINS):
        task = load_task(name, DOMAINS)
        out.append((name, task.primitives, task.workspace_objects, True))
    out.append(("long-40x30", LONG_PRIMITIVES, LONG_OBJECTS, False))  # grounding + validation
    out.append(("long+repeats", LONG_PRIMITIVES, LONG_OBJECTS, True))  # plus growing the repeated run
    return out


class _TimedKB:
    """The knowledge base with the time spent in `rank` counted, to split planner from kb time."""

    def __init__(self, kb) -> None:  # type: ignore[no-untyped-def]
        self.kb, self.catalog, self.seconds = kb, kb.catalog, 0.0

    def rank(self, action, objects, given=None):  # type: ignore[no-untyped-def]
        t0 = time.perf_counter()
        try:
            return self.kb.rank(action, objects, given=given)
        finally:
            self.seconds += time.perf_counter() - t0


def _time(fn: Callable[[], Plan], repeat: int) -> tuple[float, Plan]:
    result = fn()  # warm: rankings and the domain are cached per process, as in a session
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1000, result


def _fast_downward(plan: Plan, domain_name: str) -> tuple[float, int | str]:
    try:
        import unified_planning.shortcuts as up
        from unified_planning.io import PDDLReader
    except ImportError:
        return float("nan"), "n/a"
    from planner.export import write_pddl

    up.get_environment().credits_stream = None
    with tempfile.TemporaryDirectory() as tmp:
        write_pddl(plan, Path(tmp), DOMAINS / "manipulation.pddl", domain_name)
        problem = PDDLReader().parse_problem(f"{tmp}/domain.pddl", f"{tmp}/problem.pddl")
        with up.OneshotPlanner(name="fast-downward") as fd:
            t0 = time.perf_counter()
            result = fd.solve(problem)
            ms = (time.perf_counter() - t0) * 1000
    return ms, len(result.plan.actions) if result.plan is not None else str(result.status.name)


def main(argv: list[str]) -> int:
    from kb.api import KnowledgeBase
    from planner.domain import load_domain
    from planner.plan import make_plan

    repeat = next((int(a.split("=", 1)[1]) for a in argv if a.startswith("--repeat=")), 20)
    baseline = "--no-baseline" not in argv
    cache = Path(os.environ.get("MIMIC_CACHE_DIR", tempfile.gettempdir() + "/mimic-bench-cache"))
    kb = _TimedKB(KnowledgeBase.load(DOMAINS, None, cache))
    domain = load_domain(DOMAINS / "manipulation.pddl")
    cols = f"{'case':<16}{'steps':>6}{'objs':>6}{'plan ms':>10}{'target':>8}"
    header = cols + f"{'ok':>5}{'kb ms':>8}{'FD ms':>10}{'FD steps':>10}"
    print(header)
    print("-" * len(header))
    status = 0
    for name, prims, objs, generalize in _cases():
        kb.seconds = 0.0

        def run(p: list[str] = prims, o: list[str] = objs, g: bool = generalize) -> Plan:
            return make_plan(p, o, kb, domain, generalize=g)

        ms, plan = _time(run, repeat)
        kb_ms = kb.seconds * 1000 / (repeat + 1)
        target = float("nan") if name == "long+repeats" else 100.0 if name.startswith("long") else 5.0
        ok = plan.valid and (ms < target or math.isnan(target))
        status = status if ok else 1
        fd_ms, fd_steps = (
            _fast_downward(plan, domain.name) if baseline and plan.valid else (float("nan"), "-")
        )
        row = f"{name:<16}{len(plan.steps):>6}{len(plan.scene.instances):>6}{ms:>10.2f}{target:>8.0f}"
        print(row + f"{'yes' if ok else 'NO':>5}{kb_ms:>8.2f}{fd_ms:>10.1f}{fd_steps!s:>10}")
    print(f"\nmedian of {repeat} warm runs (knowledge base and domain loaded; rankings computed per call;")
    print("  kb ms: the part of it spent in kb.rank, averaged).")
    print(
        "long-40x30: 40 key primitives (3x rotate-pick-tilt-place, 12x pick-place, 4x push) over 30 objects,"
    )
    print(
        "  --no-generalize; long+repeats: the same, the repeated run grown (several groundings, no target)."
    )
    print("FD: Fast Downward via unified-planning, one solve of the exported problem (translator + search).")
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
