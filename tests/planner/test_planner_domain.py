"""The PDDL domain: it loads; a malformed domain or problem is refused at file:line:col."""

from __future__ import annotations

from pathlib import Path

import pytest

from kb.errors import SourceError
from planner.check import check_file
from planner.domain import Domain, check_problem_text, parse_domain_text

DOMAIN_FILE = Path(__file__).resolve().parents[2] / "domains" / "manipulation.pddl"

GOOD_DOMAIN = DOMAIN_FILE.read_text()


def test_shipped_domain_has_one_action_per_primitive(domain: Domain) -> None:
    assert set(domain.schemas) == {"move", "pick", "place", "push", "tilt", "rotate"}
    assert [p for p, _ in domain.schemas["place"].params] == ["?o", "?dest"]
    assert domain.is_subtype("pourable", "graspable") and domain.is_subtype("hand", "thing")
    assert not domain.is_subtype("receptacle", "graspable")
    for needed in (
        "handempty",
        "holding",
        "ontable",
        "in",
        "reachable",
        "opened",
        "closed",
        "poured",
        "at-hand",
    ):
        assert needed in domain.predicates


def test_conditional_effects_are_compiled(domain: Domain) -> None:
    place = domain.schemas["place"]
    conds = {tuple(str(c) for c in e.when) for e in place.effects}
    assert ("(is-surface ?dest)",) in conds and ("(is-hand ?dest)",) in conds


def _located(text: str, line: int, fragment: str, path: str = "d.pddl") -> SourceError:
    with pytest.raises(SourceError) as info:
        parse_domain_text(text, path)
    err = info.value
    assert fragment in err.render(), err.render()
    assert err.location.line == line, err.render()
    assert err.location.col > 0, err.render()
    assert err.render().startswith(f"{path}:{line}:")
    return err


def _line_of(text: str, needle: str) -> int:
    return text[: text.index(needle)].count("\n") + 1


BAD_DOMAINS = [
    # (old, new, needle on the line the error must name, message fragment)
    (
        "(ontable ?o) (reachable ?o))\n    :effect (and (holding ?o)",
        "(on-table ?o) (reachable ?o))\n    :effect (and (holding ?o)",
        "(on-table ?o)",
        "undeclared predicate 'on-table'",
    ),
    (
        "(holding ?o) (not (handempty)) (not (ontable ?o))))",
        "(holding ?o ?o) (not (handempty)) (not (ontable ?o))))",
        "(holding ?o ?o)",
        "takes 1 argument(s), got 2",
    ),
    (
        ":parameters (?o - graspable)\n    :precondition (and (handempty) (ontable ?o)",
        ":parameters (?o - grabbable)\n    :precondition (and (handempty) (ontable ?o)",
        "?o - grabbable",
        "unknown type 'grabbable'",
    ),
    (
        "(opened ?o) (not (closed ?o))",
        "(opened ?x) (not (closed ?o))",
        "(opened ?x)",
        "variable ?x is not a parameter",
    ),
    (
        ":conditional-effects",
        ":conditional-effects :fluents",
        ":fluents",
        "requirement :fluents is not supported",
    ),
    ("(poured ?o ?dest))", "(poured ?dest ?o))", "(poured ?dest ?o)", "but 'poured' wants a pourable"),
    (
        "(define (domain manipulation)",
        "(define (domain manipulation",
        "(define (domain manipulation",
        "never closed",
    ),
    (
        "(handempty)                              ; the gripper holds nothing",
        "(handempty)                              ; the gripper holds nothing\n    (handempty) ; dup",
        "(handempty) ; dup",
        "declared twice",
    ),
    (
        ":effect (poured ?o ?dest))",
        ":effect (forall (?x - thing) (poured ?o ?x)))",
        "forall",
        "`forall` is not supported",
    ),
    (
        ":negative-preconditions :disjunctive",
        ":disjunctive",
        "(not (= ?o ?dest))",
        "needs the requirement :negative-pre",
    ),
    (
        "\n                 :conditional-effects)",
        ")",
        "(when (is-surface",
        "needs the requirement :conditional-effects",
    ),
    (
        ":disjunctive-preconditions :equality",
        ":equality",
        "(or (is-surface",
        "needs the requirement :disjunctive",
    ),
    (":equality", "", "(= ?o ?dest)", "needs the requirement :equality"),
]


