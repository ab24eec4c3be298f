"""Semantic checks of a PDDL domain or problem, each error at its `file:line:col`.

The `pddl` package validates its model too, but says neither where nor how to mend; these checks
run first over the located s-expressions (planner.sexpr) and catch what a person gets wrong:
an undeclared predicate, type or variable, a wrong arity, an argument of the wrong type, a section
mimic does not support.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from kb.errors import Location, SourceError
from planner.sexpr import Atom, Node, SList, where

SUPPORTED_REQUIREMENTS = {
    ":strips",
    ":typing",
    ":negative-preconditions",
    ":disjunctive-preconditions",
    ":equality",
    ":conditional-effects",
}
_CONNECTIVES = {"and", "or", "not", "imply"}


@dataclass
class Signatures:
    """What a domain declares: enough to check a problem and the formulas in its actions."""

    name: str
    types: dict[str, str | None] = field(default_factory=lambda: {"object": None})
    predicates: dict[str, tuple[str, ...]] = field(default_factory=dict)
    constants: dict[str, str] = field(default_factory=dict)
    actions: dict[str, tuple[tuple[str, str], ...]] = field(default_factory=dict)
    # Where each action and the `(domain NAME)` header sit, for errors found after these checks.
    action_at: dict[str, Location] = field(default_factory=dict)
    header_at: Location | None = None

    def is_subtype(self, child: str, parent: str) -> bool:
        probe: str | None = child
        while probe is not None:
            if probe == parent:
                return True
            probe = self.types.get(probe)
        return False


class _Checker:
    def __init__(self, path: Path | str) -> None:
        self.path = path
        self.requirements: set[str] | None = None  # None: a problem (its domain's were checked)

    def need(self, node: Node, requirement: str, what: str) -> None:
        """A feature the domain uses must be declared, or another planner will refuse the file."""
        if self.requirements is None or requirement in self.requirements or ":adl" in self.requirements:
            return
        raise self.fail(
            node,
            f"{what} needs the requirement {requirement}",
            f"add {requirement} to (:requirements ...)",
            "P126",
        )

    def fail(self, node: Node, message: str, hint: str | None = None, code: str = "P100") -> SourceError:
        return SourceError(where(self.path, node), message, hint, code)

    def define(self, nodes: list[Node], kind: str) -> tuple[str, list[SList]]:
        """`(define (KIND NAME) sections...)`: the name and the sections."""
        if not nodes:
            raise SourceError(
                where(self.path, Atom("", 1, 1)),
                f"empty file: no PDDL {kind}",
                f"write `(define ({kind} NAME) ...)`",
                "P101",
            )
        top = nodes[0]
        if len(nodes) > 1:
            raise self.fail(
                nodes[1],
                "text after the end of the (define ...) form",
                "remove it, or check the parentheses before it",
                "P102",
            )
        if not isinstance(top, SList) or top.head() != "define" or len(top.items) < 2:
            raise self.fail(top, f"expected `(define ({kind} NAME) ...)`", None, "P101")
        header = top.items[1]
        if not isinstance(header, SList) or header.head() != kind or len(header.items) != 2:
            other = "problem" if kind == "domain" else "domain"
            hint = (
                f"this looks like a {other} file"
                if isinstance(header, SList) and header.head() == other
                else None
            )
            raise self.fail(header, f"expected `({kind} NAME)` after define", hint, "P101")
        sections = []
        for item in top.items[2:]:
            if not isinstance(item, SList) or not item.head() or not item.head().startswith(":"):  # type: ignore[union-attr]
                raise self.fail(item, "expected a section such as `(:predicates ...)`", None, "P103")
            sections.append(item)
        return self._name(header.items[1]), sections

    def _name(self, node: Node) -> str:
        if not isinstance(node, Atom) or node.text.startswith(("?", ":")):
            raise self.fail(node, "expected a name", None, "P104")
        return node.text

    def typed_list(
        self, items: tuple[Node, ...], sig: Signatures, variables: bool
    ) -> Iterator[tuple[Atom, str]]:
        """`a b - t c` → (a, t), (b, t), (c, object); every type must be declared."""
        pending: list[Atom] = []
        i = 0
        while i < len(items):
            item = items[i]
            if isinstance(item, Atom) and item.text == "-":
                if i + 1 >= len(items) or not pending:
                    raise self.fail(item, "a '-' must sit between names and their type", "write `a b - type`")
                tnode = items[i + 1]
                type_name = self.known_type(tnode, sig)
                yield from ((p, type_name) for p in pending)
                pending, i = [], i + 2
                continue
            if not isinstance(item, Atom) or item.text.startswith("?") != variables:
                what = "a variable like `?o`" if variables else "a name"
                raise self.fail(item, f"expected {what}", None, "P104")
            pending.append(item)
            i += 1
        yield from ((p, "object") for p in pending)

    def known_type(self, node: Node, sig: Signatures) -> str:
        if not isinstance(node, Atom):
            raise self.fail(
                node, "expected a type name", "`either` types are not supported: declare a common parent"
            )
        if node.text not in sig.types:
            known = ", ".join(sorted(sig.types))
            raise self.fail(
                node, f"unknown type {node.text!r}", f"declare it in (:types ...); known: {known}", "P105"
            )
        return node.text

    def atom_args(self, node: SList, sig: Signatures, scope: dict[str, str]) -> None:
        """`(pred a ?b)`: declared, right arity, each argument bound and of a fitting type."""
        name = node.head()
        if name == "=":
            self.need(node, ":equality", "`=`")
            if len(node.items) != 3:
                raise self.fail(node, "`=` compares exactly two terms", "write `(= ?a ?b)`", "P106")
            for arg in node.items[1:]:
                self.term_type(arg, sig, scope)
            return
        if name is None:
            raise self.fail(node, "expected a predicate name after '('", None, "P104")
        if name not in sig.predicates:
            known = ", ".join(sorted(sig.predicates))
            raise self.fail(
                node.items[0],
                f"undeclared predicate {name!r}",
                f"declare it in (:predicates ...) or use one of: {known}",
                "P107",
            )
        wanted = sig.predicates[name]
        args = node.items[1:]
        if len(args) != len(wanted):
            raise self.fail(
                node,
                f"predicate {name!r} takes {len(wanted)} argument(s), got {len(args)}",
                f"write ({name}{''.join(' ' + t for t in wanted)})",
                "P108",
            )
        for arg, want in zip(args, wanted, strict=True):
            got = self.term_type(arg, sig, scope)
            text = arg.text if isinstance(arg, Atom) else "(...)"
            if not sig.is_subtype(got, want):
                raise self.fail(
                    arg,
                    f"{text} is a {got}, but {name!r} wants a {want} here",
                    f"give a {want}, or change the type of {text}",
                    "P109",
                )

    def term_type(self, node: Node, sig: Signatures, scope: dict[str, str]) -> str:
        if not isinstance(node, Atom):
            raise self.fail(node, "expected a variable or an object name", None, "P104")
        if node.text.startswith("?"):
            if node.text not in scope:
                raise self.fail(
                    node,
                    f"variable {node.text} is not a parameter here",
                    "add it to :parameters (or the quantifier)",
                    "P110",
                )
            return scope[node.text]
        if node.text not in sig.constants:
            raise self.fail(
                node, f"unknown object {node.text!r}", "declare it in :objects or :constants", "P111"
            )
        return sig.constants[node.text]

    def formula(self, node: Node, sig: Signatures, scope: dict[str, str], effect: bool) -> None:
        if not isinstance(node, SList):
            raise self.fail(node, "expected a formula in parentheses", None, "P112")
        head = node.head()
        if head == "and":
            for child in node.items[1:]:
                self.formula(child, sig, scope, effect)
        elif head == "not":
            if not effect:
                self.need(node, ":negative-preconditions", "a negated precondition")
            if len(node.items) != 2:
                raise self.fail(node, "`not` takes exactly one formula", None, "P112")
            inner = node.items[1]
            if effect and not (isinstance(inner, SList) and inner.head() not in _CONNECTIVES | {"when", "="}):
                raise self.fail(
                    node, "an effect may negate only a predicate", "write `(not (pred ...))`", "P112"
                )
            self.formula(inner, sig, scope, effect)
        elif head == "or" and not effect:
            self.need(node, ":disjunctive-preconditions", "`or`")
            for child in node.items[1:]:
                self.formula(child, sig, scope, effect)
        elif head == "when" and effect:
            self.need(node, ":conditional-effects", "`when`")
            if len(node.items) != 3:
                raise self.fail(
                    node, "`when` takes a condition and an effect", "write `(when COND EFFECT)`", "P112"
                )
            self.formula(node.items[1], sig, scope, effect=False)
            self.formula(node.items[2], sig, scope, effect=True)
        elif head in ("forall", "exists", "either", "or", "imply", "when", "increase", "decrease", "assign"):
            place = "an effect" if effect else "a precondition"
            raise self.fail(
                node,
                f"`{head}` is not supported in {place} by mimic's planner",
                "use and / not / = (and `or` in preconditions, `when` in effects)",
                "P113",
            )
        else:
            if effect and head == "=":
                raise self.fail(node, "an effect cannot assert equality", None, "P112")
            self.atom_args(node, sig, scope)


def check_domain(nodes: list[Node], path: Path | str) -> Signatures:
    """Check a domain's s-expressions; its declarations for checking problems against it."""
    ck = _Checker(path)
    ck.requirements = {":strips"}  # the PDDL default when a domain declares none
    name, sections = ck.define(nodes, "domain")
    sig = Signatures(name)
    sig.header_at = where(path, nodes[0].items[1])  # type: ignore[union-attr]  # define() checked it
    order = {":requirements": 0, ":types": 1, ":constants": 2, ":predicates": 3, ":action": 4}
    last = -1
    for section in sections:
        head = section.head() or ""
        if head not in order:
            raise ck.fail(
                section,
                f"section {head!r} is not supported by mimic's planner",
                f"use {', '.join(order)}",
                "P114",
            )
        if order[head] < last:
            raise ck.fail(
                section,
                f"{head} must come before the sections above it",
                "order: :requirements, :types, :constants, :predicates, :action",
                "P115",
            )
        last = order[head]
        if head == ":requirements":
            _requirements(ck, section)
            ck.requirements = {i.text for i in section.items[1:] if isinstance(i, Atom)}
        elif head == ":types":
            ck.need(section, ":typing", "(:types ...)")
            _types(ck, section, sig)
        elif head == ":constants":
            for atom, type_name in ck.typed_list(section.items[1:], sig, variables=False):
                sig.constants[atom.text] = type_name
        elif head == ":predicates":
            _predicates(ck, section, sig)
        else:
            _action(ck, section, sig)
    return sig


