"""Property-based: every reader, fed anything, either reads it or refuses it with a documented input
error (an exception with exit_code 2: SourceError/InputError and their kin), and never hangs.

In-process through the readers themselves (a CLI call costs half a second). The inputs are random
text and bytes, YAML built from random values, and, most telling, the bundled files with random
edits (a deleted, repeated or replaced span; a character changed; a number made .nan or 1e308).
The fast suite runs a few hundred cases; the slow one (`-m slow`) over 10,000.
"""

from __future__ import annotations

import json
import signal
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from kb import cache, codec
from kb.build import built_from_json, corpus_lines
from kb.catalog import load_catalog, loads_catalog
from kb.corpus import append_sentence, split_lines
from kb.lexicon import loads_lexicon
from kb.yamlio import decode_text, loads_yaml
from mimic.scenes import check_layout, parse_scene
from planner import sexpr
from planner.domain import check_problem_text, load_domain, parse_domain_text

ROOT = Path(__file__).resolve().parents[2]
DOMAINS = ROOT / "domains"
CATALOG_TEXT = (DOMAINS / "objects.yaml").read_text(encoding="utf-8")
LEXICON_TEXT = (DOMAINS / "lexicon.yaml").read_text(encoding="utf-8")
DOMAIN_TEXT = (DOMAINS / "manipulation.pddl").read_text(encoding="utf-8")
TASK_TEXTS = [p.read_text(encoding="utf-8") for p in sorted((DOMAINS / "tasks").glob("*.yaml"))]
CORPUS_TEXT = (DOMAINS / "corpus" / "pick.txt").read_text(encoding="utf-8")[:3000]
SCENE_TEXT = """version: 1
seed: 3
task: pick-place
objects:
  - {class: plastic-box, x: 0.5120, y: 0.0810, theta: 0.3100}
  - {class: banana, x: 0.4100, y: -0.1200, theta: -1.2000}
"""
PROBLEM_TEXT = """(define (problem p) (:domain manipulation)
  (:objects banana - graspable plastic-box - carrier table - surface)
  (:init (handempty) (ontable banana) (ontable plastic-box) (reachable banana) (reachable plastic-box))
  (:goal (and (in banana plastic-box))))
"""
CATALOG = load_catalog(DOMAINS / "objects.yaml")
DOMAIN = load_domain(DOMAINS / "manipulation.pddl")
HANG_CPU_SECONDS = 10  # one case costs milliseconds of CPU; this much is a loop that does not end
HANG_WALL_SECONDS = 180  # and this much waiting (on a machine shared with other jobs) is a block

FAST = settings(
    max_examples=40,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
)
SLOW = settings(FAST, max_examples=1300)


class Hang(Exception):
    pass


@contextmanager
def no_hang() -> Iterator[None]:
    """Raise Hang in the reader after HANG_CPU_SECONDS of its CPU time (immune to a busy machine)
    or HANG_WALL_SECONDS of wall time."""

    def alarm(signum: int, frame: object) -> None:
        raise Hang(f"a reader ran for more than {HANG_CPU_SECONDS} s of CPU or {HANG_WALL_SECONDS} s")

    old_cpu = signal.signal(signal.SIGVTALRM, alarm)
    old_wall = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_VIRTUAL, HANG_CPU_SECONDS)
    signal.alarm(HANG_WALL_SECONDS)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_VIRTUAL, 0)
        signal.alarm(0)
        signal.signal(signal.SIGVTALRM, old_cpu)
        signal.signal(signal.SIGALRM, old_wall)


def reads_or_refuses(read: Callable[[], object]) -> None:
    """The property: a value, or an error a user is meant to see (exit 2), within the time bound."""
    with no_hang():
        try:
            read()
        except Exception as exc:  # noqa: BLE001 - what is not an input error fails the test below
            if getattr(exc, "exit_code", None) != 2:
                raise AssertionError(f"{type(exc).__name__} escaped the reader: {exc}") from exc


# -- inputs ------------------------------------------------------------------------------------

SPECIALS = [".nan", ".inf", "-.inf", "1e308", "-1", "0", "null", "~", "&a", "*a", "[", "]", "{", "}",
            ":", "- ", "\t", "\n", "#", "'", '"', "!!python/object:os.system", "<<: *a", "\x00", "\ufeff",
            "(", ")", "?x", " - ", "(and", ":effect", "\r\n", "é", "😀"]  # fmt: skip


