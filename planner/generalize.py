"""Repeats: a demonstrated pattern `pick x → place x into C`, done once for every suitable item.

The paper's complex task 1 put three items into a box, then handed the box over; a workspace with
four items gets four, one with two gets two. A run is two or more consecutive pick/place pairs whose
places all go into the same container (not the table).

Where the run is comes from the demonstration grounded on its own objects when those are known
(a task file's `demonstration.objects`): the run is resized to the number of plain graspable
items the workspace holds, largest first, until the resized sequence grounds with the whole run
into one container. Without demonstration objects, a run found in the workspace grounding is
extended with the items still on the table that no later step uses, and a run of pick/place
primitives that cannot be grounded is shortened until it can.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from planner.ground import Grounded, Grounder, GroundingResult, GroundStatus, Key, Origin
from planner.state import apply, applicable

ITEM_TYPE = "graspable"  # what a repeated pattern moves: plain items, not containers or bottles


@dataclass(frozen=True)
class Run:
    """`count` pick/place pairs starting at position `start` of the key primitives."""

    start: int
    count: int


def pair_runs(key: Key) -> list[Run]:
    """Runs of two or more consecutive (pick, place) in the key primitives."""
    runs, k = [], 0
    while k < len(key):
        j = k
        while j + 1 < len(key) and key[j][1] == "pick" and key[j + 1][1] == "place":
            j += 2
        if (j - k) // 2 >= 2:
            runs.append(Run(k, (j - k) // 2))
        k = max(j, k + 1)
    return runs


def resize(key: Key, run: Run, m: int) -> Key:
    """The key with the run's pairs made `m`; pairs beyond the demonstrated ones are marked None."""
    pairs = key[run.start: run.start + 2 * run.count]
    new: Key = list(pairs[: 2 * m])
    new += [(None, a) for _ in range(m - run.count) for a in ("pick", "place")]
    return key[: run.start] + new + key[run.start + 2 * run.count:]


def run_container(steps: list[Grounded], start: int, count: int, grounder: Grounder) -> str | None:
    """The one container (not the table) every place of steps[start:start+2*count] goes into."""
    if len(steps) < start + 2 * count:
        return None
    pairs = [(steps[start + 2 * i], steps[start + 2 * i + 1]) for i in range(count)]
    if not all(a.action == "pick" and b.action == "place" for a, b in pairs):
        return None
    dests = {b.args[1] for _, b in pairs}
    if len(dests) != 1:
        return None
    dest = dests.pop()
    return None if grounder.scene.get(dest).is_surface else dest


def demonstrated_runs(demo: GroundingResult, key: Key, grounder: Grounder) -> list[Run]:
    """Runs of the key whose demonstration grounding put every pair into one container."""
    if demo.status is not GroundStatus.OK or len(demo.steps) != len(key):
        return []
    runs, k = [], 0
    while k < len(demo.steps):
        count = 0
        while run_container(demo.steps, k, count + 1, grounder) is not None:
            count += 1
        if count >= 2:
            runs.append(Run(k, count))
        k += max(2 * count, 1)
    return runs


def plain_items(grounder: Grounder) -> int:
    return sum(1 for i in grounder.scene.instances if i.type == ITEM_TYPE)


def fit_run(key: Key, run: Run, sizes: list[int], ground: Callable[[Key], GroundingResult],
            grounder: Grounder, same_container: bool = True) -> tuple[Key, GroundingResult, str] | None:
    """The first size in `sizes` whose resized key grounds (with the whole run into one container
    when `same_container`)."""
    for m in sizes:
        if m < 1:
            continue
        resized = resize(key, run, m)
        result = ground(resized)
        if result.status is GroundStatus.OK:
            dest = run_container(result.steps, run.start, m, grounder)
            if not same_container:
                note = (f"the demonstration repeated pick → place {run.count} times; the workspace has things "
                        f"for only {m}, so the plan does it {m} times")
                return resized, result, note
            if dest is not None:
                if m == run.count:
                    return resized, result, ""
                note = (f"the demonstration put {run.count} item(s) one by one into a container; the workspace "
                        f"holds {m} such item(s), so the plan puts {m} into {dest}")
                return resized, result, note
    return None


def extend(steps: list[Grounded], grounder: Grounder) -> tuple[list[Grounded], list[str]]:
    """Each same-container run in the grounding repeated for the items left on the table."""
    notes: list[str] = []
    k = 0
    while k < len(steps):
        count = 0
        while run_container(steps, k, count + 1, grounder) is not None:
            count += 1
        if count >= 2:
            steps, added = _extend(steps, k, count, grounder, notes)
            k += 2 * (count + added)
        else:
            k += 1
    return steps, notes


def _extend(steps: list[Grounded], start: int, count: int, grounder: Grounder,
            notes: list[str]) -> tuple[list[Grounded], int]:
    end = start + 2 * count
    container = steps[start + 1].args[1]
    items = [steps[start + 2 * i].args[0] for i in range(count)]
    state = grounder.scene.init
    for s in steps[:end]:
        state = apply(grounder.domain.schemas[s.action], s.args, state)[0]
    later = {arg for s in steps[end:] for arg in s.args}
    pick, place = grounder.domain.schemas["pick"], grounder.domain.schemas["place"]
    pool = [i.name for i in grounder.scene.instances
            if i.type == ITEM_TYPE and i.name not in later and i.name not in items]
    pool.sort(key=lambda name: (grounder.score("pick", (name,))[0], name))
    extra: list[Grounded] = []
    for name in pool:
        if not applicable(pick, (name,), state):
            continue
        mid = apply(pick, (name,), state)[0]
        if not applicable(place, (name, container), mid):
            continue
        state = apply(place, (name, container), mid)[0]
        note = (f"repeated: the demonstration put {count} items into {container} one by one "
                f"({', '.join(items)}); {name} is one more such item in the workspace")
        for action, args in (("pick", (name,)), ("place", (name, container))):
            cost, ev = grounder.score(action, args)
            extra.append(Grounded(action, args, None, Origin.REPEATED, cost, ev, (), (), note))
    if extra:
        names = [s.args[0] for s in extra[::2]]
        notes.append(f"repeated pick → place into {container} for {', '.join(names)} (the demonstration did it "
                     f"{count} time(s); the workspace holds {count + len(names)} such items)")
    return steps[:end] + extra + steps[end:], len(extra) // 2