def _requirements(ck: _Checker, section: SList) -> None:
    for item in section.items[1:]:
        if not isinstance(item, Atom) or item.text not in SUPPORTED_REQUIREMENTS:
            text = item.text if isinstance(item, Atom) else "(...)"
            raise ck.fail(
                item,
                f"requirement {text} is not supported by mimic's planner",
                f"supported: {', '.join(sorted(SUPPORTED_REQUIREMENTS))}",
                "P116",
            )


def _types(ck: _Checker, section: SList, sig: Signatures) -> None:
    items = section.items[1:]
    # Declare every name first so that a parent may be declared after its children.
    for item in items:
        if isinstance(item, Atom) and item.text != "-":
            sig.types.setdefault(item.text, None)
    for atom, parent in ck.typed_list(items, sig, variables=False):
        if atom.text == "object":
            raise ck.fail(atom, "`object` is the root type and cannot be redeclared", None, "P117")
        sig.types[atom.text] = parent
    for type_name in sig.types:
        seen: set[str] = set()
        probe: str | None = type_name
        while probe is not None:
            if probe in seen:
                node = next(i for i in items if isinstance(i, Atom) and i.text == type_name)
                raise ck.fail(
                    node, f"type {type_name!r} is its own ancestor", "break the cycle in (:types ...)", "P117"
                )
            seen.add(probe)
            probe = sig.types.get(probe)


