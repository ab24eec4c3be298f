"""Contracts between the packages: the seven primitives and their arities agree everywhere they are
declared (lexicon, domain, grounding, task files, skills, recogniser labels), and each package
imports only what DESIGN.md allows (read from the source with `ast`, so lazy imports count too)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SEVEN = ("idle", "move", "pick", "place", "push", "tilt", "rotate")
ARITY = {"idle": 0, "move": 0, "pick": 1, "place": 2, "push": 2, "tilt": 2, "rotate": 1}
# DESIGN.md, "Packages and who may import whom": the four libraries know nothing of each other
# except planner -> kb; mimic wires them all.
OURS = {"kb", "planner", "perception", "robot", "mimic", "bench"}
ALLOWED = {
    "kb": set(),
    "planner": {"kb"},
    "perception": set(),
    "robot": set(),
    "mimic": {"kb", "planner", "perception", "robot"},
}


def test_the_lexicon_declares_the_seven_with_their_roles() -> None:
    from kb.counts import PRIMARY_SLOT
    from kb.lexicon import OBJECT_PRIMITIVES, OBJECTLESS, PRIMITIVES, TWO_ROLE, load_lexicon

    assert PRIMITIVES == SEVEN
    arity = {p: 0 if p in OBJECTLESS else 2 if p in TWO_ROLE else 1 for p in PRIMITIVES}
    assert arity == ARITY
    assert set(PRIMARY_SLOT) == set(OBJECT_PRIMITIVES)
    lexicon = load_lexicon(ROOT / "domains" / "lexicon.yaml")
    assert set(lexicon.verbs.values()) == set(SEVEN)  # every primitive has a verb, none else


def test_the_domain_and_the_grounding_agree() -> None:
    from planner.domain import ACTING_PARAMS, load_domain
    from planner.ground import ACTING, PASSIVE, ROLES
    from planner.plan import PRIMITIVES

    assert PRIMITIVES == SEVEN
    assert {p: len(params) for p, params in ACTING_PARAMS.items()} == {p: ARITY[p] for p in ACTING}
    assert set(PASSIVE) == {p for p in SEVEN if ARITY[p] == 0}
    domain = load_domain(ROOT / "domains" / "manipulation.pddl")
    for action in ACTING:
        assert len(domain.schemas[action].params) == ARITY[action], action
        used = {i for pair in ROLES[action] for i in pair if i is not None}
        assert used == set(range(ARITY[action])), action  # every parameter is ranked, none beyond


def test_task_files_and_the_recogniser_agree() -> None:
    from mimic.tasks import ACTION_ARITY
    from perception.labels import PRIMITIVES as LABELS

    assert ACTION_ARITY == {p: a for p, a in ARITY.items() if a}
    assert LABELS == SEVEN  # the recogniser's output order is DESIGN.md's


def test_the_skills_agree() -> None:
    from robot.skills import PRIMITIVES as SKILLS

    assert tuple(SKILLS) == SEVEN
    for name, (_, arity) in SKILLS.items():
        if name == "move":
            assert arity is None  # a move may name where it goes: 0 or 1 object
        else:
            assert arity == ARITY[name], name


def imports_of(source: str) -> set[str]:
    """The top-level packages of ours that `source` imports anywhere (absolute imports)."""
    found = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        else:
            continue
        found |= {n.split(".")[0] for n in names} & OURS
    return found


def test_the_import_scan_sees_lazy_and_typing_imports() -> None:
    source = (
        "import os\nif TYPE_CHECKING:\n    from robot.world import World\ndef f():\n    import planner.plan\n"
    )
    assert imports_of(source) == {"robot", "planner"}


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_each_package_imports_only_what_design_allows(package: str) -> None:
    bad = []
    for path in sorted((ROOT / package).rglob("*.py")):
        extra = imports_of(path.read_text(encoding="utf-8")) - ALLOWED[package] - {package}
        if extra:
            bad.append(f"{path.relative_to(ROOT)} imports {', '.join(sorted(extra))}")
    assert not bad, "\n".join(bad)


def module_graph(package: str, root: Path = ROOT) -> dict[str, set[str]]:
    """Which modules of `package` each of its modules imports (anywhere in the file)."""
    graph: dict[str, set[str]] = {}
    for path in sorted((root / package).rglob("*.py")):
        name = ".".join(path.relative_to(root).with_suffix("").parts).removesuffix(".__init__")
        found = graph.setdefault(name, set())
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                if node.module == package:
                    found |= {f"{package}.{a.name}" for a in node.names}
                elif node.module.startswith(package + "."):
                    found.add(node.module)
            elif isinstance(node, ast.Import):
                found |= {a.name for a in node.names if a.name.startswith(package + ".")}
    return graph


def cycles(package: str, root: Path = ROOT) -> list[list[str]]:
    import networkx as nx

    graph = nx.DiGraph([(a, b) for a, bs in module_graph(package, root).items() for b in bs])
    return list(nx.simple_cycles(graph))


@pytest.mark.parametrize("package", ["kb", "planner"])
def test_no_import_cycles_inside(package: str) -> None:
    """planner.ground and planner.repair imported each other once; no module may do that again."""
    assert cycles(package) == []


def test_the_cycle_check_sees_a_type_checking_import(tmp_path: Path) -> None:
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "ground.py").write_text("from pkg.repair import local_repair\n")
    (tmp_path / "pkg" / "repair.py").write_text("if TYPE_CHECKING:\n    from pkg.ground import Grounder\n")
    (found,) = cycles("pkg", tmp_path)
    assert sorted(found) == ["pkg.ground", "pkg.repair"]
