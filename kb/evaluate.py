"""Fact-extraction accuracy on a held-out set: sentences with exactly the facts they must yield.

The set is a YAML file (`sentences: [{text, facts: [{primitive, verb, object, target, source,
preposition, attributes}]}]`); a sentence counts as right only when its facts equal the expected
ones, in order.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from kb.facts import Fact, SentenceFacts
from kb.messages import source_error
from kb.yamlio import load_yaml

FIELDS = ("primitive", "verb", "object", "target", "source", "preposition", "attributes")


@dataclass(frozen=True)
class Case:
    text: str
    facts: tuple[Fact, ...]


@dataclass(frozen=True)
class Miss:
    case: Case
    got: SentenceFacts


@dataclass(frozen=True)
class EvalReport:
    total: int
    correct: int
    misses: list[Miss]
    retried: int  # sentences that needed the second parse

    @property
    def accuracy(self) -> float:
        return self.correct / self.total if self.total else 0.0


def load_cases(path: Path | str) -> list[Case]:
    doc = load_yaml(path)
    items = doc.data.get("sentences") if isinstance(doc.data, dict) else None
    if not isinstance(items, list):
        raise source_error(
            doc.where(),
            "E204",
            what="the held-out set",
            want="a mapping with `sentences:`",
            got=type(doc.data).__name__,
            hint="write `sentences: [{text: ..., facts: [...]}]`",
        )
    cases = []
    for i, item in enumerate(items):
        if not isinstance(item, dict) or not isinstance(item.get("text"), str):
            raise source_error(
                doc.where("sentences", i),
                "E204",
                what="a held-out entry",
                want="{text: str, facts: [...]}",
                got=item,
                hint="give `text:` and `facts:`",
            )
        facts = []
        for j, f in enumerate(item.get("facts") or []):
            unknown = set(f) - set(FIELDS) if isinstance(f, dict) else {"?"}
            if unknown or "primitive" not in f or "verb" not in f:
                raise source_error(
                    doc.where("sentences", i, "facts", j),
                    "E204",
                    what="an expected fact",
                    want="a mapping with primitive and verb",
                    got=f,
                    hint="fields: " + ", ".join(FIELDS),
                )
            facts.append(
                Fact(
                    f["primitive"],
                    f["verb"],
                    f.get("object"),
                    f.get("target"),
                    f.get("preposition"),
                    tuple(f.get("attributes") or ()),
                    source=f.get("source"),
                )
            )
        cases.append(Case(item["text"], tuple(facts)))
    return cases


def evaluate(parsed: list[SentenceFacts], cases: list[Case]) -> EvalReport:
    misses = [Miss(c, p) for c, p in zip(cases, parsed, strict=True) if tuple(p.facts) != c.facts]
    return EvalReport(len(cases), len(cases) - len(misses), misses, sum(1 for p in parsed if p.retried))