@st.composite
def edited(draw: st.DrawFn, base: str) -> str:
    """`base` with 1-4 random edits: delete, repeat or replace a span, or insert a special token."""
    text = base
    for _ in range(draw(st.integers(1, 4))):
        if not text:
            break
        i = draw(st.integers(0, len(text) - 1))
        j = min(len(text), i + draw(st.integers(0, 40)))
        kind = draw(st.sampled_from(["delete", "repeat", "replace", "insert", "insert"]))
        if kind == "delete":
            text = text[:i] + text[j:]
        elif kind == "repeat":
            text = text[:j] + text[i:j] * draw(st.integers(1, 3)) + text[j:]
        elif kind == "replace":
            text = text[:i] + draw(st.text(max_size=12)) + text[j:]
        else:
            text = text[:i] + draw(st.sampled_from(SPECIALS)) + text[i:]
    return text


yaml_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=20),
    lambda children: (
        st.lists(children, max_size=5) | st.dictionaries(st.text(max_size=10), children, max_size=5)
    ),
    max_leaves=30,
)


def tokens(chars: list[str]) -> st.SearchStrategy[str]:
    """Text made of single characters and the special tokens, which readers trip on."""
    return st.lists(st.sampled_from(chars + SPECIALS), max_size=80).map("".join)


def yaml_texts(base: str) -> st.SearchStrategy[str]:
    return st.one_of(
        edited(base),
        edited(base),
        edited(base),
        yaml_values.map(lambda v: yaml.safe_dump(v, allow_unicode=True)),
        tokens(list("ab:-[]{}&*!|>'\" \n\t#,.019")),
        st.text(max_size=200),
    )


# -- the readers -------------------------------------------------------------------------------


def read_corpus(data: bytes) -> None:
    lines = corpus_lines(data, "c.txt")
    assert all("\n" not in ln.text for ln in lines)
    try:
        text, _ = decode_text(data, "c.txt")
    except Exception as exc:  # noqa: BLE001 - decode_text may refuse: only with exit 2
        if getattr(exc, "exit_code", None) != 2:
            raise
        return
    split_lines(text, "c.txt")
    with tempfile.TemporaryDirectory() as tmp:
        target = Path(tmp) / "c.txt"
        target.write_bytes(data)
        where = append_sentence(target, "Grab the pear.")
        again, _ = decode_text(target.read_bytes(), target)
        assert again.replace("\r\n", "\n").split("\n")[where.line - 1] == "Grab the pear."
        # kb build finds it at the same line that kb add reported
        assert [ln.location.line for ln in split_lines(again, "c.txt") if ln.text == "Grab the pear."][
            -1
        ] == where.line


def read_scene_text(text: str) -> None:
    doc = loads_yaml(text, "s.yaml")
    scene, _ = parse_scene(doc)
    check_layout(doc, scene, CATALOG)


def read_task_text(text: str) -> None:
    from mimic.tasks import parse_task

    parse_task(loads_yaml(text, "t.yaml"), Path("t.yaml"))


def read_pddl(text: str) -> None:
    sexpr.read(text, "d.pddl")
    parse_domain_text(text, "d.pddl")


def read_problem(text: str) -> None:
    check_problem_text(text, "p.pddl", DOMAIN)


def _good_entries() -> dict[str, Any]:
    from kb.api import KnowledgeBase

    tiny = Path(tempfile.mkdtemp())
    (tiny / "corpus").mkdir()
    (tiny / "objects.yaml").write_text(CATALOG_TEXT, encoding="utf-8")
    (tiny / "lexicon.yaml").write_text(LEXICON_TEXT, encoding="utf-8")
    (tiny / "corpus" / "a.txt").write_text("Pick up the banana.\nPut it into the box.\n", encoding="utf-8")
    folder = tiny / "cache"
    KnowledgeBase.load(tiny, cache_dir=folder)
    (built,) = folder.glob("kb-*.json")
    (facts,) = (folder / "facts").glob("*.json")
    return {"build": json.loads(built.read_bytes()), "facts": json.loads(facts.read_bytes())}