@pytest.mark.parametrize(("old", "new", "needle", "fragment"), BAD_DOMAINS)
def test_bad_domain_is_located(old: str, new: str, needle: str, fragment: str) -> None:
    assert old in GOOD_DOMAIN
    text = GOOD_DOMAIN.replace(old, new, 1)
    _located(text, _line_of(text, needle), fragment)


def test_stray_close_paren_is_located() -> None:
    text = GOOD_DOMAIN + "\n)\n"
    _located(text, text.count("\n") - 0, "unexpected ')'")


def test_pddl_package_error_is_wrapped() -> None:
    # Passes our checks but not the pddl package's grammar (a keyword where a name belongs).
    text = GOOD_DOMAIN.replace("(:action tilt", "(:action ti$lt", 1)
    with pytest.raises(SourceError) as info:
        parse_domain_text(text, "d.pddl")
    assert info.value.location.line == _line_of(text, "ti$lt")
    assert info.value.location.col == 14
    assert "PDDL parser refuses" in info.value.render()
    assert info.value.exit_code == 2


GOOD_PROBLEM = """(define (problem p) (:domain manipulation)
  (:objects banana - graspable plastic-box - carrier table - surface)
  (:init (handempty) (ontable banana) (reachable banana) (container plastic-box))
  (:goal (and (in banana plastic-box))))
"""

BAD_PROBLEMS = [
    ("(:domain manipulation)", "(:domain kitchen)", 1, "not 'manipulation'"),
    ("(ontable banana)", "(ontable bananna)", 3, "unknown object 'bananna'"),
    ("banana - graspable", "banana - fruit", 2, "unknown type 'fruit'"),
    ("(in banana plastic-box)", "(inside banana plastic-box)", 4, "undeclared predicate 'inside'"),
    ("(container plastic-box)", "(container plastic-box table)", 3, "takes 1 argument(s)"),
    ("(:goal (and (in banana plastic-box))))", "(:goal (in ?x plastic-box)))", 4, "variable ?x"),
]


@pytest.mark.parametrize(("old", "new", "line", "fragment"), BAD_PROBLEMS)
def test_bad_problem_is_located(domain: Domain, old: str, new: str, line: int, fragment: str) -> None:
    with pytest.raises(SourceError) as info:
        check_problem_text(GOOD_PROBLEM.replace(old, new, 1), "p.pddl", domain)
    assert info.value.location.line == line, info.value.render()
    assert fragment in info.value.render()


def test_good_problem_checks(domain: Domain) -> None:
    name, objects = check_problem_text(GOOD_PROBLEM, "p.pddl", domain)
    assert name == "p" and objects == {"banana": "graspable", "plastic-box": "carrier", "table": "surface"}


def test_check_file_tells_domain_from_problem(tmp_path: Path) -> None:
    problem = tmp_path / "p.pddl"
    problem.write_text(GOOD_PROBLEM)
    assert check_file(DOMAIN_FILE, DOMAIN_FILE).kind == "domain"
    report = check_file(problem, DOMAIN_FILE)
    assert report.kind == "problem" and "3 objects" in report.text()


def test_missing_and_binary_files_are_refused(tmp_path: Path) -> None:
    with pytest.raises(SourceError, match="file not found"):
        check_file(tmp_path / "nope.pddl", DOMAIN_FILE)
    binary = tmp_path / "b.pddl"
    binary.write_bytes(b"\x00\x01")
    with pytest.raises(SourceError, match="binary"):
        check_file(binary, DOMAIN_FILE)


MORE_BAD_DOMAINS = [
    # (whole text, the text the error must point at, message fragment)
    ("", "", "empty file"),
    ("(define (domain d)) (extra)", "(extra)", "text after the end"),
    ("(define (problem d))", "(problem d)", "looks like a problem file"),
    ("(define (domain d) (:functions (f)))", "(:functions", "section ':functions' is not supported"),
    ("(define (domain d) (:predicates (p)) (:types a))", "(:types", "must come before"),
    ("(define (domain d) (:requirements :typing) (:types a - b b - a))", "a - b", "its own ancestor"),
    ("(define (domain d) (:predicates (p)) (:action a :precondition (p)))", "(:action", "has no :effect"),
    (
        "(define (domain d) (:predicates (p)) (:action a :effect (p)) (:action a :effect (p)))",
        "a :effect (p)))",
        "defined twice",
    ),
    ("(define (domain d) (:predicates (p)) (:action a :effect (not (not (p)))))", "(not (not", "negate only"),
    ("(define (domain d) (:predicates (p ?x)) (:action a :parameters (?x) :effect (p)))", "(p)))", "takes 1"),
    (
        "(define (domain d) (:requirements :equality) (:predicates (p)) (:action a :effect (= a b)))",
        "(= a b)",
        "cannot assert equality",
    ),
    (
        "(define (domain d) (:predicates (p)) (:action a :parameters (?x ?x) :effect (p)))",
        "?x)",
        "declared twice",
    ),
]


