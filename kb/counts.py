"""The counts that queries read: how often each action meets each object in each role.

Built once from the facts (and cached with the graph); plain dicts so that a query costs a few
lookups. The primary role of each primitive (DESIGN.md) decides which slot of a fact is counted.
"""

from __future__ import annotations

from collections import Counter, defaultdict
from collections.abc import Iterable
from dataclasses import dataclass, field

from kb.facts import Fact, SentenceFacts

MAX_EXAMPLES = 3  # sentences kept per count, for `why`; the counts themselves are exact

# Which slot of a fact is the primary role (ranked without --given) of each primitive.
PRIMARY_SLOT = {"pick": "object", "place": "target", "push": "object", "tilt": "object", "rotate": "object"}


@dataclass
class Counts:
    primary: dict[str, Counter[str]] = field(default_factory=lambda: defaultdict(Counter))
    pairs: dict[str, Counter[tuple[str, str]]] = field(default_factory=lambda: defaultdict(Counter))
    targets: dict[str, Counter[str]] = field(default_factory=lambda: defaultdict(Counter))  # second slot
    named: set[str] = field(default_factory=set)  # every name any fact mentions
    examples: dict[tuple[str, ...], list[str]] = field(default_factory=dict)
    n_facts: int = 0

    def add(self, fact: Fact, sentence: str) -> None:
        self.n_facts += 1
        if fact.primitive not in PRIMARY_SLOT:
            return  # idle and move act on no object: no P(o|a) evidence
        where = f"{fact.where}: {sentence}" if fact.where else sentence
        slot = fact.object if PRIMARY_SLOT[fact.primitive] == "object" else fact.target
        for name in (fact.object, fact.target):
            if name is not None:
                self.named.add(name)
        if slot is not None:
            self.primary[fact.primitive][slot] += 1
            self._example((fact.primitive, slot), where)
        if fact.target is not None:
            self.targets[fact.primitive][fact.target] += 1
        if fact.primitive in ("place", "push", "tilt") and fact.object and fact.target:
            self.pairs[fact.primitive][(fact.object, fact.target)] += 1
            self._example((fact.primitive, fact.object, fact.target), where)

    def _example(self, key: tuple[str, ...], where: str) -> None:
        got = self.examples.setdefault(key, [])
        if len(got) < MAX_EXAMPLES and where not in got:
            got.append(where)

    def freeze(self) -> Counts:
        """Plain dicts (no defaultdict), so a lookup never grows them and pickles stay small."""
        self.primary = {k: Counter(v) for k, v in self.primary.items()}
        self.pairs = {k: Counter(v) for k, v in self.pairs.items()}
        self.targets = {k: Counter(v) for k, v in self.targets.items()}
        return self


def count_facts(sentences: Iterable[SentenceFacts]) -> Counts:
    counts = Counts()
    for sent in sentences:
        for fact in sent.facts:
            counts.add(fact, sent.text)
    return counts.freeze()
