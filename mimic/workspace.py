"""A random workspace for a demonstration: objects that can play its roles, none of those it showed.

Each demonstrated object gets a stand-in of its kind drawn from the catalog: an item to carry for an
item, a box for a box, a bottle for a bottle; the person's hand stays the person's hand. Where the
video does not tell which object a step acted on, the steps' shapes say what is needed: a pick
and its place need an item and a box, a push an item, a rotate or a tilt a bottle (and a box to
pour into). Items must fit the gripper and lie flat in the box they go to.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from kb.catalog import Catalog, ObjectClass, load_catalog
from kb.errors import InputError
from mimic.config import BUNDLED_DOMAINS

GRIP_LIMIT = 0.085  # m: an item's short side the RG2 closes on with room to spare
MIN_HEIGHT = 0.025  # m: flatter things (a spoon) are hard to see and to pick from a table


def _kind(c: ObjectClass) -> str:
    if c.shape == "zone":
        return "person" if c.name == "human-hand" else "surface"
    if c.pourable:
        return "bottle"
    if c.container and c.shape == "open-box" and c.graspable:
        return "box"
    if c.container:
        return "container"
    return "item" if c.graspable else "fixed"


def _fits(item: ObjectClass, box: ObjectClass) -> bool:
    return item.size[0] < box.size[0] - 0.03 and item.size[1] < box.size[1] - 0.02


def _item_ok(c: ObjectClass) -> bool:
    return min(c.size[0], c.size[1]) <= GRIP_LIMIT and c.size[2] >= MIN_HEIGHT


def needed_kinds(demo_doc: Mapping[str, Any], catalog: Catalog) -> list[tuple[str, str | None]]:
    """(kind, demonstrated class or None) for every object the demonstration's steps need."""
    segments = demo_doc.get("segments", [])
    named = [
        n
        for seg in segments
        for n in (seg.get("object"), seg.get("target"))
        if isinstance(n, str) and n != "table" and n in catalog.classes
    ]
    if named:
        return [(_kind(catalog.classes[n]), n) for n in dict.fromkeys(named)]
    has = set(demo_doc.get("key_primitives", []))
    kinds: list[tuple[str, str | None]] = []
    if has & {"tilt", "rotate"}:
        kinds.append(("bottle", None))
    if "tilt" in has or ({"pick", "place"} <= has and not kinds):
        kinds.append(("box", None))
    if "push" in has or ("pick" in has and not has & {"tilt", "rotate"}):
        kinds.append(("item", None))
    return kinds


def random_workspace(
    demo_doc: Mapping[str, Any], seed: int, domains: Path = BUNDLED_DOMAINS, exclude: Sequence[str] = ()
) -> list[str]:
    """Catalog classes for the demonstration's roles, drawn from `seed`, none that it showed."""
    catalog = load_catalog(Path(domains) / "objects.yaml")
    kinds = needed_kinds(demo_doc, catalog)
    if not kinds:
        raise InputError(
            "the demonstration acts on nothing: no workspace to draw for it",
            "give --task NAME, --scene FILE or --objects a,b",
            "R103",
        )
    shown = set(exclude) | {n for _, n in kinds if n}
    rng = np.random.default_rng(seed)
    chosen: list[str] = []
    box_for_items: ObjectClass | None = None
    for kind, _ in sorted(kinds, key=lambda k: k[0] not in ("box", "container")):  # items must fit it
        if kind == "person":
            chosen.append("human-hand")
            continue
        pool = [
            c
            for c in catalog.classes.values()
            if _kind(c) == kind and c.name not in shown and c.name not in chosen
        ]
        if kind == "item":
            pool = [c for c in pool if _item_ok(c) and (box_for_items is None or _fits(c, box_for_items))]
        if kind == "container":  # something to put things into, deep enough to hold them
            pool = [c for c in pool if c.shape == "open-box" and c.size[2] >= 0.05 and c.size[0] >= 0.15]
        if not pool:
            pool = [c for c in catalog.classes.values() if _kind(c) == kind and c.name not in chosen]
        if not pool:
            raise InputError(f"the catalog has no {kind} to stand in for the demonstration's", None, "R103")
        pick = pool[int(rng.integers(len(pool)))]
        if kind in ("box", "container"):
            box_for_items = pick
        chosen.append(pick.name)
    return chosen
