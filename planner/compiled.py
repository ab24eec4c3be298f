"""Preconditions compiled for fast grounding: staged by parameter, static ones applied once.

A predicate no action changes (container, is-hand, is-surface) is static: a condition on it over one
parameter filters that parameter's candidates once per scene instead of once per search state. The
rest become small closures over the argument tuple, checked as soon as their last parameter is
bound, so a place whose ?o is not held never enumerates destinations.
"""

from __future__ import annotations

from collections.abc import Callable

from planner.domain import AnyOf, Cond, Domain, Eq, Schema
from planner.state import State

Check = Callable[[tuple[str, ...], State], bool]


def static_predicates(domain: Domain) -> set[str]:
    changed = {lit.pred for s in domain.schemas.values() for e in s.effects for lit in (*e.add, *e.delete)}
    return set(domain.predicates) - changed


def _uses(cond: Cond, order: dict[str, int]) -> list[int]:
    if isinstance(cond, AnyOf):
        return sorted({k for option in cond.options for c in option for k in _uses(c, order)})
    args = (cond.left, cond.right) if isinstance(cond, Eq) else cond.args
    return sorted({order[a] for a in args if a in order})


def _is_static(cond: Cond, static: set[str]) -> bool:
    if isinstance(cond, AnyOf):
        return all(_is_static(c, static) for option in cond.options for c in option)
    return isinstance(cond, Eq) or cond.pred in static


def compile_cond(cond: Cond, order: dict[str, int]) -> Check:
    if isinstance(cond, AnyOf):
        options = [[compile_cond(c, order) for c in option] for option in cond.options]
        return lambda args, state: any(all(f(args, state) for f in conj) for conj in options)
    if isinstance(cond, Eq):
        a, b, positive = cond.left, cond.right, cond.positive
        ia, ib = order.get(a, -1), order.get(b, -1)
        return lambda args, state: ((args[ia] if ia >= 0 else a) == (args[ib] if ib >= 0 else b)) == positive
    pred, positive = cond.pred, cond.positive
    spec = [(order.get(a, -1), a) for a in cond.args]
    if not spec:
        atom = (pred,)
        return lambda args, state: (atom in state) == positive
    if len(spec) == 1 and spec[0][0] >= 0:
        i = spec[0][0]
        return lambda args, state: ((pred, args[i]) in state) == positive
    if len(spec) == 2 and spec[0][0] >= 0 and spec[1][0] >= 0:
        i, j = spec[0][0], spec[1][0]
        return lambda args, state: ((pred, args[i], args[j]) in state) == positive
    return lambda args, state: ((pred, *[args[k] if k >= 0 else c for k, c in spec]) in state) == positive


class CompiledSchema:
    """Candidates per parameter (types and static conditions applied) and staged dynamic checks."""

    def __init__(self, schema: Schema, candidates: list[list[str]], init: State, static: set[str]) -> None:
        self.schema = schema
        order = {var: k for k, (var, _) in enumerate(schema.params)}
        self.stages: list[list[Check]] = [[] for _ in schema.params] or [[]]
        self.candidates = [list(c) for c in candidates]
        self.ground_checks: list[Check] = []
        self._joined_cache: list[Check] | None = None
        self._effects = [
            (
                [compile_cond(c, order) for c in e.when],
                [(lit.pred, [(order.get(x, -1), x) for x in lit.args]) for lit in e.add],
                [(lit.pred, [(order.get(x, -1), x) for x in lit.args]) for lit in e.delete],
            )
            for e in schema.effects
        ]
        for cond in schema.pre:
            used = _uses(cond, order)
            check = compile_cond(cond, order)
            if not used:  # no parameter: checked once per state, before any candidate
                self.ground_checks.append(check)
            elif len(used) == 1 and _is_static(cond, static):
                k = used[0]
                # Evaluate the one-parameter static condition with that parameter alone bound.
                self.candidates[k] = [o for o in self.candidates[k] if check(_probe(k, o), init)]
            else:
                self.stages[max(used, default=0)].append(check)

    @property
    def _joined(self) -> list[Check]:
        """Each stage's checks as one function (no generator per candidate)."""
        if self._joined_cache is None:
            self._joined_cache = [_join(c) if c else (lambda args, state: True) for c in self.stages]
        return self._joined_cache

    def successor(self, args: tuple[str, ...], state: State) -> State:
        """The state after the action (as planner.state.apply, without the text of the effects)."""
        adds: list[tuple[str, ...]] = []
        dels: list[tuple[str, ...]] = []
        for when, add, delete in self._effects:
            if all(f(args, state) for f in when):
                adds += [(p, *[args[k] if k >= 0 else c for k, c in spec]) for p, spec in add]
                dels += [(p, *[args[k] if k >= 0 else c for k, c in spec]) for p, spec in delete]
        return (state - frozenset(dels)) | frozenset(adds)

    def applicable(self, state: State) -> list[tuple[str, ...]]:
        if not all(f((), state) for f in self.ground_checks):
            return []
        partial: list[tuple[str, ...]] = [()]
        for k, cands in enumerate(self.candidates):
            checks = self.stages[k]
            if not checks:
                partial = [(*prefix, o) for prefix in partial for o in cands]
            else:
                f = self._joined[k]
                partial = [args for prefix in partial for o in cands if f(args := (*prefix, o), state)]
            if not partial:
                break
        return partial


def _join(checks: list[Check]) -> Check:
    if len(checks) == 1:
        return checks[0]
    if len(checks) == 2:
        f, g = checks
        return lambda args, state: f(args, state) and g(args, state)
    if len(checks) == 3:
        f, g, h = checks
        return lambda args, state: f(args, state) and g(args, state) and h(args, state)
    return lambda args, state: all(c(args, state) for c in checks)


def _probe(k: int, obj: str) -> tuple[str, ...]:
    return tuple([""] * k + [obj])
