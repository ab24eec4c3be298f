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
    top = isinstance(doc.data, dict)
    items = doc.data.get("sentences") if top else None
    if not isinstance(items, list):
        raise source_error(
            doc.where("sentences") if top else doc.where(),
            "E204",
            what="the held-out set",
            want="a mapping with a list `sentences:`",
            got=items if top else doc.data,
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
            bad = [k for k in FIELDS[:-1] if f.get(k) is not None and not isinstance(f[k], str)]
            attrs = f.get("attributes") or []
            if bad or not isinstance(attrs, list) or not all(isinstance(a, str) for a in attrs):
                key = bad[0] if bad else "attributes"
                raise source_error(
                    doc.where("sentences", i, "facts", j, key),
                    "E204",
                    what=f"the expected fact's `{key}`",
                    want="a name or null" if bad else "a list of words",
                    got=f.get(key),
                    hint='quote YAML words that read as others: `preposition: "off"`, `"on"`',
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
