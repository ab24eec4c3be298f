"""Building through the cache: per-file re-parsing, warm loads, broken caches, unreadable lines."""

from __future__ import annotations

import json
from pathlib import Path

import networkx as nx
import pytest

from kb import cache
from kb.api import KnowledgeBase
from kb.build import Origin
from kb.errors import SourceError
from kb.graph import export_graphml, export_json


def origins(kb: KnowledgeBase) -> dict[str, Origin]:
    return {Path(f.path).name: f.origin for f in kb.report.files}


def test_warm_load_comes_from_the_cache_and_edits_reparse_only_that_file(tiny: Path, cache_dir: Path) -> None:
    first = KnowledgeBase.load(tiny, cache_dir=cache_dir)
    assert first.report.origin is Origin.BUILT
    assert origins(first) == {"a.txt": Origin.BUILT, "b.txt": Origin.BUILT}
    warm = KnowledgeBase.load(tiny, cache_dir=cache_dir)
    assert warm.report.origin is Origin.CACHED
    assert warm.rank("pick", ["banana", "plate"]).entries[0].object == "banana"
    (tiny / "corpus" / "b.txt").write_text("Grab the plate.\nLift the plate.\n", encoding="utf-8")
    edited = KnowledgeBase.load(tiny, cache_dir=cache_dir)
    assert edited.report.origin is Origin.BUILT
    assert origins(edited) == {"a.txt": Origin.CACHED, "b.txt": Origin.BUILT}
    assert edited.rank("pick", ["banana", "plate"]).entries[0].object == "plate"


def test_old_fact_entries_are_pruned_with_their_builds(tiny: Path, cache_dir: Path) -> None:
    corpus = tiny / "corpus" / "a.txt"
    base = corpus.read_text(encoding="utf-8")
    edits = cache.KEEP_BUILDS + 3
    for n in range(edits):  # every edit of a.txt makes a new facts/ entry and a new build
        corpus.write_text(base + "Pick up the apple.\n" * (n + 1), encoding="utf-8")
        assert KnowledgeBase.load(tiny, cache_dir=cache_dir).report.origin is Origin.BUILT
    assert len(list(cache_dir.glob("kb-*.json"))) == cache.KEEP_BUILDS
    # the kept builds' a.txt versions, and b.txt's one entry that they all share
    assert len(list((cache_dir / "facts").glob("*.json"))) == cache.KEEP_BUILDS + 1
    assert len(list(cache_dir.glob("kb-*.facts"))) == cache.KEEP_BUILDS
    # what is kept is what the newest builds use: without the built graphs, both files load from facts/
    for built in cache_dir.glob("kb-*.json"):
        built.unlink()
    kb = KnowledgeBase.load(tiny, cache_dir=cache_dir)
    assert origins(kb) == {"a.txt": Origin.CACHED, "b.txt": Origin.CACHED}
    assert len(kb.facts) == 9 + edits


def test_a_build_without_its_manifest_keeps_every_fact_entry(tiny: Path, cache_dir: Path) -> None:
    KnowledgeBase.load(tiny, cache_dir=cache_dir)
    for manifest in cache_dir.glob("kb-*.facts"):
        manifest.unlink()  # as a cache written before manifests existed
    (tiny / "corpus" / "a.txt").write_text("Grab the pear.\n", encoding="utf-8")
    KnowledgeBase.load(tiny, cache_dir=cache_dir)
    assert len(list((cache_dir / "facts").glob("*.json"))) == 3  # old a.txt, new a.txt, b.txt


def test_editing_the_lexicon_reparses_every_file(tiny: Path, cache_dir: Path) -> None:
    KnowledgeBase.load(tiny, cache_dir=cache_dir)
    lex = tiny / "lexicon.yaml"
    lex.write_text(lex.read_text(encoding="utf-8").replace("    - grab\n", ""), encoding="utf-8")
    kb = KnowledgeBase.load(tiny, cache_dir=cache_dir)
    assert set(origins(kb).values()) == {Origin.BUILT}
    assert not any(f.verb == "grab" for f in kb.facts)


def test_a_corrupt_cache_is_a_miss(tiny: Path, cache_dir: Path) -> None:
    KnowledgeBase.load(tiny, cache_dir=cache_dir)
    for entry in cache_dir.rglob("*.json"):
        entry.write_bytes(b"not a pickle")
    kb = KnowledgeBase.load(tiny, cache_dir=cache_dir)
    assert kb.report.origin is Origin.BUILT and len(kb.facts) == 9


def test_an_unwritable_cache_only_costs_speed(tiny: Path, tmp_path: Path) -> None:
    blocker = tmp_path / "file-not-folder"
    blocker.write_text("x")
    kb = KnowledgeBase.load(tiny, cache_dir=blocker / "cache")
    assert len(kb.facts) == 9


def test_default_cache_dir_follows_the_environment(tiny: Path, cache_dir: Path) -> None:
    kb = KnowledgeBase.load(tiny)
    assert kb.cache_dir == cache_dir and any(cache_dir.glob("kb-*.json"))