def _predicates(ck: _Checker, section: SList, sig: Signatures) -> None:
    for item in section.items[1:]:
        if not isinstance(item, SList) or not item.items:
            raise ck.fail(item, "expected a predicate such as `(holding ?o - graspable)`", None, "P118")
        name = ck._name(item.items[0])
        if name in sig.predicates:
            raise ck.fail(item, f"predicate {name!r} is declared twice", "remove one", "P118")
        sig.predicates[name] = tuple(t for _, t in ck.typed_list(item.items[1:], sig, variables=True))


def _action(ck: _Checker, section: SList, sig: Signatures) -> None:
    if len(section.items) < 2:
        raise ck.fail(
            section, "an action needs a name", "write `(:action NAME :parameters (...) ...)`", "P119"
        )
    name = ck._name(section.items[1])
    if name in sig.actions:
        raise ck.fail(section.items[1], f"action {name!r} is defined twice", "rename or remove one", "P119")
    parts: dict[str, Node] = {}
    rest = section.items[2:]
    for i in range(0, len(rest), 2):
        key = rest[i]
        if not isinstance(key, Atom) or key.text not in (":parameters", ":precondition", ":effect"):
            raise ck.fail(key, "expected :parameters, :precondition or :effect", None, "P119")
        if i + 1 >= len(rest):
            raise ck.fail(key, f"{key.text} has no value", None, "P119")
        if key.text in parts:
            raise ck.fail(key, f"{key.text} appears twice in action {name!r}", None, "P119")
        parts[key.text] = rest[i + 1]
    if ":effect" not in parts:
        raise ck.fail(section, f"action {name!r} has no :effect", "add `:effect (...)`", "P119")
    params = parts.get(":parameters", SList((), section.line, section.col))
    if not isinstance(params, SList):
        raise ck.fail(params, ":parameters must be a list like `(?o - graspable)`", None, "P119")
    scope: dict[str, str] = {}
    for atom, type_name in ck.typed_list(params.items, sig, variables=True):
        if atom.text in scope:
            raise ck.fail(atom, f"parameter {atom.text} is declared twice", None, "P119")
        scope[atom.text] = type_name
    if ":precondition" in parts:
        ck.formula(parts[":precondition"], sig, scope, effect=False)
    ck.formula(parts[":effect"], sig, scope, effect=True)
    sig.actions[name] = tuple(scope.items())
    sig.action_at[name] = where(ck.path, section.items[1])