@pytest.mark.parametrize(("text", "needle", "fragment"), MORE_BAD_DOMAINS)
def test_more_bad_domains_are_located(text: str, needle: str, fragment: str) -> None:
    with pytest.raises(SourceError) as info:
        parse_domain_text(text, "d.pddl")
    assert fragment in info.value.render(), info.value.render()
    col = text.rindex(needle) + 1 if needle in ("a :effect (p)))", "?x)") else text.index(needle) + 1
    assert (info.value.location.line, info.value.location.col) == (1, col), info.value.render()


MORE_BAD_PROBLEMS = [
    (
        "(:objects banana - graspable plastic-box - carrier table - surface)",
        "(:objects banana - graspable banana - carrier table - surface)",
        2,
        "declared twice",
    ),
    ("(:init (handempty)", "(:init (and (handempty))", 3, "ground predicate"),
    (
        "(:goal (and (in banana plastic-box))))",
        "(:goal (in banana plastic-box) (handempty)))",
        4,
        "one formula",
    ),
    (
        "(:goal (and (in banana plastic-box))))",
        "(:goal (and (in banana plastic-box))) (:goal (handempty)))",
        4,
        "appears twice",
    ),
    (
        "(:goal (and (in banana plastic-box))))",
        "(:metric minimize (total-cost)))",
        4,
        "not supported in a problem",
    ),
    (
        "  (:init (handempty) (ontable banana) (reachable banana) (container plastic-box))\n",
        "",
        1,
        "no :init",
    ),
]


@pytest.mark.parametrize(("old", "new", "line", "fragment"), MORE_BAD_PROBLEMS)
def test_more_bad_problems_are_located(domain: Domain, old: str, new: str, line: int, fragment: str) -> None:
    assert old in GOOD_PROBLEM
    with pytest.raises(SourceError) as info:
        check_problem_text(GOOD_PROBLEM.replace(old, new, 1), "p.pddl", domain)
    assert fragment in info.value.render(), info.value.render()
    assert info.value.location.line == line, info.value.render()


def _without_rotate(text: str) -> str:
    start = text.index("  ; Unscrew the cap")
    return text[:start].rstrip() + ")\n"


MISSING_ACTIONS = [
    # (edit of the shipped domain, message fragment, hint fragment, error code, needle the error names)
    (
        _without_rotate,
        "no action 'rotate'",
        "add (:action rotate :parameters (?o - pourable)",
        "P127",
        "(domain manipulation)",
    ),
    (
        lambda t: t.replace("(:action tilt", "(:action tilt2", 1),
        "no action 'tilt'",
        "rename action 'tilt2' to 'tilt'",
        "P127",
        "(domain manipulation)",
    ),
    (
        lambda t: t.replace(
            "(:action pick\n    :parameters (?o - graspable)",
            "(:action pick\n    :parameters (?o - graspable ?x - thing)",
            1,
        ),
        "action 'pick' takes 2 parameter(s), but the primitive pick is planned with 1",
        ":parameters (?o - graspable)",
        "P128",
        "pick\n    :parameters (?o - graspable ?x",
    ),
]


@pytest.mark.parametrize(("edit", "fragment", "hint", "code", "needle"), MISSING_ACTIONS)
def test_domain_without_an_acting_primitive_is_refused(
    edit, fragment: str, hint: str, code: str, needle: str
) -> None:
    text = edit(GOOD_DOMAIN)
    assert text != GOOD_DOMAIN
    err = _located(text, _line_of(text, needle), fragment)
    assert hint in err.render() and err.code == code and err.exit_code == 2
    line = text.splitlines()[err.location.line - 1]
    assert err.location.col == line.index(needle.split("\n")[0]) + 1
