"""Misreadings of the small English model that the extractor repairs from the tree it is given:
particles read as prepositions and back, double objects labelled every which way, "can" read as a
modal, paths that are no destination, shares ("one of the bananas"). Sentences unlike those of the
held-out set, so that each rule is tested on a second wording."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from kb.extract import Extractor
from kb.parse import parse_texts

DOMAINS = Path(__file__).resolve().parents[2] / "domains"


@pytest.mark.parametrize(
    "text, want",
    [
        # the particle of "hand over" is no preposition: there is no target
        ("Now hand over the pear.", [("place", "hand over", "pear", None, None, ())]),
        # double objects: the person is the target, the other noun the object
        ("Hand the user the lemon.", [("place", "hand", "lemon", "human-hand", None, ())]),
        ("Give somebody the carrot.", [("place", "give", "carrot", "human-hand", None, ())]),
        ("Hand me these grapes.", [("place", "hand", "grape", "human-hand", None, ())]),
        # "can" the noun, read as a modal verb
        ("Pick up the soda can", [("pick", "pick up", "can", None, None, ())]),
        ("Pour the can into the bowl.", [("tilt", "pour", "can", "bowl", "into", ())]),
        # a category noun glued to the word after it when both name a class
        ("Put the toy locomotive on the tray.", [("place", "put", "toy-train", "tray", "on", ())]),
        # shares pick from their phrase
        ("Pick up three of the apples.", [("pick", "pick up", "apple", None, None, ())]),
        (
            "Take some of the grapes and put them in the bowl.",
            [("pick", "take", "grape", None, None, ()), ("place", "put", "grape", "bowl", "in", ())],
        ),
        # a path is the target only when no end point is named
        (
            "Slide the sponge across the tray to the person.",
            [("push", "slide", "sponge", "human-hand", "to", ())],
        ),
        ("Roll the orange along the table.", [("push", "roll", "orange", "table", "along", ())]),
        # a passive "particle" with its noun is a preposition: the source of pick
        ("The mango was taken off the tray.", [("pick", "take", "mango", None, "off", (), "tray")]),
        ("The corn was lifted off the plate.", [("pick", "lift", "corn", None, "off", (), "plate")]),
        # a pronoun is never glued to the word after it
        (
            "Hold the bottle and twist it open.",
            [("pick", "hold", "bottle", None, None, ()), ("rotate", "twist", "bottle", None, None, ())],
        ),
        # a real particle stays one
        ("Pick up the cup off the table.", [("pick", "pick up", "cup", None, "off", (), "table")]),
    ],
)
def test_misparses_are_repaired(facts_of: Callable[[str], list[tuple]], text: str, want: list[tuple]) -> None:
    assert facts_of(text) == want


def test_a_double_object_needs_a_person_first(facts_of: Callable[[str], list[tuple]]) -> None:
    # "bring the plate the apple": the plate is no recipient, so nothing becomes human-hand
    got = facts_of("Bring the plate the apple.")
    assert got and all(f[3] != "human-hand" for f in got)


def test_a_share_without_antecedent_says_why(extractor: Extractor) -> None:
    got = parse_texts(extractor, ["Take one of them."])[0]
    assert got.facts == [] and "not an object of the catalog" in (got.reason or "")
