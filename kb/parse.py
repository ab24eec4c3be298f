"""Sentences → facts: one `nlp.pipe` pass, then a second parse only for the sentences the small
model misread (an imperative verb tagged as a noun: "Grab banana" → "You grab banana")."""

from __future__ import annotations

from collections.abc import Sequence

from kb.errors import Location
from kb.extract import Extractor
from kb.facts import SentenceFacts
from kb.nlp import BATCH_SIZE, load_nlp

EMPTY = "empty sentence"
MAX_CHARS = 10_000  # longer lines are not sentences
TOO_LONG = f"longer than {MAX_CHARS} characters: not one sentence"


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
    retry_at: list[int] = []
    retry_texts: list[str] = []
    # A sentence is a line; one of a megabyte is a pasted file, not an instruction (and spaCy would
    # refuse it past nlp.max_length): it is skipped unparsed, like any line without facts.
    fits = [i for i, t in enumerate(texts) if len(t) <= MAX_CHARS]
    slots: list[SentenceFacts | None] = [
        None if len(t) <= MAX_CHARS else SentenceFacts(t, [], TOO_LONG, locs[i]) for i, t in enumerate(texts)
    ]
    for i, doc in zip(fits, nlp.pipe([texts[i] for i in fits], batch_size=BATCH_SIZE), strict=True):
        got = extractor.extract(doc, locs[i])
        reason = got.reason if texts[i].strip() else EMPTY
        slots[i] = SentenceFacts(texts[i], got.facts, reason, locs[i])
        if retry and got.initial_verb_missed:
            again = extractor.retry_text(list(doc))
            if again is not None:
                retry_at.append(i)
                retry_texts.append(again)
    out = [s for s in slots if s is not None]
    for i, doc in zip(retry_at, nlp.pipe(retry_texts, batch_size=BATCH_SIZE), strict=True):
        got = extractor.extract(doc, locs[i])
        # Better: more facts, or as many and now the opening verb is read as one ("Twist open ...").
        if got.facts and (len(got.facts), not got.initial_verb_missed) > (len(out[i].facts), False):
            out[i] = SentenceFacts(texts[i], got.facts, None, locs[i], retried=True)
    return out
