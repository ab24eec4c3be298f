"""Sentence → facts on the bundled catalog and lexicon: every rule of the issue, by example."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from kb.evaluate import evaluate, load_cases
from kb.extract import Extractor
from kb.parse import parse_texts

DOMAINS = Path(__file__).resolve().parents[2] / "domains"
HELDOUT = Path(__file__).with_name("heldout.yaml")
SHAPES = Path(__file__).with_name("heldout_shapes.yaml")  # issue 10's shapes, scored blind first


@pytest.mark.parametrize(
    "text, want",
    [
        # an adjective or compound that forms a class name is folded in
        ("Grab the blue bottle.", [("pick", "grab", "blue-bottle", None, None, ())]),
        ("Pick up the toy train.", [("pick", "pick up", "toy-train", None, None, ())]),
        # a generic noun maps to its category; other adjectives stay as attributes
        ("Lift the bottle.", [("pick", "lift", "bottle", None, None, ())]),
        ("Pick up the white plate.", [("pick", "pick up", "plate", None, None, ("white",))]),
        # parts name their object
        ("Unscrew the cap of the black bottle.", [("rotate", "unscrew", "black-bottle", None, None, ())]),
        # give / hand X to Y is place X with target Y
        ("Give the grape to the person.", [("place", "give", "grape", "human-hand", "to", ())]),
        ("Hand me the banana.", [("place", "hand", "banana", "human-hand", None, ())]),
        # pronouns resolve to the last object of the sentence
        (
            "Pick up the pear and put it in the bowl.",
            [("pick", "pick up", "pear", None, None, ()), ("place", "put", "pear", "bowl", "in", ())],
        ),
        (
            "Grab the grapes and give them to me.",
            [("pick", "grab", "grape", None, None, ()), ("place", "give", "grape", "human-hand", "to", ())],
        ),
        # a target's pronoun skips the fact's own object: no self-loop, the target is null or earlier
        ("Put the banana in it.", [("place", "put", "banana", None, None, ())]),
        (
            "Pick up the banana and put it in it.",
            [("pick", "pick up", "banana", None, None, ()), ("place", "put", "banana", None, None, ())],
        ),
        ("Take the banana out of it.", [("pick", "take", "banana", None, None, ())]),
        (
            "Pick up the banana from the bowl and put it back in it.",
            [
                ("pick", "pick up", "banana", None, "from", (), "bowl"),
                ("place", "put back", "banana", "bowl", "in", ()),
            ],
        ),
        (
            "Grab the apple, then put the banana in it.",
            [("pick", "grab", "apple", None, None, ()), ("place", "put", "banana", "apple", "in", ())],
        ),
        # misparsed imperatives are re-read
        ("Grab banana.", [("pick", "grab", "banana", None, None, ())]),
        ("Place toy train in plastic box.", [("place", "place", "toy-train", "plastic-box", "in", ())]),
        # passives, phrasal verbs split around the object, multi-word prepositions, sources
        (
            "The banana was placed into the plastic box.",
            [("place", "place", "banana", "plastic-box", "into", ())],
        ),
        ("Put the cake down on the tray.", [("place", "put down", "cake", "tray", "on", ())]),
        ("Put the apple on top of the plate.", [("place", "put", "apple", "plate", "on top of", ())]),
        ("Take the carrot out of the bowl.", [("pick", "take", "carrot", None, "out of", (), "bowl")]),
        (
            "Pour the water from the blue bottle into the cup.",
            [("tilt", "pour", "blue-bottle", "cup", "into", ())],
        ),
        ("Move the carrot away.", [("push", "move away", "carrot", None, None, ())]),
        ("Take the cup to the person.", [("place", "take", "cup", "human-hand", "to", ())]),
    ],
)
def test_rules_of_the_issue(facts_of: Callable[[str], list[tuple]], text: str, want: list[tuple]) -> None:
    assert facts_of(text) == want


@pytest.mark.parametrize(
    "text, reason",
    [
        ("", "empty"),
        ("   ", "empty"),
        ("The banana is yellow.", "no verb"),
        ("Eat the apple.", "no verb"),
        ("Pick up the knife.", "not an object of the catalog"),
        ("Don't put the apple in the bowl.", "negated"),
        ("Le chat mange la souris.", "no verb"),
        ("\u00ff\u00fe garbage ### @@@", "no verb"),
        ("x" * 5000, "no verb"),
    ],
)
def test_sentences_without_facts_say_why(extractor: Extractor, text: str, reason: str) -> None:
    got = parse_texts(extractor, [text])[0]
    assert got.facts == [] and got.text == text
    assert got.reason is not None and reason in got.reason


def test_a_huge_line_is_skipped_not_parsed(extractor: Extractor) -> None:
    huge = "Grab the apple. " * 2_000_000  # 32 MB: past spaCy's max_length, which would raise
    got = parse_texts(extractor, ["Grab the pear.", huge, "Drop the pear."])
    assert [len(g.facts) for g in got] == [1, 0, 1]
    assert "longer than" in (got[1].reason or "")


def test_one_result_per_sentence_in_order(extractor: Extractor) -> None:
    texts = ["Grab the apple.", "", "nonsense", "Pour the blue bottle into the cup."]
    got = parse_texts(extractor, texts)
    assert [g.text for g in got] == texts
    assert [len(g.facts) for g in got] == [1, 0, 0, 1]


def test_heldout_accuracy_at_least_95_percent(extractor: Extractor) -> None:
    cases = load_cases(HELDOUT)
    assert len(cases) >= 150
    report = evaluate(parse_texts(extractor, [c.text for c in cases]), cases)
    misses = "\n".join(f"{m.case.text!r}: want {m.case.facts} got {m.got.facts}" for m in report.misses)
    assert report.accuracy >= 0.95, misses


def test_heldout_shapes_at_least_95_percent(extractor: Extractor) -> None:
    cases = load_cases(SHAPES)
    assert len(cases) >= 40
    report = evaluate(parse_texts(extractor, [c.text for c in cases]), cases)
    misses = "\n".join(f"{m.case.text!r}: want {m.case.facts} got {m.got.facts}" for m in report.misses)
    assert report.accuracy >= 0.95, misses


@pytest.mark.parametrize(
    "text, want",
    [
        # idle and move name no object; a move's target is where the hand goes
        ("Wait a moment.", [("idle", "wait", None, None, None, ())]),
        ("Move over to the bowl.", [("move", "move", None, "bowl", "over to", ())]),
        ("Move your hand to the cup.", [("move", "move", None, "cup", "to", ())]),
        # with an object it stays a place; a thing that goes is no move of the hand
        ("Move the pear to the bowl.", [("place", "move", "pear", "bowl", "to", ())]),
        ("The roll goes into the basket.", []),
        ("Go ahead and grab the lemon.", [("pick", "grab", "lemon", None, None, ())]),
        # a target is a destination only; where the thing comes from is its source
        ("Grab the pear from the tray.", [("pick", "grab", "pear", None, "from", (), "tray")]),
        ("Move the pear from the tray to the bowl.", [("place", "move", "pear", "bowl", "to", (), "tray")]),
        # a purpose clause of the same primitive is one act with both roles
        ("Tip the can to pour into the cup.", [("tilt", "tip", "can", "cup", "into", ())]),
        ("Turn the cap to open the blue bottle.", [("rotate", "turn", "blue-bottle", None, None, ())]),
        # of another primitive, two acts, the clause acting on the verb's object
        (
            "Lift the can to pour into the bowl.",
            [("pick", "lift", "can", None, None, ()), ("tilt", "pour", "can", "bowl", "into", ())],
        ),
    ],
)
def test_objectless_sources_and_purposes(
    facts_of: Callable[[str], list[tuple]], text: str, want: list[tuple]
) -> None:
    assert facts_of(text) == want


@pytest.mark.parametrize(
    "text, want",
    [
        (
            "Turn the lid of the black bottle to unscrew it.",
            [("rotate", "turn", "black-bottle", None, None, ())],
        ),
        # a means clause retells the act
        ("Open the black bottle by twisting its cap.", [("rotate", "open", "black-bottle", None, None, ())]),
        # a conjoined verb of the same primitive and roles retells it ...
        ("Grasp the pear and lift it.", [("pick", "grasp", "pear", None, None, ())]),
        ("Twist and open the blue bottle.", [("rotate", "twist", "blue-bottle", None, None, ())]),
        (
            "Twist open the blue bottle and pour it into the cup.",
            [
                ("rotate", "twist open", "blue-bottle", None, None, ()),
                ("tilt", "pour", "blue-bottle", "cup", "into", ()),
            ],
        ),
        # ... unless a word makes it a second act
        (
            "Open the blue bottle, then close it again.",
            [
                ("rotate", "open", "blue-bottle", None, None, ()),
                ("rotate", "close", "blue-bottle", None, None, ()),
            ],
        ),
    ],
)
def test_one_act_is_one_fact(facts_of: Callable[[str], list[tuple]], text: str, want: list[tuple]) -> None:
    assert facts_of(text) == want
