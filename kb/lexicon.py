"""The lexicon (domains/lexicon.yaml): verbs and phrasal verbs → primitives, and the small words
(prepositions, part and quantity nouns, pronouns) the fact extractor reads sentences with."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from kb.messages import source_error
from kb.yamlio import YamlDoc, load_yaml, loads_yaml

# The primitives that act on objects, so that a sentence and a query can name them.
OBJECT_PRIMITIVES = ("pick", "place", "push", "tilt", "rotate")
# All seven (DESIGN.md): idle and move name no object, a move may name where the hand goes.
OBJECTLESS = ("idle", "move")
PRIMITIVES = (*OBJECTLESS, *OBJECT_PRIMITIVES)
# Those with a second role (the destination) besides the object acted on.
TWO_ROLE = ("place", "push", "tilt")


@dataclass(frozen=True)
class Lexicon:
    verbs: dict[str, str]  # "pick up" / "grab" -> primitive
    with_destination: dict[str, str]  # verb -> primitive it means when a destination is named
    without_object: dict[str, str]  # verb -> primitive it means with no object ("move to the bowl")
    source_object: frozenset[str]  # primitives whose vessel may follow a source preposition
    destination_prepositions: frozenset[str]
    source_prepositions: frozenset[str]
    part_nouns: frozenset[str]
    quantity_nouns: frozenset[str]
    pronouns: frozenset[str]
    effector_nouns: frozenset[str] = frozenset()  # "move your arm": the demonstrator's own hand
    path: Path | str = "<lexicon>"

    @property
    def base_verbs(self) -> frozenset[str]:
        """First words of every entry: what a token's lemma must be to open a verb."""
        return frozenset(v.split()[0] for v in self.verbs)

    def primitive(self, verb: str, particle: str | None) -> tuple[str, str] | None:
        """(primitive, verb as written in the lexicon) for a verb and its particle, phrasal first."""
        if particle:
            phrasal = f"{verb} {particle}"
            if phrasal in self.verbs:
                return self.verbs[phrasal], phrasal
        if verb in self.verbs:
            return self.verbs[verb], verb
        return None


def load_lexicon(path: Path | str) -> Lexicon:
    return lexicon_from_doc(load_yaml(path))


def loads_lexicon(text: str, path: Path | str = "<lexicon>") -> Lexicon:
    return lexicon_from_doc(loads_yaml(text, path))


def lexicon_from_doc(doc: YamlDoc) -> Lexicon:
    data = doc.data
    if not isinstance(data, dict) or not isinstance(data.get("verbs"), dict):
        raise source_error(doc.where(), "E201")
    verbs: dict[str, str] = {}
    for prim, entries in data["verbs"].items():
        if prim not in PRIMITIVES:
            raise source_error(doc.where_key("verbs", prim), "E202", name=prim, known=", ".join(PRIMITIVES))
        if not isinstance(entries, list):
            raise source_error(
                doc.where("verbs", prim),
                "E204",
                what=f"verbs of {prim}",
                want="a list of verbs",
                got=entries,
                hint="write `pick: [grab, pick up]`",
            )
        for i, entry in enumerate(entries):
            where = doc.where("verbs", prim, i)
            if not isinstance(entry, str) or not 1 <= len(entry.split()) <= 2:
                raise source_error(where, "E205", verb=entry)
            verb = " ".join(entry.lower().split())
            if verb in verbs and verbs[verb] != prim:
                raise source_error(where, "E203", verb=verb, first=verbs[verb], second=prim)
            verbs[verb] = prim
    return Lexicon(
        verbs=verbs,
        with_destination=_shifts(doc, data, "with_destination", verbs, OBJECT_PRIMITIVES, "take: place"),
        without_object=_shifts(doc, data, "without_object", verbs, OBJECTLESS, "move: move"),
        source_object=frozenset(_words(doc, data, "source_object", allowed=OBJECT_PRIMITIVES)),
        destination_prepositions=frozenset(_words(doc, data, "destination_prepositions")),
        source_prepositions=frozenset(_words(doc, data, "source_prepositions")),
        part_nouns=frozenset(_words(doc, data, "part_nouns")),
        quantity_nouns=frozenset(_words(doc, data, "quantity_nouns")),
        pronouns=frozenset(_words(doc, data, "pronouns")),
        effector_nouns=frozenset(_words(doc, data, "effector_nouns")),
        path=doc.path,
    )


def _shifts(
    doc: YamlDoc,
    data: dict[str, Any],
    key: str,
    verbs: dict[str, str],
    allowed: tuple[str, ...],
    example: str,
) -> dict[str, str]:
    """A `verb: primitive` mapping of lexicon verbs that mean another primitive in some sentences."""
    shifts = data.get(key) or {}
    if not isinstance(shifts, dict):
        raise source_error(
            doc.where(key),
            "E204",
            what=f"`{key}`",
            want="a mapping verb: primitive",
            got=shifts,
            hint=f"write `{example}`",
        )
    for verb, prim in shifts.items():
        if verb not in verbs:
            raise source_error(doc.where_key(key, verb), "E206", verb=verb)
        if prim not in allowed:
            raise source_error(doc.where(key, verb), "E202", name=prim, known=", ".join(allowed))
    return dict(shifts)


def _words(doc: YamlDoc, data: dict[str, Any], key: str, allowed: tuple[str, ...] | None = None) -> list[str]:
    raw = data.get(key) or []
    if not isinstance(raw, list) or not all(isinstance(w, str) and w.strip() for w in raw):
        raise source_error(
            doc.where(key),
            "E204",
            what=f"`{key}`",
            want="a list of words",
            got=raw,
            hint=f"write `{key}: [word, other word]`",
        )
    out = [" ".join(w.lower().split()) for w in raw]
    if allowed is not None:
        for i, word in enumerate(out):
            if word not in allowed:
                raise source_error(doc.where(key, i), "E202", name=word, known=", ".join(allowed))
    return out
