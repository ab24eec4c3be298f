"""The workspace as typed PDDL objects and the initial symbolic state.

A class's flags in the catalog give its PDDL type (domains/manipulation.pddl: graspable, pourable,
carrier, receptacle, hand, surface). Two of a class are `apple` and `apple#2`. The table is
always there. A class the catalog does not know is kept as a plain graspable item, flagged
`known=False`, so that the knowledge base's back-off can still rank it.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, Protocol

from planner.errors import PlanInputError
from planner.state import GroundAtom, State

TABLE = "table"
_INSTANCE = re.compile(r"^(?P<cls>[a-z0-9][a-z0-9-]*)(#(?P<n>[1-9][0-9]*))?$")


class CatalogLike(Protocol):
    def resolve(self, phrase: str) -> Any: ...
    def ancestors(self, name: str) -> tuple[str, ...]: ...


@dataclass(frozen=True)
class Instance:
    name: str  # `apple` or `apple#2`
    cls: str  # the catalog class (or the unknown name as given)
    type: str  # PDDL type
    known: bool
    container: bool
    is_hand: bool
    is_surface: bool

    @property
    def pddl(self) -> str:
        """A PDDL name: `#` is not allowed there, so `apple#2` becomes `apple_2`."""
        return self.name.replace("#", "_")


@dataclass(frozen=True)
class Scene:
    instances: tuple[Instance, ...]
    init: State

    def get(self, name: str) -> Instance:
        return next(i for i in self.instances if i.name == name)

    @property
    def names(self) -> list[str]:
        return [i.name for i in self.instances]


def _type_of(graspable: bool, container: bool, pourable: bool, hand: bool, surface: bool) -> str:
    if graspable:
        return "pourable" if pourable else "carrier" if container else "graspable"
    if hand:
        return "hand"
    if surface:
        return "surface"
    return "receptacle" if container else "fixture"


def instance(name: str, catalog: CatalogLike) -> Instance:
    """An instance from a name as the user wrote it: alias, class or `class#N`."""
    text = name.strip()
    match = _INSTANCE.match(text.lower())
    base, suffix = (match["cls"], match.group(2) or "") if match else (text, "")
    spec = catalog.resolve(base)
    if spec is None:
        if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9 _-]*", base):
            raise PlanInputError(
                f"bad object name {name!r}",
                "use a class from domains/objects.yaml such as `blue-bottle`, or `class#N`",
            )
        cls = re.sub(r"[ _]+", "-", base.lower())
        return Instance(cls + suffix, cls, "graspable", False, False, False, False)
    ancestors = set(catalog.ancestors(spec.name))
    hand = "person" in ancestors or spec.name == "human-hand"
    surface = "surface" in ancestors
    kind = _type_of(spec.graspable, spec.container, spec.pourable, hand, surface)
    return Instance(spec.name + suffix, spec.name, kind, True, spec.container, hand, surface)


def build_scene(names: Iterable[str], catalog: CatalogLike) -> Scene:
    """The workspace: one instance per name (a repeated class gets `#2`, `#3`), plus the table."""
    out: list[Instance] = []
    seen: dict[str, int] = {}
    for name in names:
        if not name.strip():
            continue
        inst = instance(name, catalog)
        if inst.name in {i.name for i in out}:
            count = seen.get(inst.cls, 1) + 1
            while f"{inst.cls}#{count}" in {i.name for i in out}:
                count += 1
            seen[inst.cls] = count
            inst = Instance(f"{inst.cls}#{count}", *_rest(inst))
        out.append(inst)
    if not out:
        raise PlanInputError(
            "no objects detected in the workspace",
            "give --objects a,b,c, or a task file whose workspace lists objects",
        )
    if not any(i.is_surface for i in out):
        out.append(instance(TABLE, catalog))
    return Scene(tuple(out), initial_state(out))


def _rest(inst: Instance) -> tuple[Any, ...]:
    return (inst.cls, inst.type, inst.known, inst.container, inst.is_hand, inst.is_surface)


def initial_state(instances: Iterable[Instance]) -> State:
    """Hand empty; everything reachable; things stand on the table; bottles are closed."""
    atoms: set[GroundAtom] = {("handempty",)}
    for inst in instances:
        atoms.add(("reachable", inst.name))
        if inst.container:
            atoms.add(("container", inst.name))
        if inst.is_hand:
            atoms.add(("is-hand", inst.name))
        elif inst.is_surface:
            atoms.add(("is-surface", inst.name))
        else:
            atoms.add(("ontable", inst.name))
        if inst.type == "pourable":
            atoms.add(("closed", inst.name))
    return frozenset(atoms)
