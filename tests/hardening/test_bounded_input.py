"""Readers bound what they accept: YAML aliases, depth and size; PDDL nesting. Each refusal is a
located SourceError (exit 2 on the command line), never a RecursionError or a memory blow-up."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from kb.catalog import loads_catalog
from kb.errors import SourceError
from kb.yamlio import MAX_YAML_DEPTH, loads_yaml
from planner.sexpr import MAX_DEPTH as MAX_PDDL_DEPTH
from planner.sexpr import read

BOMB = """a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]
b: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]
c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]
d: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]
e: &e [*d,*d,*d,*d,*d,*d,*d,*d,*d]
f: &f [*e,*e,*e,*e,*e,*e,*e,*e,*e]
g: &g [*f,*f,*f,*f,*f,*f,*f,*f,*f]
h: &h [*g,*g,*g,*g,*g,*g,*g,*g,*g]
i: &i [*h,*h,*h,*h,*h,*h,*h,*h,*h]
"""


def _refused(text: str, path: str = "f.yaml") -> SourceError:
    start = time.process_time()  # CPU time: the machine may be shared with other jobs
    with pytest.raises(SourceError) as err:
        loads_yaml(text, path)
    assert time.process_time() - start < 3
    return err.value


def test_a_billion_laughs_is_refused_quickly_with_its_place() -> None:
    err = _refused(BOMB)
    assert err.location.path == "f.yaml" and err.location.line >= 1
    assert "aliases" in err.message


@pytest.mark.parametrize("text", ["a: &x [*x]\n", "&x {a: *x}\n", "a: &x {b: [1, *x]}\n"])
def test_an_alias_cycle_is_refused(text: str) -> None:
    err = _refused(text)
    assert "contains itself" in err.message and err.location.line == 1


@pytest.mark.parametrize("opener", ["[", "{a: "])
def test_deep_nesting_is_refused_with_its_line(opener: str) -> None:
    closer = "]" if opener == "[" else "}"
    err = _refused(opener * 3000 + "1" + closer * 3000)
    assert "nested deeper than" in err.message and err.location.line == 1
    assert err.location.col >= MAX_YAML_DEPTH - 1


def test_deep_block_nesting_is_refused() -> None:
    text = "".join(" " * i + f"k{i}:\n" for i in range(400)) + " " * 400 + "v: 1\n"
    err = _refused(text)
    assert "nested deeper than" in err.message and err.location.line == MAX_YAML_DEPTH


def test_nesting_within_the_bound_and_a_few_aliases_still_load() -> None:
    ok = "[" * (MAX_YAML_DEPTH - 1) + "1" + "]" * (MAX_YAML_DEPTH - 1)
    assert loads_yaml(ok).data is not None
    doc = loads_yaml("base: &s [0.1, 0.2, 0.3]\nx: {size: *s}\ny: {size: *s}\n")
    assert doc.data["y"]["size"] == [0.1, 0.2, 0.3]


def test_a_huge_yaml_text_is_refused() -> None:
    err = _refused("k: " + "x" * 20_000_000 + "\n")
    assert "larger than" in err.message


def test_a_catalog_alias_bomb_names_the_file(tmp_path: Path) -> None:
    with pytest.raises(SourceError) as err:
        loads_catalog(BOMB, tmp_path / "objects.yaml")
    assert str(err.value.location).startswith(str(tmp_path / "objects.yaml") + ":")


def test_pddl_nested_2000_deep_is_refused_with_its_place() -> None:
    text = "(define (domain d)\n  (:predicates " + "(" * 2000 + "p" + ")" * 2000 + "))\n"
    with pytest.raises(SourceError) as err:
        read(text, "d.pddl")
    assert "nested deeper than" in err.value.message
    assert err.value.location.line == 2 and err.value.location.col > MAX_PDDL_DEPTH


def test_pddl_nesting_within_the_bound_reads() -> None:
    nodes = read("(" * (MAX_PDDL_DEPTH) + ")" * (MAX_PDDL_DEPTH))
    assert len(nodes) == 1


def test_the_cli_turns_a_deep_pddl_domain_into_exit_2(cli, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    domain = tmp_path / "deep.pddl"
    domain.write_text("(define (domain d) (:requirements :strips) (:predicates (p))\n"
                      "(:action a :parameters () :precondition " + "(and " * 2000 + "(p)" + ")" * 2000
                      + " :effect (p)))\n", encoding="utf-8")  # fmt: skip
    code, out, err = cli("domain", "check", str(domain))
    assert code == 2 and f"{domain}:2:" in err and "Traceback" not in err


def test_the_cli_turns_an_alias_bomb_scene_into_exit_2(tmp_path: Path) -> None:
    # a subprocess: `sim run` loads OMPL, after which mimic.cli.main ends the process with os._exit
    scene = tmp_path / "bomb.yaml"
    scene.write_text(BOMB, encoding="utf-8")
    run = subprocess.run(
        [sys.executable, "-m", "mimic", "sim", "run", "--task", "pick-place", "--scene", str(scene)],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=Path(__file__).resolve().parents[2],
    )
    assert run.returncode == 2 and f"{scene}:" in run.stderr and "aliases" in run.stderr
