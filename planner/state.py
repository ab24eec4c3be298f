"""The symbolic state: a frozenset of ground atoms, and actions applied to it (pyperplan-small).

A ground atom is a tuple `("in", "banana", "plastic-box")`. `check` says which preconditions hold
and which fail; `apply` evaluates every `when` in the state before the action (PDDL semantics),
deletes, then adds.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from planner.domain import AnyOf, Cond, Eq, Lit, Schema

GroundAtom = tuple[str, ...]
State = frozenset[GroundAtom]


def show(atom: GroundAtom, positive: bool = True) -> str:
    text = f"({' '.join(atom)})"
    return text if positive else f"(not {text})"


def _sub(args: tuple[str, ...], binding: dict[str, str]) -> tuple[str, ...]:
    return tuple(binding.get(a, a) for a in args)


def holds(cond: Cond, binding: dict[str, str], state: State) -> bool:
    if isinstance(cond, Lit):
        return ((cond.pred, *_sub(cond.args, binding)) in state) == cond.positive
    if isinstance(cond, Eq):
        return (binding.get(cond.left, cond.left) == binding.get(cond.right, cond.right)) == cond.positive
    return any(all(holds(c, binding, state) for c in option) for option in cond.options)


def ground(cond: Cond, binding: dict[str, str]) -> str:
    """The condition with its variables replaced, as PDDL text."""
    if isinstance(cond, Lit):
        return show((cond.pred, *_sub(cond.args, binding)), cond.positive)
    if isinstance(cond, Eq):
        return str(Eq(binding.get(cond.left, cond.left), binding.get(cond.right, cond.right), cond.positive))
    parts = [" ".join(ground(c, binding) for c in o) for o in cond.options]
    return (
        "(or "
        + " ".join(p if len(o) == 1 else f"(and {p})" for p, o in zip(parts, cond.options, strict=True))
        + ")"
    )


def binding_of(schema: Schema, args: Iterable[str]) -> dict[str, str]:
    return {var: arg for (var, _), arg in zip(schema.params, args, strict=True)}


@dataclass(frozen=True)
class Check:
    """The ground preconditions of one action in one state, split by whether they hold."""

    held: tuple[str, ...]
    failed: tuple[str, ...]

    @property
    def ok(self) -> bool:
        return not self.failed


def check(schema: Schema, args: tuple[str, ...], state: State) -> Check:
    binding = binding_of(schema, args)
    held: list[str] = []
    failed: list[str] = []
    for cond in schema.pre:
        (held if holds(cond, binding, state) else failed).append(ground(cond, binding))
    return Check(tuple(held), tuple(failed))


def applicable(schema: Schema, args: tuple[str, ...], state: State) -> bool:
    binding = binding_of(schema, args)
    return all(holds(c, binding, state) for c in schema.pre)


def apply(schema: Schema, args: tuple[str, ...], state: State) -> tuple[State, tuple[str, ...]]:
    """The successor state and the effects that fired, as PDDL text (`(not ...)` for deletes)."""
    binding = binding_of(schema, args)
    adds: list[GroundAtom] = []
    dels: list[GroundAtom] = []
    for effect in schema.effects:
        if all(holds(c, binding, state) for c in effect.when):
            adds += [(lit.pred, *_sub(lit.args, binding)) for lit in effect.add]
            dels += [(lit.pred, *_sub(lit.args, binding)) for lit in effect.delete]
    new = (state - set(dels)) | set(adds)
    fired = tuple(show(a) for a in adds) + tuple(show(d, False) for d in dels if d not in adds)
    return frozenset(new), fired


__all__ = ["AnyOf", "Check", "GroundAtom", "State", "apply", "applicable", "check", "show"]
