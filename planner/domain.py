"""The PDDL domain as plain, frozen action schemas the symbolic state can apply.

`load_domain(path)` reads the file once, checks it with located errors (planner.pddl_check), parses it
with the `pddl` package (AI-Planning/pddl: a maintained, typed PDDL 3.1 parser whose model checks
itself) and compiles its formulas into `Schema`s: conjunctions of literals, equalities and
disjunctions, and effects with optional `when` conditions. No third-party exception escapes.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from kb.errors import Location, SourceError
from kb.yamlio import read_text
from planner import pddl_check, sexpr


@dataclass(frozen=True)
class Lit:
    """`(pred ?o c)` or its negation; args are variables (`?o`) or object names."""

    pred: str
    args: tuple[str, ...]
    positive: bool = True

    def __str__(self) -> str:
        text = f"({' '.join((self.pred, *self.args))})"
        return text if self.positive else f"(not {text})"


@dataclass(frozen=True)
class Eq:
    left: str
    right: str
    positive: bool = True

    def __str__(self) -> str:
        text = f"(= {self.left} {self.right})"
        return text if self.positive else f"(not {text})"


@dataclass(frozen=True)
class AnyOf:
    """A disjunction of conjunctions."""

    options: tuple[tuple[Cond, ...], ...]

    def __str__(self) -> str:
        return "(or " + " ".join(_conj(o) for o in self.options) + ")"


Cond = Lit | Eq | AnyOf


def _conj(conds: tuple[Cond, ...]) -> str:
    return str(conds[0]) if len(conds) == 1 else "(and " + " ".join(map(str, conds)) + ")"


@dataclass(frozen=True)
class Effect:
    """Add and delete lists that apply when every condition in `when` holds (empty: always)."""

    when: tuple[Cond, ...]
    add: tuple[Lit, ...]
    delete: tuple[Lit, ...]


@dataclass(frozen=True)
class Schema:
    name: str
    params: tuple[tuple[str, str], ...]  # (?var, type)
    pre: tuple[Cond, ...]
    effects: tuple[Effect, ...]


@dataclass(frozen=True)
class Domain:
    name: str
    path: Path | str
    types: dict[str, str | None]
    predicates: dict[str, tuple[str, ...]]
    schemas: dict[str, Schema]
    signatures: pddl_check.Signatures

    def is_subtype(self, child: str, parent: str) -> bool:
        return self.signatures.is_subtype(child, parent)


DEFAULT_DOMAIN = Path("domains") / "manipulation.pddl"
# The acting primitives mimic grounds, each on an action of this name and parameters (the roles the
# knowledge base ranks): a domain without one of them cannot plan that primitive.
ACTING_PARAMS: dict[str, tuple[str, ...]] = {
    "pick": ("?o - graspable",),
    "place": ("?o - graspable", "?dest - thing"),
    "push": ("?o - thing", "?dest - thing"),
    "tilt": ("?o - pourable", "?dest - thing"),
    "rotate": ("?o - pourable",),
}


def load_domain(path: Path | str = DEFAULT_DOMAIN) -> Domain:
    """The domain in `path`, parsed once per file version (parsing costs ~50 ms; planning ~1 ms)."""
    try:
        stat = Path(path).stat()
        stamp = (str(Path(path).resolve()), stat.st_mtime_ns, stat.st_size)
    except OSError:
        stamp = None
    if stamp is not None and stamp in _LOADED:
        return _LOADED[stamp]
    domain = parse_domain_text(read_text(path), path)
    if stamp is not None:
        _LOADED[stamp] = domain
    return domain


_LOADED: dict[tuple[str, int, int], Domain] = {}


def parse_domain_text(text: str, path: Path | str = "<string>") -> Domain:
    signatures = pddl_check.check_domain(sexpr.read(text, path), path)
    model = _pddl_parse(text, path, "domain")
    _require_acting(signatures, path)
    schemas = {str(a.name): _schema(a, path) for a in sorted(model.actions, key=lambda a: a.name)}
    return Domain(
        signatures.name, path, dict(signatures.types), dict(signatures.predicates), schemas, signatures
    )


def _require_acting(sig: pddl_check.Signatures, path: Path | str) -> None:
    """Every acting primitive needs its action, with one parameter per role (else planning it fails)."""
    for name, roles in ACTING_PARAMS.items():
        form = f"(:action {name} :parameters ({' '.join(roles)}) ...)"
        if name not in sig.actions:
            others = [a for a in sig.actions if a not in ACTING_PARAMS]
            close = difflib.get_close_matches(name, others, n=1, cutoff=0.6)
            hint = f"rename action {close[0]!r} to {name!r}" if close else f"add {form}"
            raise SourceError(
                sig.header_at or Location(path),
                f"the domain has no action {name!r}, which the primitive {name} is planned with",
                f"{hint}, as in domains/manipulation.pddl (needed: {', '.join(ACTING_PARAMS)})",
                "P127",
            )
        got = len(sig.actions[name])
        if got != len(roles):
            raise SourceError(
                sig.action_at.get(name, Location(path)),
                f"action {name!r} takes {got} parameter(s), but the primitive {name} is planned "
                f"with {len(roles)}",
                f"give it :parameters ({' '.join(roles)}), as in domains/manipulation.pddl",
                "P128",
            )


def check_problem_text(text: str, path: Path | str, domain: Domain) -> tuple[str, dict[str, str]]:
    """Check a problem file against `domain`; its name and objects. Errors are located."""
    result = pddl_check.check_problem(sexpr.read(text, path), path, domain.signatures)
    _pddl_parse(text, path, "problem")
    return result


def _pddl_parse(text: str, path: Path | str, kind: str) -> Any:
    """Parse with the `pddl` package; any of its (or lark's) errors becomes a located SourceError."""
    if kind == "domain":
        from pddl.parser.domain import DomainParser as Parser
    else:
        from pddl.parser.problem import ProblemParser as Parser  # type: ignore[assignment]
    try:
        return Parser()(text)
    except Exception as exc:  # noqa: BLE001 - the pddl package raises lark, ValueError and its own errors
        line, col = getattr(exc, "line", 0) or 0, getattr(exc, "column", 0) or 0
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise SourceError(
            Location(path, max(line, 0), max(col, 0)),
            f"the PDDL parser refuses this {kind}: {first}",
            "compare with domains/manipulation.pddl",
            "P130",
        ) from None


def _term(term: Any) -> str:
    from pddl.logic.terms import Variable

    return f"?{term.name}" if isinstance(term, Variable) else str(term.name)


def _conds(formula: Any, path: Path | str, action: str) -> tuple[Cond, ...]:
    from pddl.logic.base import And, Not, Or
    from pddl.logic.predicates import EqualTo, Predicate

    if isinstance(formula, And):
        return tuple(c for op in formula.operands for c in _conds(op, path, action))
    if isinstance(formula, Predicate):
        return (Lit(str(formula.name), tuple(_term(t) for t in formula.terms)),)
    if isinstance(formula, EqualTo):
        return (Eq(_term(formula.left), _term(formula.right)),)
    if isinstance(formula, Not) and isinstance(formula.argument, (Predicate, EqualTo)):
        (inner,) = _conds(formula.argument, path, action)
        if isinstance(inner, Lit):
            return (Lit(inner.pred, inner.args, False),)
        assert isinstance(inner, Eq)  # a Predicate or an EqualTo compiles to one of the two
        return (Eq(inner.left, inner.right, False),)
    if isinstance(formula, Or):
        return (AnyOf(tuple(_conds(op, path, action) for op in formula.operands)),)
    raise SourceError(
        Location(path),
        f"action {action!r}: mimic's planner cannot evaluate {formula}",
        "use and / or / not over predicates and =",
        "P131",
    )


def _effects(formula: Any, path: Path | str, action: str, when: tuple[Cond, ...] = ()) -> list[Effect]:
    from pddl.logic.base import And
    from pddl.logic.effects import When

    if isinstance(formula, And):
        plain = [op for op in formula.operands if not isinstance(op, When)]
        nested = [op for op in formula.operands if isinstance(op, When)]
    else:
        plain, nested = ([], [formula]) if isinstance(formula, When) else ([formula], [])
    lits = [c for op in plain for c in _conds(op, path, action)]
    out = [
        Effect(
            when,
            tuple(c for c in lits if isinstance(c, Lit) and c.positive),
            tuple(Lit(c.pred, c.args) for c in lits if isinstance(c, Lit) and not c.positive),
        )
    ]
    for op in nested:
        out += _effects(op.effect, path, action, when + _conds(op.condition, path, action))
    return [e for e in out if e.add or e.delete]


def _schema(action: Any, path: Path | str) -> Schema:
    params = tuple(
        (f"?{v.name}", str(sorted(v.type_tags)[0]) if v.type_tags else "object") for v in action.parameters
    )
    pre = _conds(action.precondition, path, action.name) if action.precondition is not None else ()
    return Schema(str(action.name), params, pre, tuple(_effects(action.effect, path, str(action.name))))
