"""Corpus + catalog + lexicon → facts → counts and graph, through the cache.

`build(...)` is the one place that reads the domain files; everything below it works on text and
parsed values. A corpus line that cannot be read (binary, not UTF-8) is a skipped sentence like
any other without facts: a corpus never stops the build; a broken catalog or lexicon does, with
its `file:line:col`.
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path

import networkx as nx

from kb import cache, codec
from kb.catalog import Catalog, loads_catalog
from kb.corpus import Line, corpus_files, split_lines
from kb.counts import Counts, count_facts
from kb.errors import Location, SourceError
from kb.extract import Extractor
from kb.facts import SentenceFacts
from kb.graph import build_graph
from kb.lexicon import Lexicon, loads_lexicon
from kb.messages import source_error
from kb.nlp import model_id
from kb.yamlio import read_bytes, read_text, text_encoding


class Origin(StrEnum):
    BUILT = "built"  # parsed now
    CACHED = "cached"  # loaded from the cache


@dataclass(frozen=True)
class FileReport:
    path: str
    sentences: int
    facts: int
    skipped: int
    origin: Origin


@dataclass
class Built:
    """Everything a KnowledgeBase holds, as cached (JSON, through kb.codec)."""

    catalog: Catalog
    lexicon: Lexicon
    sentences: dict[str, list[SentenceFacts]]  # per corpus file, in file order
    counts: Counts
    graph: nx.MultiDiGraph
    key: str
    files: list[FileReport] = field(default_factory=list)


def built_to_json(b: Built) -> dict[str, object]:
    return {
        "key": b.key,
        "catalog": codec.catalog_to_json(b.catalog),
        "lexicon": codec.lexicon_to_json(b.lexicon),
        "sentences": [[path, codec.sentences_to_json(group)] for path, group in b.sentences.items()],
        "counts": codec.counts_to_json(b.counts),
        "graph": codec.graph_to_json(b.graph),
        "files": [[f.path, f.sentences, f.facts, f.skipped] for f in b.files],
    }


def built_from_json(raw: object) -> Built:
    data = codec._dict(raw)
    sentences = {}
    for row in codec._list(data["sentences"]):
        path, group = codec._list(row)
        sentences[codec._str(path)] = codec.sentences_from_json(group)
    files = []
    for row in codec._list(data["files"]):
        path, n, facts, skipped = codec._list(row)
        files.append(
            FileReport(codec._str(path), codec._int(n), codec._int(facts), codec._int(skipped), Origin.CACHED)
        )
    return Built(
        codec.catalog_from_json(data["catalog"]),
        codec.lexicon_from_json(data["lexicon"]),
        sentences,
        codec.counts_from_json(data["counts"]),
        codec.graph_from_json(data["graph"]),
        codec._str(data["key"]),
        files,
    )


@dataclass(frozen=True)
class BuildReport:
    origin: Origin  # the whole knowledge base came from the cache, or was (partly) rebuilt
    seconds: float
    files: list[FileReport]
    key: str


@dataclass(frozen=True)
class Sources:
    catalog: Path
    lexicon: Path
    corpus: list[Path]


def locate(domains: Path, corpus: Sequence[Path] | Path | None) -> Sources:
    if not domains.is_dir():
        named = os.environ.get("MIMIC_DOMAINS")
        by = " (named by $MIMIC_DOMAINS)" if named and Path(named) == domains else ""
        what = "is a file, not a folder" if domains.exists() else "does not exist"
        raise SourceError(
            Location(domains),
            f"the domains folder{by} {what}",
            "give --domains DIR, or set MIMIC_DOMAINS to a folder with objects.yaml, lexicon.yaml, corpus/",
            "E406",
        )
    catalog, lexicon = domains / "objects.yaml", domains / "lexicon.yaml"
    for path in (catalog, lexicon):
        if not path.is_file():
            raise source_error(Location(domains), "E406", path=domains, file=path.name)
    if corpus is None:
        files = corpus_files(domains / "corpus")
    elif isinstance(corpus, Path):
        files = corpus_files(corpus) if corpus.is_dir() else [corpus]
    else:
        files = [Path(p) for p in corpus]
        if not files:
            raise source_error(Location(domains / "corpus"), "E301", path=domains / "corpus")
    return Sources(catalog, lexicon, files)


def build(sources: Sources, cache_dir: Path) -> tuple[Built, BuildReport]:
    start = time.perf_counter()
    catalog_bytes = _read_bytes(sources.catalog)
    lexicon_bytes = _read_bytes(sources.lexicon)
    corpus = [(str(p), _read_bytes(p)) for p in sources.corpus]
    model = model_id() + cache.code_version()
    key = cache.digest(
        cache.FORMAT, model, catalog_bytes, lexicon_bytes, *[x for p, b in corpus for x in (p, b)]
    )
    kb_path = cache_dir / f"kb-{key[:24]}.json"
    hit = cache.read(kb_path, "build", built_from_json)
    if hit is not None and hit.key == key:
        files = [FileReport(f.path, f.sentences, f.facts, f.skipped, Origin.CACHED) for f in hit.files]
        return hit, BuildReport(Origin.CACHED, time.perf_counter() - start, files, key)

    catalog = loads_catalog(read_text(sources.catalog), sources.catalog)
    lexicon = loads_lexicon(read_text(sources.lexicon), sources.lexicon)
    extractor = Extractor(catalog, lexicon)
    sentences: dict[str, list[SentenceFacts]] = {}
    origins: dict[str, Origin] = {}
    todo: list[tuple[str, Path, list[Line]]] = []  # files to parse: path, cache entry, lines
    fact_paths: list[Path] = []  # the facts/ entries of this build, for pruning the others
    for path, data in corpus:
        fkey = cache.digest(cache.FORMAT, model, catalog_bytes, lexicon_bytes, path, data)
        fpath = cache_dir / "facts" / f"{fkey[:24]}.json"
        fact_paths.append(fpath)
        parsed = cache.read(fpath, "facts", codec.sentences_from_json)
        if parsed is not None:
            sentences[path], origins[path] = parsed, Origin.CACHED
        else:
            todo.append((path, fpath, corpus_lines(data, path)))
    # Files are parsed together, in groups of about GROUP_LINES lines: one nlp.pipe (and one re-parse)
    # per group instead of per file; the facts are then cached per file again.
    for group in _groups(todo):
        parsed_all = parse_lines(extractor, [ln for _, _, lines in group for ln in lines])
        start_at = 0
        for path, fpath, lines in group:
            parsed = parsed_all[start_at : start_at + len(lines)]
            start_at += len(lines)
            cache.write(fpath, "facts", codec.sentences_to_json(parsed))
            sentences[path], origins[path] = parsed, Origin.BUILT
    sentences = {path: sentences[path] for path, _ in corpus}  # corpus order
    reports = [
        FileReport(
            path,
            len(parsed),
            sum(len(s.facts) for s in parsed),
            sum(1 for s in parsed if not s.facts),
            origins[path],
        )
        for path, parsed in sentences.items()
    ]
    every = [s for group in sentences.values() for s in group]
    built = Built(catalog, lexicon, sentences, count_facts(every), build_graph(catalog, every), key, reports)
    # The manifest first, so that no kept build lacks one (a missing manifest keeps every fact entry).
    cache.save_manifest(kb_path, fact_paths)
    cache.write(kb_path, "build", built_to_json(built))
    cache.prune(cache_dir, cache.KEEP_BUILDS)
    return built, BuildReport(Origin.BUILT, time.perf_counter() - start, reports, key)


GROUP_LINES = 10_000  # lines parsed in one go: big enough to amortise a pipe, small enough for memory


def _groups(todo: list[tuple[str, Path, list[Line]]]) -> list[list[tuple[str, Path, list[Line]]]]:
    groups: list[list[tuple[str, Path, list[Line]]]] = [[]]
    size = 0
    for item in todo:
        if groups[-1] and size + len(item[2]) > GROUP_LINES:
            groups.append([])
            size = 0
        groups[-1].append(item)
        size += len(item[2])
    return [g for g in groups if g]


def _read_bytes(path: Path) -> bytes:
    return read_bytes(path)  # a SourceError for a missing file, a folder, a device or a FIFO


def corpus_lines(data: bytes, path: str) -> list[Line]:
    """Lines of a corpus file; undecodable bytes become U+FFFD and that line is skipped later.

    UTF-8, or UTF-16/32 with a byte-order mark (as `mimic kb add` reads it, so both agree)."""
    encoding = text_encoding(data)
    text = data.decode("utf-8-sig" if encoding == "utf-8" else encoding, errors="replace")
    return split_lines(text, path)


UNREADABLE = "not readable text (binary or not UTF-8)"


def parse_lines(extractor: Extractor, lines: list[Line]) -> list[SentenceFacts]:
    from kb.parse import parse_texts  # spaCy loads only when something must be parsed

    readable = [ln for ln in lines if "\x00" not in ln.text and "\ufffd" not in ln.text]
    parsed = iter(parse_texts(extractor, [ln.text for ln in readable], [ln.location for ln in readable]))
    out = []
    for ln in lines:
        if "\x00" in ln.text or "\ufffd" in ln.text:
            out.append(SentenceFacts(ln.text, [], UNREADABLE, ln.location))
        else:
            out.append(next(parsed))
    return out
