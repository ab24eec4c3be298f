"""The plain types that sentences become: a `Fact` per verb and object, grouped per sentence."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from kb.errors import Location


@dataclass(frozen=True)
class Fact:
    """One action a sentence describes: `pick up the pear` → Fact("pick", "pick up", "pear", ...)."""

    primitive: str  # one of kb.lexicon.PRIMITIVES
    verb: str  # the lexicon entry that matched ("pick up", "grab")
    object: str | None  # a catalog class or category name; None for idle and move
    target: str | None  # only ever a destination: where place/push/tilt send the object, a move goes
    preposition: str | None  # the target's preposition ("into"), else the source's ("from")
    attributes: tuple[str, ...] = ()  # the object's adjectives that are not part of its name
    source: str | None = None  # where the object comes from ("out of the box" -> box)
    where: Location | None = field(default=None, compare=False)  # the corpus line it was read from

    def to_json(self) -> dict[str, Any]:
        """The public shape of DESIGN.md (`mimic kb parse --json`)."""
        return {
            "primitive": self.primitive,
            "verb": self.verb,
            "object": self.object,
            "target": self.target,
            "source": self.source,
            "preposition": self.preposition,
            "attributes": list(self.attributes),
        }


@dataclass
class SentenceFacts:
    """A sentence and its facts; `reason` says why there are none."""

    text: str
    facts: list[Fact]
    reason: str | None = None
    source: Location | None = None
    retried: bool = False  # re-parsed with a subject ("You grab banana") after a misparse

    def to_json(self) -> dict[str, Any]:
        return {"text": self.text, "facts": [f.to_json() for f in self.facts]}