GOOD = _good_entries()
DECODERS: dict[str, Callable[[Any], object]] = {"build": built_from_json, "facts": codec.sentences_from_json}


@st.composite
def cache_entries(draw: st.DrawFn) -> tuple[str, bytes]:
    kind = draw(st.sampled_from(["build", "facts"]))
    how = draw(st.sampled_from(["edit-json", "edit-json", "value", "bytes"]))
    if how == "bytes":
        return kind, draw(st.binary(max_size=300))
    if how == "value":
        return kind, json.dumps({"format": cache.FORMAT, "kind": kind, "data": draw(yaml_values)}).encode()
    doc = json.loads(json.dumps(GOOD[kind]))  # a deep copy
    # replace one random sub-value of the real entry with a random value
    node: Any = doc
    path: list[Any] = []
    for _ in range(draw(st.integers(1, 6))):
        if isinstance(node, dict) and node:
            key = draw(st.sampled_from(sorted(node)))
        elif isinstance(node, list) and node:
            key = draw(st.integers(0, len(node) - 1))
        else:
            break
        path.append(key)
        node = node[key]
    if path:
        parent = doc
        for key in path[:-1]:
            parent = parent[key]
        parent[path[-1]] = draw(yaml_values)
    return kind, json.dumps(doc).encode()


def read_cache(entry: tuple[str, bytes]) -> None:
    kind, data = entry
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "entry.json"
        path.write_bytes(data)
        got = cache.read(path, kind, DECODERS[kind])  # never raises: a value or a miss
        assert got is None or isinstance(got, (list, object))


# -- the properties: fast (a few hundred cases in all) and slow (over 10,000) ---------------------

CORPUS_BYTES = st.one_of(
    edited(CORPUS_TEXT).map(lambda t: t.encode("utf-8", "surrogatepass")),
    st.binary(max_size=300),
    edited(CORPUS_TEXT).map(lambda t: t.encode("utf-16", "surrogatepass")),
)
CASES: list[tuple[str, st.SearchStrategy[Any], Callable[[Any], None]]] = [
    ("corpus", CORPUS_BYTES, read_corpus),
    ("catalog", yaml_texts(CATALOG_TEXT), lambda t: loads_catalog(t, "objects.yaml")),
    ("lexicon", yaml_texts(LEXICON_TEXT), lambda t: loads_lexicon(t, "lexicon.yaml")),
    ("scene", yaml_texts(SCENE_TEXT), read_scene_text),
    ("task", st.one_of(*[yaml_texts(t) for t in TASK_TEXTS]), read_task_text),
    ("domain", st.one_of(edited(DOMAIN_TEXT), edited(DOMAIN_TEXT), tokens(list("()?- :abx\n;"))), read_pddl),
    ("problem", edited(PROBLEM_TEXT), read_problem),
    ("cache", cache_entries(), read_cache),
]


def _property(
    strategy: st.SearchStrategy[Any], read: Callable[[Any], None], profile: settings
) -> Callable[[], None]:
    @profile
    @given(strategy)
    def check(value: Any) -> None:
        reads_or_refuses(lambda: read(value))

    return check


@pytest.mark.parametrize(("name", "strategy", "read"), CASES, ids=[c[0] for c in CASES])
def test_a_reader_reads_or_refuses_anything(name: str, strategy: st.SearchStrategy[Any], read: Any) -> None:
    _property(strategy, read, FAST)()


@pytest.mark.slow
@pytest.mark.parametrize(("name", "strategy", "read"), CASES, ids=[c[0] for c in CASES])
def test_a_reader_reads_or_refuses_anything_at_length(
    name: str, strategy: st.SearchStrategy[Any], read: Any
) -> None:
    _property(strategy, read, SLOW)()  # 8 readers x 1,300 = 10,400 cases


def test_the_unedited_files_read() -> None:
    loads_catalog(CATALOG_TEXT)
    loads_lexicon(LEXICON_TEXT)
    read_scene_text(SCENE_TEXT)
    for text in TASK_TEXTS:
        read_task_text(text)
    read_pddl(DOMAIN_TEXT)
    read_problem(PROBLEM_TEXT)
    for kind, decode in DECODERS.items():
        assert decode(GOOD[kind]["data"]) is not None
