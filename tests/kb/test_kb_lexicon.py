from __future__ import annotations

from pathlib import Path

import pytest

from kb.errors import SourceError
from kb.lexicon import load_lexicon, loads_lexicon

DOMAINS = Path(__file__).resolve().parents[2] / "domains"


def test_bundled_lexicon_covers_the_issue_verbs() -> None:
    lex = load_lexicon(DOMAINS / "lexicon.yaml")
    want = {
        "pick up": "pick",
        "put down": "place",
        "grab": "pick",
        "grasp": "pick",
        "take": "pick",
        "drop": "place",
        "set": "place",
        "pour": "tilt",
        "tip": "tilt",
        "unscrew": "rotate",
        "twist": "rotate",
        "shove": "push",
        "slide": "push",
        "hand": "place",
        "give": "place",
        "deliver": "place",
    }
    for verb, prim in want.items():
        assert lex.verbs[verb] == prim, verb
    assert "on" in lex.destination_prepositions and "off" in lex.source_prepositions
    assert lex.primitive("move", "away") == ("push", "move away")
    assert lex.primitive("move", None) == ("place", "move")
    assert lex.primitive("pick", "sideways") == ("pick", "pick")


@pytest.mark.parametrize(
    "text, code, line",
    [
        ("verbs: [grab]\n", "E201", 1),
        ("verbs:\n  fly: [soar]\n", "E202", 2),
        ("verbs:\n  pick: [grab]\n  place: [grab]\n", "E203", 3),
        ("verbs:\n  pick: [pick it up now]\n", "E205", 2),
        ("verbs:\n  pick: grab\n", "E204", 2),
        ("verbs:\n  pick: [grab]\nwith_destination:\n  carry: place\n", "E206", 4),
        ("verbs:\n  pick: [grab]\nsource_prepositions: [from, off]\n", "E204", 3),  # YAML 1.1: off is false
        ("verbs:\n  pick: [grab]\nsource_object: [fly]\n", "E202", 3),
        # idle and move may have verbs; without_object names a verb and an object-less primitive
        ("verbs:\n  place: [move]\nwithout_object:\n  move: pick\n", "E202", 4),
        ("verbs:\n  place: [move]\nwithout_object:\n  go: move\n", "E206", 4),
        ("verbs:\n  place: [move]\nwithout_object: [move]\n", "E204", 3),
        ("verbs:\n  place: [move]\neffector_nouns: arm\n", "E204", 3),
    ],
)
def test_bad_lexicon_names_file_line_and_code(text: str, code: str, line: int) -> None:
    with pytest.raises(SourceError) as info:
        loads_lexicon(text, "lexicon.yaml")
    assert info.value.code == code
    assert info.value.location.line == line, info.value.render()
    assert info.value.exit_code == 2
