"""P(o | a) and P(target | a, object) on a tiny corpus: smoothing, back-off, explanations, errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from kb.api import KnowledgeBase, Role
from kb.errors import InputError


@pytest.fixture
def kb(tiny: Path, cache_dir: Path) -> KnowledgeBase:
    return KnowledgeBase.load(tiny, cache_dir=cache_dir)


def test_pick_ranks_the_picked_object_first_and_sums_to_one(kb: KnowledgeBase) -> None:
    r = kb.rank("pick", ["plate", "banana"])
    assert r.action == "pick" and r.role is Role.OBJECT and r.given is None
    assert [e.object for e in r.entries] == ["banana", "plate"]
    assert sum(e.p for e in r.entries) == pytest.approx(1.0)
    top = r.entries[0]
    assert top.count == 1 and top.backoff is None
    assert any("a.txt:2" in ex and "Pick up the banana" in ex for ex in top.examples)


def test_place_primary_role_is_the_destination(kb: KnowledgeBase) -> None:
    r = kb.rank("place", ["banana", "plastic-box"])
    assert r.role is Role.TARGET
    assert r.entries[0].object == "plastic-box"


def test_given_ranks_the_destination_of_that_object(kb: KnowledgeBase) -> None:
    r = kb.rank("place", ["plastic-box", "banana", "plate"], given="banana")
    assert r.role is Role.TARGET and r.given == "banana"
    assert r.entries[0].object == "plastic-box" and r.entries[0].count == 1
    assert "place banana → plastic-box" in r.entries[0].why
    assert sum(e.p for e in r.entries) == pytest.approx(1.0)
    tilt = kb.rank("tilt", ["paper-box", "blue-bottle"], given="blue-bottle")
    assert tilt.entries[0].object == "paper-box"


def test_given_is_never_its_own_destination(kb: KnowledgeBase) -> None:
    r = kb.rank("place", ["banana", "plastic-box", "plate"], given="bananas")
    assert r.given == "banana"
    assert sorted(e.object for e in r.entries) == ["plastic-box", "plate"]
    assert sum(e.p for e in r.entries) == pytest.approx(1.0)
    # without --given the same object is a candidate as usual
    assert "banana" in {e.object for e in kb.rank("place", ["banana", "plate"]).entries}


def test_unnamed_catalog_object_backs_off_to_its_category(kb: KnowledgeBase) -> None:
    r = kb.rank("pick", ["plate", "mango"])
    mango = r.entries[0]
    assert mango.object == "mango" and mango.count == 0
    assert mango.backoff == "category fruit" and "back-off" in mango.why
    g = kb.rank("place", ["mango", "bowl"], given="mango")
    assert g.entries[0].object == "bowl"
    assert g.entries[0].backoff == "category fruit"


def test_unknown_names_are_kept_with_a_floor_never_a_crash(kb: KnowledgeBase) -> None:
    r = kb.rank("pick", ["unicorn", "banana", "dragon"])
    assert [e.object for e in r.entries] == ["banana", "dragon", "unicorn"]  # ties by name
    assert r.entries[1].p == pytest.approx(r.entries[2].p)
    assert "not in the catalog" in r.entries[2].why
    assert sum(e.p for e in r.entries) == pytest.approx(1.0)
    assert kb.rank("place", ["unicorn", "bowl"], given="dragon").entries[0].object == "bowl"


def test_names_are_canonicalised_and_deduplicated(kb: KnowledgeBase) -> None:
    r = kb.rank("PICK", ["Plastic Box", "bananas", "banana"])
    assert sorted(e.object for e in r.entries) == ["banana", "plastic-box"]


@pytest.mark.parametrize(
    "action, objects, given, code",
    [
        ("fly", ["banana"], None, "E401"),
        ("idle", ["banana"], None, "E401"),
        ("pick", [], None, "E402"),
        ("pick", ["", " "], None, "E402"),
        ("pick", ["banana"], "plate", "E403"),
        ("rotate", ["banana"], "plate", "E403"),
        ("place", ["banana"], "banana", "E408"),
        ("push", ["Bananas", "banana"], "banana", "E408"),
    ],
)
def test_bad_queries_are_input_errors(
    kb: KnowledgeBase, action: str, objects: list[str], given: str | None, code: str
) -> None:
    with pytest.raises(InputError) as info:
        kb.rank(action, objects, given)
    assert info.value.code == code and info.value.exit_code == 2 and info.value.hint