def test_unreadable_lines_are_skipped_with_their_line(tiny: Path, cache_dir: Path) -> None:
    bad = tiny / "corpus" / "c.txt"
    bad.write_bytes(
        b"Grab the pear.\n\xff\xfe\xfa broken\nnul \x00 byte here\n\n# comment\nDrop the pear. # a note\n"
    )
    kb = KnowledgeBase.load(tiny, cache_dir=cache_dir)
    got = kb.sentences[str(bad)]
    assert [s.source.line for s in got] == [1, 2, 3, 6]
    assert [len(s.facts) for s in got] == [1, 0, 0, 1]
    assert "not readable" in (got[1].reason or "") and "not readable" in (got[2].reason or "")
    assert got[3].text == "Drop the pear."


def test_a_megabyte_line_is_skipped_with_its_line(tiny: Path, cache_dir: Path) -> None:
    big = tiny / "corpus" / "c.txt"
    big.write_text("Grab the pear.\n" + "x" * 1_500_000 + "\nDrop the pear.\n", encoding="utf-8")
    got = KnowledgeBase.load(tiny, cache_dir=cache_dir).sentences[str(big)]
    assert [(s.source.line, len(s.facts)) for s in got] == [(1, 1), (2, 0), (3, 1)]
    assert "longer than" in (got[1].reason or "")


def test_a_corpus_with_only_garbage_still_builds(tiny: Path, cache_dir: Path) -> None:
    for f in (tiny / "corpus").glob("*.txt"):
        f.unlink()
    (tiny / "corpus" / "junk.txt").write_bytes(bytes(range(256)) * 4)
    kb = KnowledgeBase.load(tiny, cache_dir=cache_dir)
    assert kb.facts == []
    assert kb.rank("pick", ["banana", "plate"]).entries[0].p == pytest.approx(0.5)


def test_missing_inputs_are_source_errors(tiny: Path, tmp_path: Path, cache_dir: Path) -> None:
    with pytest.raises(SourceError) as info:
        KnowledgeBase.load(tiny, corpus=tmp_path / "empty-folder-that-is-not-there", cache_dir=cache_dir)
    assert info.value.code in ("E001", "E301")
    (tiny / "lexicon.yaml").unlink()
    with pytest.raises(SourceError) as info:
        KnowledgeBase.load(tiny, cache_dir=cache_dir)
    assert info.value.code == "E406" and info.value.exit_code == 2
    empty = tmp_path / "nocorpus"
    (empty / "corpus").mkdir(parents=True)
    for name in ("objects.yaml", "lexicon.yaml"):
        (empty / name).write_bytes((Path(__file__).resolve().parents[2] / "domains" / name).read_bytes())
    with pytest.raises(SourceError) as info:
        KnowledgeBase.load(empty, cache_dir=cache_dir)
    assert info.value.code == "E301"


def test_explicit_corpus_files(tiny: Path, cache_dir: Path) -> None:
    kb = KnowledgeBase.load(tiny, corpus=[tiny / "corpus" / "b.txt"], cache_dir=cache_dir)
    assert list(kb.sentences) == [str(tiny / "corpus" / "b.txt")]
    assert {f.primitive for f in kb.facts} == {"tilt", "rotate", "place", "push"}


def test_graph_has_roles_counts_provenance_and_catalog_edges(tiny: Path, cache_dir: Path) -> None:
    g = KnowledgeBase.load(tiny, cache_dir=cache_dir).graph
    edge = g.edges["action:pick", "object:banana", "object"]
    assert edge["count"] == 1 and edge["role"] == "object" and edge["provenance"][0].endswith("a.txt:2:1")
    assert g.edges["action:place", "object:plastic-box", "target"]["count"] == 1
    assert g.edges["object:banana", "object:plastic-box", "place"]["count"] == 1
    assert g.has_edge("object:mango", "category:fruit", "is_a")
    assert g.has_edge("category:fruit", "category:food", "is_a")


def test_exports_round_trip(tiny: Path, cache_dir: Path, tmp_path: Path) -> None:
    g = KnowledgeBase.load(tiny, cache_dir=cache_dir).graph
    data = json.loads(export_json(g))
    back = nx.node_link_graph(data, edges="links")
    assert back.number_of_edges() == g.number_of_edges()
    out = tmp_path / "kb.graphml"
    export_graphml(g, out)
    read = nx.read_graphml(out)
    assert read.number_of_nodes() == g.number_of_nodes()


def test_sources_and_objectless_facts_come_back_from_the_cache(tiny: Path, cache_dir: Path) -> None:
    (tiny / "corpus" / "c.txt").write_text(
        "Take the banana out of the bowl.\nWait a moment.\n", encoding="utf-8"
    )
    built = KnowledgeBase.load(tiny, cache_dir=cache_dir)
    warm = KnowledgeBase.load(tiny, cache_dir=cache_dir)
    assert warm.report.origin is Origin.CACHED
    got = [(f.primitive, f.object, f.target, f.source, f.where) for f in warm.facts]
    assert got == [(f.primitive, f.object, f.target, f.source, f.where) for f in built.facts]
    assert ("pick", "banana", None, "bowl") in {g[:4] for g in got}
    assert ("idle", None, None, None) in {g[:4] for g in got}
