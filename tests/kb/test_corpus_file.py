"""The English corpus (domains/corpus/*.txt) as data: readable, big enough, no repeats, the
catalog's nouns in it (mango excepted, so that the back-off to `fruit` is exercised), every line
read by the parser as at least one fact, and the who-does-what statistics the tasks rely on."""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

import pytest

from kb.api import KnowledgeBase
from kb.catalog import load_catalog, normalize

ROOT = Path(__file__).resolve().parents[2]
CORPUS = ROOT / "domains" / "corpus"
FILES = sorted(CORPUS.glob("*.txt"))
MIN_SENTENCES = 1340  # the paper's corpus size
UNNAMED = "mango"  # in the catalog, never in the corpus: queries about it back off to its category


def sentences(path: Path) -> list[tuple[int, str]]:
    """(line number, sentence) for every line that is not blank or a `#` comment."""
    out = []
    for no, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        text = line.strip()
        if text and not text.startswith("#"):
            out.append((no, text))
    return out


def all_sentences() -> list[tuple[str, str]]:
    return [(f"{p.name}:{no}", text) for p in FILES for no, text in sentences(p)]


def key(text: str) -> str:
    """What makes two sentences the same: case, spacing and end punctuation aside."""
    return " ".join(re.sub(r"[^\w\s']", " ", text.lower()).split())


def mentions(text: str, phrase: str) -> bool:
    return re.search(rf"\b{re.escape(phrase)}\b", normalize(text)) is not None


def test_there_are_corpus_files() -> None:
    assert len(FILES) >= 5, f"expected the corpus split by theme under {CORPUS}"


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_file_is_utf8_text_of_one_sentence_a_line(path: Path) -> None:
    raw = path.read_bytes()
    raw.decode("utf-8")  # raises on a bad byte
    assert b"\0" not in raw and b"\r" not in raw, f"{path.name}: plain text with \\n line ends only"
    found = sentences(path)
    assert found, f"{path.name}: no sentences"
    for no, text in found:
        assert len(text.split()) >= 1 and not text.startswith("-"), f"{path.name}:{no}: not a sentence"


def test_corpus_has_the_papers_size() -> None:
    assert len(all_sentences()) >= MIN_SENTENCES


def test_no_sentence_is_repeated() -> None:
    seen: dict[str, str] = {}
    repeats = []
    for where, text in all_sentences():
        k = key(text)
        if k in seen:
            repeats.append(f"{where} repeats {seen[k]}: {text!r}")
        seen.setdefault(k, where)
    assert not repeats, "\n".join(repeats)


def test_catalog_classes_are_named_except_mango() -> None:
    catalog = load_catalog(ROOT / "domains" / "objects.yaml")
    texts = [text for _, text in all_sentences()]
    counts: Counter[str] = Counter()
    for cls in catalog.classes.values():
        names = [normalize(n) for n in (cls.name, *cls.aliases)]
        counts[cls.name] = sum(any(mentions(t, n) for n in names) for t in texts)
    assert counts[UNNAMED] == 0, f"{UNNAMED} must never be named (its back-off to fruit is tested)"
    rare = {name: n for name, n in counts.items() if name != UNNAMED and n < 3}
    assert not rare, f"classes named fewer than 3 times: {rare}"


def test_key_ignores_case_and_punctuation_only() -> None:
    assert key("Pick up the apple.") == key("pick up the apple")
    assert key("Pick up the apple.") != key("Pick up the apples.")


# --- through the parser -----------------------------------------------------------------------


@pytest.fixture(scope="module")
def kb(tmp_path_factory: pytest.TempPathFactory) -> KnowledgeBase:
    return KnowledgeBase.load(ROOT / "domains", cache_dir=tmp_path_factory.getbasetemp() / "mimic-cache")


def test_every_sentence_yields_a_fact(kb: KnowledgeBase) -> None:
    empty = [
        f"{s.source}: {s.text!r}: {s.reason}" for group in kb.sentences.values() for s in group if not s.facts
    ]
    assert not empty, "sentences without facts (rephrase them):\n" + "\n".join(empty)
    assert sum(len(group) for group in kb.sentences.values()) == len(all_sentences())


def test_no_fact_names_mango(kb: KnowledgeBase) -> None:
    assert not [f for f in kb.facts if UNNAMED in (f.object, f.target)]


def test_every_object_primitive_is_covered(kb: KnowledgeBase) -> None:
    counts = Counter(f.primitive for f in kb.facts)
    assert {p: counts[p] for p in ("pick", "place", "push", "tilt", "rotate") if counts[p] < 80} == {}


# (action, candidates, given, the expected order of the first ones): what the paper's tasks need.
RANKINGS = [
    ("pick", ["plastic-box", "banana"], None, ["banana"]),
    ("place", ["plastic-box", "banana"], "banana", ["plastic-box"]),
    ("tilt", ["paper-box", "blue-bottle"], None, ["blue-bottle"]),
    ("tilt", ["paper-box", "blue-bottle"], "blue-bottle", ["paper-box"]),
    ("rotate", ["paper-box", "blue-bottle"], None, ["blue-bottle"]),
    ("rotate", ["blue-bottle", "paper-box", "human-hand"], None, ["blue-bottle"]),
    ("place", ["grape", "human-hand"], "grape", ["human-hand"]),
    ("push", ["grape", "croissant"], None, ["croissant"]),
    ("push", ["grape", "table"], "croissant", ["table"]),
    ("pick", ["paper-box", "blue-bottle"], None, ["blue-bottle"]),
    ("place", ["plastic-box", "human-hand", "table"], "apple", ["plastic-box"]),
    ("place", ["plastic-box", "human-hand", "table"], "toy-train", ["plastic-box"]),
    ("place", ["plastic-box", "human-hand", "table"], "corn", ["plastic-box"]),
    ("place", ["human-hand", "table"], "plastic-box", ["human-hand"]),
    ("place", ["paper-box", "human-hand", "table"], "blue-bottle", ["table"]),
    ("place", ["blue-bottle", "human-hand", "table"], "paper-box", ["human-hand"]),
]


@pytest.mark.parametrize(
    ("action", "objects", "given", "first"),
    RANKINGS,
    ids=[f"{a}-{g or '_'}-{'/'.join(o)}" for a, o, g, _ in RANKINGS],
)
def test_corpus_ranks_what_the_tasks_need(
    kb: KnowledgeBase, action: str, objects: list[str], given: str | None, first: list[str]
) -> None:
    ranking = kb.rank(action, objects, given)
    order = [e.object for e in ranking.entries]
    assert order[: len(first)] == first, f"{action} {objects} given {given}: {order}"
    assert ranking.entries[0].count > 0  # from sentences that name it, not from a back-off


def test_complex_task_items_are_picked_before_the_box(kb: KnowledgeBase) -> None:
    order = [e.object for e in kb.rank("pick", ["plastic-box", "apple", "toy-train", "corn"]).entries]
    assert order[-1] == "plastic-box", order
