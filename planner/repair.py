"""Local repair: for a long sequence, or when the exact repair search (planner.ground) runs out.

Up to MAX_EDITS rounds: at the primitive that fails, try dropping it or inserting a pick or a place
before it (the grounding chooses the objects); keep the edit after which the grounding succeeds,
else gets furthest, else costs least. Greedy: few edits, not proven fewest.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Protocol

from planner.domain import Domain
from planner.edits import DROP_COST, INSERTABLE, INSERTED, MAX_EDITS
from planner.results import (
    Grounded,
    GroundingResult,
    GroundStatus,
    Key,
    Origin,
    Repair,
    RepairKind,
    cannot_happen,
)
from planner.scene import Scene
from planner.state import apply, check


class StrictGrounder(Protocol):
    """What the local repair needs of a grounder (planner.ground.Grounder is one): its domain and
    scene, and a grounding without edits."""

    domain: Domain
    scene: Scene

    def strict(self, key: Key) -> GroundingResult: ...


def local_repair(grounder: StrictGrounder, key: Key) -> GroundingResult:
    """The key with up to MAX_EDITS edits, grounded; FAILED when no edit makes it valid."""
    current = list(key)
    result = grounder.strict(current)
    reasons: dict[int, str] = {}  # primitive index dropped -> why
    for _ in range(MAX_EDITS):
        if result.status is GroundStatus.OK or result.failure is None or result.failure.position < 0:
            break
        pos, failure = result.failure.position, result.failure
        scored = []
        for kind, action in [("drop", current[pos][1])] + [("insert", a) for a in INSERTABLE]:
            if kind == "drop":
                edited = current[:pos] + current[pos + 1 :]
            else:
                edited = [*current[:pos], (INSERTED, action), *current[pos:]]
            if not any(k[0] != INSERTED for k in edited):
                continue
            grounded = grounder.strict(edited)
            ok = grounded.status is GroundStatus.OK
            reach = len(edited) if ok else (grounded.failure.position if grounded.failure else 0)
            progress = sum(1 for k in edited[:reach] if k[0] != INSERTED)
            cost = sum(g.cost for g in grounded.steps) + (DROP_COST if kind == "drop" else 0.0)
            scored.append(((not ok, -progress, cost, kind), edited, grounded, kind))
        if not scored:
            break
        _, edited, grounded, kind = min(scored, key=lambda t: t[0])
        if kind == "drop" and current[pos][0] not in (None, INSERTED):
            reasons[current[pos][0]] = cannot_happen(failure.action, failure.detail)  # type: ignore[index]
        current, result = edited, grounded
    if result.status is not GroundStatus.OK:
        return GroundingResult(GroundStatus.FAILED, [], expansions=result.expansions, search=result.search)
    return _label_repairs(grounder, key, current, result, reasons)


def _label_repairs(
    grounder: StrictGrounder, key: Key, current: Key, result: GroundingResult, reasons: dict[int, str]
) -> GroundingResult:
    """The repaired grounding with its inserted steps marked, and a Repair for every edit."""
    steps: list[Grounded] = []
    repairs: list[Repair] = []
    state = grounder.scene.init
    for n, g in enumerate(result.steps):
        if current[n][0] == INSERTED:
            why = "the demonstration needs it"
            if n + 1 < len(result.steps):
                nxt = result.steps[n + 1]
                failed = check(grounder.domain.schemas[nxt.action], nxt.args, state).failed
                if failed:
                    why = f"{nxt.action}({', '.join(nxt.args)}) needs {' and '.join(failed)}"
            before = next((k[0] for k in current[n + 1 :] if k[0] not in (None, INSERTED)), None)
            repairs.append(Repair(RepairKind.INSERT, before, g.action, g.args, why))
            g = replace(g, origin=Origin.INSERTED, primitive_index=None, note=repairs[-1].text())
        steps.append(g)
        state = apply(grounder.domain.schemas[g.action], g.args, state)[0]
    kept = {k[0] for k in current}
    for index, action in key:
        if index is not None and index not in kept:
            why = reasons.get(index, "without it the rest is valid")
            repairs.append(Repair(RepairKind.DROP, index, action, (), why))
    return GroundingResult(GroundStatus.REPAIRED, steps, repairs, None, result.expansions, result.search)
