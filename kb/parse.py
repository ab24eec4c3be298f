"""Sentences → facts: one `nlp.pipe` pass, then a second parse only for the sentences the small
model misread (an imperative verb tagged as a noun: "Grab banana" → "You grab banana")."""

from __future__ import annotations

from collections.abc import Sequence

from kb.errors import Location
from kb.extract import Extractor
from kb.facts import Fact, SentenceFacts
from kb.nlp import BATCH_SIZE, load_nlp

EMPTY = "empty sentence"


def parse_texts(
    extractor: Extractor,
    texts: Sequence[str],
    sources: Sequence[Location | None] | None = None,
    retry: bool = True,
) -> list[SentenceFacts]:
    """Facts for every text, in order; a text without facts carries the reason.

    `retry=False` skips the second parse of misread imperatives (to measure what it buys)."""
    nlp = load_nlp()
    locs = list(sources) if sources is not None else [None] * len(texts)
    out: list[SentenceFacts] = []
    retry_at: list[int] = []
    retry_texts: list[str] = []
    for i, doc in enumerate(nlp.pipe(texts, batch_size=BATCH_SIZE)):
        got = extractor.extract(doc)
        reason = got.reason if texts[i].strip() else EMPTY
        out.append(SentenceFacts(texts[i], _located(got.facts, locs[i]), reason, locs[i]))
        if retry and got.initial_verb_missed:
            again = extractor.retry_text(list(doc))
            if again is not None:
                retry_at.append(i)
                retry_texts.append(again)
    for i, doc in zip(retry_at, nlp.pipe(retry_texts, batch_size=BATCH_SIZE), strict=True):
        got = extractor.extract(doc)
        # Better: more facts, or as many and now the opening verb is read as one ("Twist open ...").
        if got.facts and (len(got.facts), not got.initial_verb_missed) > (len(out[i].facts), False):
            out[i] = SentenceFacts(texts[i], _located(got.facts, locs[i]), None, locs[i], retried=True)
    return out


def _located(facts: list[Fact], loc: Location | None) -> list[Fact]:
    if loc is None:
        return facts
    return [Fact(f.primitive, f.verb, f.object, f.target, f.preposition, f.attributes, loc) for f in facts]
