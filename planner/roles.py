"""The roles a demonstration's objects played, read from its steps (pure).

`pick carambola, place carambola paper-box, pick croissant, place croissant paper-box, ...,
pick paper-box, place paper-box human-hand` says more than its primitives: paper-box is the
container every item went into and the thing carried to the person; carambola, croissant and cake
are one repeated role, the items. Objects that did exactly the same with the same partners, in
consecutive blocks of identical steps, share one repeated role; every other object is a role of
its own. planner.role_plan binds the roles to a workspace.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

DemoStep = tuple[str, tuple[str, ...]]  # ("place", ("banana", "plastic-box")); ("idle", ())
Use = tuple[str, int, tuple[str, ...]]  # (action, parameter, the step's other objects)


@dataclass(frozen=True)
class Kind:
    """What a demonstration object is, as far as role names go."""

    person: bool = False
    surface: bool = False


@dataclass(frozen=True)
class Role:
    """Objects of the demonstration that played one part; `members` > 1 is a repeated role."""

    members: tuple[str, ...]
    uses: tuple[tuple[str, int], ...]  # (action, parameter) of one member, in order
    words: tuple[str, ...]  # "container", "delivered", ...: what the uses mean
    block: tuple[int, int] | None = None  # acting-step span [start, end) of a repeated role's blocks

    @property
    def repeated(self) -> bool:
        return len(self.members) > 1

    @property
    def name(self) -> str:
        return " + ".join(self.words) or "unused"

    def describe(self) -> str:
        """The role as a person would say it: "the container every item went into"."""
        said = [PHRASES.get(w, w) for w in self.words]
        into = sum(1 for use in self.uses if use == ("place", 1))
        each = "every item" if self.repeated or into > 1 else "the item"
        text = "; ".join(s.replace("{items}", each) for s in said)
        shown = ", ".join(self.members)
        return f"{text} (the demonstration's {shown})"


# What each role word means, for a step's `why`.
PHRASES = {
    "container": "the container {items} went into",
    "item": "an item put into a container",
    "delivered": "the thing carried to the person",
    "recipient": "the person",
    "put down": "put back on the table",
    "vessel": "the vessel poured from",
    "poured into": "what was poured into",
    "opened": "the bottle opened",
    "pushed": "the thing pushed",
    "pushed to": "where a thing was pushed",
    "picked": "picked up",
    "table": "the table",
}


def acting(steps: Sequence[DemoStep]) -> list[tuple[int, DemoStep]]:
    """The steps that act on objects, with their 1-based index among all steps."""
    return [(k, s) for k, s in enumerate(steps, start=1) if s[1]]


def derive_roles(steps: Sequence[DemoStep], kinds: dict[str, Kind]) -> list[Role]:
    """The roles of the objects the steps act on, in order of first use."""
    acts = [s for _, s in acting(steps)]
    order = list(dict.fromkeys(a for _, args in acts for a in args))
    uses = {o: _uses(acts, o) for o in order}
    roles: list[Role] = []
    taken: set[str] = set()
    for obj in order:
        if obj in taken:
            continue
        group = [o for o in order if o not in taken and _same_part(uses[o], uses[obj], obj, o)]
        block = _blocks(acts, group) if len(group) > 1 else None
        if block is None:
            group = [obj]
        taken.update(group)
        words = _words(uses[obj], kinds, obj, repeated=len(group) > 1)
        roles.append(Role(tuple(group), tuple((a, p) for a, p, _ in uses[obj]), words, block))
    return roles


def _uses(acts: list[DemoStep], obj: str) -> list[Use]:
    return [
        (action, p, tuple(x for x in args if x != obj))
        for action, args in acts
        for p, a in enumerate(args)
        if a == obj
    ]


def _same_part(a: list[Use], b: list[Use], obj_a: str, obj_b: str) -> bool:
    """Both did the same actions in the same parameter with the same partners (never each other)."""
    if obj_a == obj_b:
        return True
    return a == b and all(obj_a not in partners and obj_b not in partners for _, _, partners in a)


def _blocks(acts: list[DemoStep], group: list[str]) -> tuple[int, int] | None:
    """The span of consecutive, identical blocks of steps, one per member (with the member
    substituted), or None when the members' steps interleave or differ."""
    spans = []
    for member in group:
        at = [i for i, (_, args) in enumerate(acts) if member in args]
        spans.append((at[0], at[-1] + 1))
    width = spans[0][1] - spans[0][0]
    for (_, end), nxt in zip(spans, spans[1:], strict=False):
        if end != nxt[0]:
            return None  # another object's steps come between two members' blocks
    if any(end - start != width for start, end in spans):
        return None
    template = [_swap(s, group[0], "?") for s in acts[spans[0][0] : spans[0][1]]]
    for member, (start, end) in zip(group, spans, strict=True):
        if [_swap(s, member, "?") for s in acts[start:end]] != template:
            return None
    return spans[0][0], spans[-1][1]


def _swap(step: DemoStep, old: str, new: str) -> DemoStep:
    return step[0], tuple(new if a == old else a for a in step[1])


def _words(uses: list[Use], kinds: dict[str, Kind], obj: str, repeated: bool) -> tuple[str, ...]:
    kind = kinds.get(obj, Kind())
    out: list[str] = []
    for action, param, partners in uses:
        partner = kinds.get(partners[0], Kind()) if partners else Kind()
        if kind.surface:
            word = "table"
        elif action == "place" and param == 1:
            word = "recipient" if kind.person else "container"
        elif action == "place":
            word = "delivered" if partner.person else "put down" if partner.surface else "item"
        elif action == "tilt":
            word = "vessel" if param == 0 else "poured into"
        elif action == "push":
            word = "pushed" if param == 0 else "pushed to"
        elif action == "rotate":
            word = "opened"
        else:
            word = "picked"
        if word not in out:
            out.append(word)
    if len(out) > 1 and "picked" in out:
        out.remove("picked")  # a pick is how the other parts begin
    return tuple(out)
