"""The rankings the issue says must hold, on the bundled domains/ (corpus, catalog, lexicon)."""

from __future__ import annotations

from pathlib import Path

import pytest

from kb.api import KnowledgeBase
from kb.corpus import corpus_files

DOMAINS = Path(__file__).resolve().parents[2] / "domains"


@pytest.fixture(scope="module")
def kb(tmp_path_factory: pytest.TempPathFactory) -> KnowledgeBase:
    return KnowledgeBase.load(DOMAINS, cache_dir=tmp_path_factory.mktemp("bundled-cache"))


@pytest.mark.parametrize(
    "action, objects, given, first",
    [
        ("pick", ["plastic-box", "banana"], None, "banana"),
        ("place", ["plastic-box", "banana"], "banana", "plastic-box"),
        ("tilt", ["paper-box", "blue-bottle"], None, "blue-bottle"),
        ("tilt", ["paper-box", "blue-bottle"], "blue-bottle", "paper-box"),
        ("rotate", ["paper-box", "blue-bottle"], None, "blue-bottle"),
        ("place", ["grape", "human-hand"], "grape", "human-hand"),
        # mango is in the catalog (fruit) and in no sentence: it ranks as fruits do
        ("pick", ["plate", "mango"], None, "mango"),
        ("place", ["bowl", "mango", "toy-train"], "mango", "bowl"),
    ],
)
def test_must_hold(kb: KnowledgeBase, action: str, objects: list[str], given: str | None, first: str) -> None:
    ranking = kb.rank(action, objects, given)
    assert ranking.entries[0].object == first, [(e.object, e.p, e.why) for e in ranking.entries]
    assert sum(e.p for e in ranking.entries) == pytest.approx(1.0)


def test_mango_is_never_named_and_backs_off(kb: KnowledgeBase) -> None:
    assert "mango" not in kb.counts.named
    assert kb.rank("pick", ["plate", "mango"]).entries[0].backoff == "category fruit"


def test_bundled_corpus_size_and_coverage(kb: KnowledgeBase) -> None:
    sentences = [s for group in kb.sentences.values() for s in group]
    assert len(corpus_files(DOMAINS / "corpus")) == len(kb.sentences)
    assert len(sentences) >= 1340
    with_facts = sum(1 for s in sentences if s.facts)
    assert with_facts / len(sentences) >= 0.97
    assert {f.primitive for f in kb.facts} == {"idle", "move", "pick", "place", "push", "tilt", "rotate"}
