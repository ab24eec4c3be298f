"""Repeats: a demonstrated pattern `pick x → place x into C`, done once for every suitable item.

The paper's complex task 1 put three items into a box, then handed the box over; a workspace with
four items gets four, one with two gets two. A run is two or more consecutive pick/place pairs whose
places all go into the same container (not the table).

The run is found in the workspace grounding; `grow_run` repeats it for the plain graspable items
it left out; `fit_run` shortens a run of pick/place primitives that cannot be grounded at all
(more repetitions than the workspace has things for) until it can.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from planner.ground import Grounder
from planner.results import Fixed, Grounded, GroundingResult, GroundStatus, Key

KeyItem = tuple[int | None, str]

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


def resize(key: Key, run: Run, m: int, at: int | None = None) -> Key:
    """The key with the run's pairs made `m`: the last ones dropped, or pairs marked None (repeated)
    inserted at key position `at` (default: the end of the run)."""
    end = run.start + 2 * run.count
    if m <= run.count:
        return key[: run.start + 2 * m] + key[end:]
    at = end if at is None else at
    extra: Key = [(None, a) for _ in range(m - run.count) for a in ("pick", "place")]
    return key[:at] + extra + key[at:]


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


def same_container_runs(steps: list[Grounded], grounder: Grounder) -> list[tuple[int, int, str]]:
    """(start, count, container) of each run of two or more pick/place pairs into one container."""
    runs, k = [], 0
    while k < len(steps):
        count = 0
        while run_container(steps, k, count + 1, grounder) is not None:
            count += 1
        if count >= 2:
            runs.append((k, count, steps[k + 1].args[1]))
        k += max(2 * count, 1)
    return runs


def grow_run(
    key: Key, result: GroundingResult, ground: Callable[[Key, Fixed], GroundingResult], grounder: Grounder
) -> tuple[Key, GroundingResult, str] | None:
    """The demonstrated run grown by the plain items the grounding left out of its container.

    A run of pick/place primitives grounds to some pairs that put a plain item into the container C
    and some that do something else (hand C over, put a pear into the person's hand). The grown run
    puts every plain item into C, each place pinned to C, then does the other pairs as before. The
    most items that fit win; a workspace with four items after a demonstration of three gets four.
    """
    if len(result.steps) != len(key):
        return None
    for start, _, container in same_container_runs(result.steps, grounder):
        run = next((r for r in pair_runs(key) if r.start <= start < r.start + 2 * r.count), None)
        if run is None:
            continue
        pairs = [
            (key[run.start + 2 * j], key[run.start + 2 * j + 1], result.steps[run.start + 2 * j + 1])
            for j in range(run.count)
        ]
        into = [
            (a, b)
            for a, b, place in pairs
            if place.args[1] == container and grounder.scene.get(place.args[0]).type == ITEM_TYPE
        ]
        rest = [
            (a, b)
            for a, b, place in pairs
            if not (place.args[1] == container and grounder.scene.get(place.args[0]).type == ITEM_TYPE)
        ]
        inside = {place.args[0] for _, _, place in pairs if place.args[1] == container}
        left = [
            i
            for i in grounder.scene.instances
            if i.type == ITEM_TYPE and i.name not in inside and i.name != container
        ]

        # The most extra items that fit: all of them usually; else a binary search (fewer fit more easily).
        found: tuple[int, Key, GroundingResult] | None = None
        lo, hi, first = 1, len(left), True
        while lo <= hi:
            mid, first = (hi if first else (lo + hi + 1) // 2), False
            resized, pins = _grown_key(key, run, into, rest, container, mid)
            grown = ground(resized, pins)
            if grown.status is GroundStatus.OK:
                found, lo = (mid, resized, grown), mid + 1
            else:
                hi = mid - 1
        if found is not None:
            extra, resized, grown = found
            note = (
                f"the demonstration put {len(into)} item(s) one by one into {container}; the workspace "
                f"holds {len(into) + extra}, so the pattern is repeated for each ({extra} more pick → place)"
            )
            return resized, grown, note
    return None


def _grown_key(
    key: Key,
    run: Run,
    into: list[tuple[KeyItem, KeyItem]],
    rest: list[tuple[KeyItem, KeyItem]],
    container: str,
    extra: int,
) -> tuple[Key, Fixed]:
    """The run rebuilt: as many pairs as went into `container`, `extra` more, then the others; the
    places of the first two groups pinned to `container`. The demonstrated pairs keep their order
    (and their primitive numbers); the extra ones are marked None (repeated)."""
    demonstrated = key[run.start : run.start + 2 * run.count]
    body: Key = demonstrated[: 2 * len(into)]
    body += [(None, a) for _ in range(extra) for a in ("pick", "place")]
    body += demonstrated[2 * len(into) :]
    assert len(demonstrated) == 2 * (len(into) + len(rest))
    resized = key[: run.start] + body + key[run.start + 2 * run.count :]
    pins: Fixed = {run.start + 2 * i + 1: {1: container} for i in range(len(into) + extra)}
    return resized, pins


def fit_run(
    key: Key,
    run: Run,
    sizes: list[int],
    ground: Callable[[Key], GroundingResult],
    grounder: Grounder,
    same_container: bool = True,
) -> tuple[Key, GroundingResult, str] | None:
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
                note = (
                    f"the demonstration repeated pick → place {run.count} times; the workspace has things "
                    f"for only {m}, so the plan does it {m} times"
                )
                return resized, result, note
            if dest is not None:
                if m == run.count:
                    return resized, result, ""
                note = (
                    f"the demonstration put {run.count} item(s) one by one into a container; the workspace "
                    f"holds {m} such item(s), so the plan puts {m} into {dest}"
                )
                return resized, result, note
    return None