def check_problem(nodes: list[Node], path: Path | str, domain: Signatures) -> tuple[str, dict[str, str]]:
    """Check a problem against its domain; its name and objects (name → type)."""
    ck = _Checker(path)
    name, sections = ck.define(nodes, "problem")
    sig = Signatures(domain.name, dict(domain.types), dict(domain.predicates), dict(domain.constants))
    seen: set[str] = set()
    for section in sections:
        head = section.head() or ""
        if head in seen:
            raise ck.fail(section, f"section {head} appears twice", "merge them", "P120")
        seen.add(head)
        if head == ":domain":
            got = ck._name(section.items[1]) if len(section.items) == 2 else None
            if got != domain.name:
                raise ck.fail(
                    section,
                    f"problem is for domain {got!r}, not {domain.name!r}",
                    f"write `(:domain {domain.name})`",
                    "P121",
                )
        elif head == ":objects":
            for atom, type_name in ck.typed_list(section.items[1:], sig, variables=False):
                if atom.text in sig.constants:
                    raise ck.fail(atom, f"object {atom.text!r} is declared twice", None, "P122")
                sig.constants[atom.text] = type_name
        elif head == ":init":
            for fact in section.items[1:]:
                if not isinstance(fact, SList) or fact.head() in _CONNECTIVES:
                    raise ck.fail(
                        fact, "an initial fact is a ground predicate like `(handempty)`", None, "P123"
                    )
                ck.atom_args(fact, sig, {})
        elif head == ":goal":
            if len(section.items) != 2:
                raise ck.fail(section, "the goal is one formula", "wrap several in `(and ...)`", "P124")
            ck.formula(section.items[1], sig, {}, effect=False)
        else:
            raise ck.fail(
                section,
                f"section {head!r} is not supported in a problem",
                "use :domain, :objects, :init, :goal",
                "P114",
            )
    for needed in (":domain", ":init", ":goal"):
        if needed not in seen:
            raise ck.fail(nodes[0], f"the problem has no {needed} section", f"add `({needed} ...)`", "P125")
    return name, {k: v for k, v in sig.constants.items() if k not in domain.constants}
