"""`KnowledgeBase`: the one object the planner and the command line use.

kb = KnowledgeBase.load(Path("domains"))
kb.rank("pick", ["plastic-box", "banana"]).best.object   # "banana"
kb.rank("place", ["plastic-box", "banana"], given="banana")
kb.parse(["Grab the banana."])[0].facts
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import networkx as nx

from kb import cache
from kb.build import BuildReport, Built, Sources, build, locate
from kb.catalog import Catalog
from kb.counts import Counts
from kb.extract import Extractor
from kb.facts import Fact, SentenceFacts
from kb.lexicon import Lexicon
from kb.rank import RankEntry, Ranking, Role, rank

__all__ = ["KnowledgeBase", "Ranking", "RankEntry", "Role", "Fact", "SentenceFacts"]


class KnowledgeBase:
    def __init__(self, built: Built, report: BuildReport, sources: Sources, cache_dir: Path) -> None:
        self._built = built
        self.report = report
        self.sources = sources
        self.cache_dir = cache_dir
        self._extractor: Extractor | None = None

    @classmethod
    def load(
        cls,
        domains: Path = Path("domains"),
        corpus: Sequence[Path] | Path | None = None,
        cache_dir: Path | None = None,
    ) -> KnowledgeBase:
        """Build the knowledge base from `domains/` (or load it from the cache when unchanged).

        `corpus`: corpus files (or a folder of them); default every `domains/corpus/*.txt`.
        `cache_dir`: default `$MIMIC_CACHE_DIR`, else `~/.cache/mimic`.
        """
        sources = locate(Path(domains), corpus)
        folder = Path(cache_dir) if cache_dir is not None else cache.default_dir()
        built, report = build(sources, folder)
        return cls(built, report, sources, folder)

    @property
    def catalog(self) -> Catalog:
        return self._built.catalog

    @property
    def lexicon(self) -> Lexicon:
        return self._built.lexicon

    @property
    def graph(self) -> nx.MultiDiGraph:
        return self._built.graph

    @property
    def counts(self) -> Counts:
        return self._built.counts

    @property
    def sentences(self) -> dict[str, list[SentenceFacts]]:
        """Every corpus sentence with its facts (or the reason it has none), per file."""
        return self._built.sentences

    @property
    def facts(self) -> list[Fact]:
        return [f for group in self.sentences.values() for s in group for f in s.facts]

    def rank(self, action: str, objects: Sequence[str], given: str | None = None) -> Ranking:
        """P(o | action) over `objects` (primary role), or P(target | action, given)."""
        return rank(self._built.counts, self._built.catalog, action, objects, given)

    def parse(self, sentences: Sequence[str]) -> list[SentenceFacts]:
        """Facts of free sentences (not added to the knowledge base); loads spaCy on first use."""
        from kb.parse import parse_texts

        if self._extractor is None:
            self._extractor = Extractor(self.catalog, self.lexicon)
        return parse_texts(self._extractor, list(sentences))
