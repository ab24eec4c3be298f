from __future__ import annotations

from pathlib import Path

import pytest

from kb.catalog import load_catalog, loads_catalog
from kb.errors import SourceError

DOMAINS = Path(__file__).resolve().parents[2] / "domains"

CLASS = """  {name}:
    aliases: [{aliases}]
    categories: [{cats}]
    graspable: true
    container: false
    pourable: false
    shape: sphere
    size: [0.07, 0.07, 0.07]
    colour: [0.8, 0.1, 0.1]
    mass: 0.15
"""


def catalog_text(*classes: str, categories: str = "  fruit: {}\n") -> str:
    return "version: 1\ncategories:\n" + categories + "classes:\n" + "".join(classes)


def test_bundled_catalog_has_the_papers_objects() -> None:
    cat = load_catalog(DOMAINS / "objects.yaml")
    assert len(cat.classes) >= 28
    for name in [
        "plate",
        "apple",
        "plastic-box",
        "banana",
        "carrot",
        "grape",
        "croissant",
        "black-bottle",
        "blue-bottle",
        "paper-box",
        "ginger",
        "carambola",
        "cake",
        "toy-train",
        "corn",
        "pear",
        "bowl",
        "cup",
        "human-hand",
        "mango",
    ]:
        assert name in cat.classes
    assert cat.classes["mango"].categories == ("fruit",)
    assert cat.classes["blue-bottle"].extra["cap_diameter"] == pytest.approx(0.035)


@pytest.mark.parametrize(
    "phrase, name",
    [
        ("plastic box", "plastic-box"),
        ("Plastic Boxes", "plastic-box"),
        ("PLASTIC-BOX", "plastic-box"),
        ("person", "human-hand"),
        ("human", "human-hand"),
        ("me", "human-hand"),
        ("bananas", "banana"),
        ("tomatoes", "tomato"),
        ("blue bottle", "blue-bottle"),
        ("toy train", "toy-train"),
        ("mangoes", "mango"),
        ("cardboard box", "paper-box"),
    ],
)
def test_resolve_aliases_case_plurals(phrase: str, name: str) -> None:
    cat = load_catalog(DOMAINS / "objects.yaml")
    got = cat.resolve(phrase)
    assert got is not None and got.name == name


def test_resolve_name_falls_back_to_categories_and_unknown_is_none() -> None:
    cat = load_catalog(DOMAINS / "objects.yaml")
    assert cat.resolve("bottle") is None
    assert cat.resolve_name("bottles") == "bottle"
    assert cat.resolve_name("fruit") == "fruit"
    assert cat.resolve_name("knife") is None
    assert cat.ancestors("plastic-box") == ("box", "container")
    assert "mango" in cat.members("fruit") and "plate" not in cat.members("fruit")


def _apple(old: str = "", new: str = "") -> str:
    return CLASS.format(name="apple", aliases="apples", cats="fruit").replace(old, new)


@pytest.mark.parametrize(
    "text, code, line",
    [
        ("- just a list\n", "E101", 1),
        (catalog_text(_apple("cats", "cats").replace("[fruit]", "[veg]")), "E105", 7),
        (catalog_text(_apple("    mass: 0.15\n", "")), "E103", 5),
        (catalog_text(_apple("shape: sphere", "shape: blob")), "E104", 11),
        (catalog_text(_apple("[0.07, 0.07, 0.07]", "[1, 2]")), "E104", 12),
        (catalog_text(_apple("[0.8, 0.1, 0.1]", "[2, 0, 0]")), "E104", 13),
        (catalog_text(_apple("mass: 0.15", "mass: -1")), "E104", 14),
        (catalog_text(_apple("graspable: true", "graspable: 3")), "E104", 8),
        (catalog_text(_apple(), CLASS.format(name="pear", aliases="apples", cats="fruit")), "E106", 16),
        (catalog_text(CLASS.format(name="Apple Pie", aliases="pie", cats="fruit")), "E109", 5),
        (catalog_text(_apple("mass: 0.15", "mass: 0.1\n    weight: 2")), "E108", 15),
        (catalog_text(_apple(), categories="  fruit: {parent: food}\n  food: {parent: fruit}\n"), "E107", 3),
        (catalog_text(_apple(), categories="  fruit: {parent: nothing}\n"), "E105", 3),
        ("classes:\n  apple: [1, 2\n", "E003", 3),
    ],
)
def test_bad_catalog_names_file_line_and_code(text: str, code: str, line: int) -> None:
    with pytest.raises(SourceError) as info:
        loads_catalog(text, "objects.yaml")
    err = info.value
    assert err.code == code
    assert err.location.line == line, err.render()
    assert err.render().startswith(f"objects.yaml:{line}")
    assert err.exit_code == 2 and err.hint


def test_missing_and_binary_catalog_files(tmp_path: Path) -> None:
    with pytest.raises(SourceError) as info:
        load_catalog(tmp_path / "nope.yaml")
    assert info.value.code == "E001"
    binary = tmp_path / "objects.yaml"
    binary.write_bytes(b"\x00\x01\x02")
    with pytest.raises(SourceError) as info:
        load_catalog(binary)
    assert info.value.code == "E002"
