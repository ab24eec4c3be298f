"""The cache is data, never code: planted pickles do not run, foreign entries are rebuilt with a warning."""

from __future__ import annotations

import json
import pickle
from pathlib import Path

import pytest

from kb import cache
from kb.api import KnowledgeBase
from kb.build import Origin


class _Payload:
    """Unpickling this creates a file: the proof that a pickle would have run code."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self) -> tuple[object, tuple[str]]:
        return (exec, (f"open({str(self.marker)!r}, 'w').close()",))


def _entries(folder: Path) -> list[Path]:
    return sorted(p for p in folder.rglob("*.json"))


def test_a_planted_pickle_under_the_cache_names_does_not_run(
    tiny: Path, cache_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    KnowledgeBase.load(tiny, cache_dir=cache_dir)
    marker = tmp_path / "pwned"
    payload = pickle.dumps(_Payload(marker))
    probe = tmp_path / "probe"
    pickle.loads(pickle.dumps(_Payload(probe)))  # the payload is live: unpickled, it writes its file
    assert probe.exists()
    entries = _entries(cache_dir)
    assert len(entries) == 2  # the built knowledge base and the one file's facts
    for entry in entries:
        entry.write_bytes(payload)
    (cache_dir / "kb-0123456789abcdef01234567.pkl").write_bytes(payload)  # the old format's names
    (cache_dir / "facts" / "0123456789abcdef01234567.pkl").write_bytes(payload)
    capsys.readouterr()
    kb = KnowledgeBase.load(tiny, cache_dir=cache_dir)
    assert not marker.exists()
    assert kb.report.origin is Origin.BUILT and len(kb.facts) == 2
    err = capsys.readouterr().err
    assert err.count("warning: ignoring cache entry") == 2 and "rebuilding it" in err
    assert not list(cache_dir.rglob("*.pkl"))  # stale pickles are removed, never read
    again = KnowledgeBase.load(tiny, cache_dir=cache_dir)  # the rebuilt entries are good JSON
    assert again.report.origin is Origin.CACHED and not marker.exists()


@pytest.mark.parametrize(
    "content",
    [
        b"",
        b"not json at all",
        b"\xff\xfe\x00garbage",
        b"[1, 2, 3]",
        b'{"format": "kb-cache-1", "kind": "build", "data": {}}',
        b'{"format": "FORMAT", "kind": "facts", "data": {}}',
        b'{"format": "FORMAT", "kind": "build", "data": [1, 2]}',
        b'{"format": "FORMAT", "kind": "build", "data": {"key": 3}}',
        b"[" * 100_000,
    ],
    ids=["empty", "text", "binary", "list", "old-format", "wrong-kind", "wrong-type", "partial", "deep"],
)
def test_a_foreign_or_wrong_type_entry_is_a_warned_miss(
    tiny: Path, cache_dir: Path, content: bytes, capsys: pytest.CaptureFixture[str]
) -> None:
    first = KnowledgeBase.load(tiny, cache_dir=cache_dir)
    (built,) = cache_dir.glob("kb-*.json")
    built.write_bytes(content.replace(b"FORMAT", cache.FORMAT.encode()))
    capsys.readouterr()
    kb = KnowledgeBase.load(tiny, cache_dir=cache_dir)
    assert kb.report.origin is Origin.BUILT  # the facts still come from their own entry
    assert [f.to_json() for f in kb.facts] == [f.to_json() for f in first.facts]
    assert f"warning: ignoring cache entry {built}" in capsys.readouterr().err


def test_a_wrong_type_facts_entry_is_reparsed(
    tiny: Path, cache_dir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    KnowledgeBase.load(tiny, cache_dir=cache_dir)
    for built in cache_dir.glob("kb-*.json"):
        built.unlink()
    (facts,) = (cache_dir / "facts").glob("*.json")
    doc = json.loads(facts.read_text(encoding="utf-8"))
    doc["data"]["rows"][0][1] = [["pick", "pick up", 7, None, None, [], None]]  # an object that is a number
    facts.write_text(json.dumps(doc), encoding="utf-8")
    kb = KnowledgeBase.load(tiny, cache_dir=cache_dir)
    assert {Path(f.path).name: f.origin for f in kb.report.files} == {"a.txt": Origin.BUILT}
    assert kb.facts[0].object == "banana"
    assert "ignoring cache entry" in capsys.readouterr().err


def test_the_json_cache_round_trips_what_queries_read(tiny: Path, cache_dir: Path) -> None:
    built = KnowledgeBase.load(tiny, cache_dir=cache_dir)
    warm = KnowledgeBase.load(tiny, cache_dir=cache_dir)
    assert warm.report.origin is Origin.CACHED
    assert warm.catalog.classes == built.catalog.classes and warm.lexicon == built.lexicon
    assert warm.counts.primary == built.counts.primary and warm.counts.pairs == built.counts.pairs
    assert warm.counts.examples == built.counts.examples
    assert sorted(warm.graph.edges(keys=True, data=True)) == sorted(built.graph.edges(keys=True, data=True))
    assert warm.sentences == built.sentences
    for a, b in zip(warm.facts, built.facts, strict=True):
        assert a.source == b.source
    r1, r2 = (
        built.rank("place", ["plastic-box", "plate"], "banana"),
        warm.rank("place", ["plastic-box", "plate"], "banana"),
    )
    assert r1 == r2


def test_a_cache_folder_that_is_a_file_warns_once(
    tiny: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    blocker = tmp_path / "cache-is-a-file"
    blocker.write_text("x", encoding="utf-8")
    kb = KnowledgeBase.load(tiny, cache_dir=blocker)
    assert len(kb.facts) == 2
    err = capsys.readouterr().err
    assert err.count("warning: cannot write the cache") == 1 and str(blocker) in err
