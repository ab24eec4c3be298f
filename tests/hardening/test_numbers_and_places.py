"""Every number a data file gives is finite and within its physical range, and each error stands
at the right line: the catalog's numbers, class names, `classes:` as a list."""

from __future__ import annotations

from pathlib import Path

import pytest

from kb.catalog import loads_catalog
from kb.errors import SourceError

ROOT = Path(__file__).resolve().parents[2]
HEAD = "version: 1\ncategories:\n  fruit: {}\nclasses:\n"


def _cls(**fields: str) -> str:
    base = {
        "categories": "[fruit]",
        "graspable": "true",
        "container": "false",
        "pourable": "false",
        "shape": "sphere",
        "size": "[0.07, 0.07, 0.07]",
        "colour": "[0.8, 0.1, 0.1]",
        "mass": "0.15",
    }
    base.update(fields)
    return HEAD + "  apple:\n" + "".join(f"    {k}: {v}\n" for k, v in base.items())


def _error(text: str) -> SourceError:
    with pytest.raises(SourceError) as err:
        loads_catalog(text, "objects.yaml")
    return err.value


@pytest.mark.parametrize(
    ("field", "value", "col"),
    [
        ("size", "[.inf, 0.07, 0.07]", 12),
        ("size", "[0.07, .nan, 0.07]", 18),
        ("size", "[0.07, 0.07, -0.01]", 24),
        ("size", "[0.07, 0.07, 25.0]", 24),
        ("colour", "[0.8, .nan, 0.1]", 19),
        ("colour", "[0.8, 0.1, 1.5]", 24),
    ],
)
def test_a_bad_element_of_a_triple_is_blamed_where_it_stands(field: str, value: str, col: int) -> None:
    err = _error(_cls(**{field: value}))
    line = {"size": 11, "colour": 12}[field]
    assert (err.code, err.location.line, err.location.col) == ("E104", line, col)
    assert "finite" in err.message or "0..1" in err.message


@pytest.mark.parametrize("value", [".nan", ".inf", "-.inf", "-1", "1e6", "true", "'heavy'"])
def test_a_mass_that_is_not_a_finite_physical_mass_is_refused(value: str) -> None:
    err = _error(_cls(mass=value))
    assert err.code == "E104" and "mass" in err.message and err.location.line == 13


@pytest.mark.parametrize("field", ["cap_diameter", "cap_height", "wall"])
@pytest.mark.parametrize("value", [".nan", ".inf", "0", "-0.01", "5"])
def test_optional_lengths_are_finite_and_positive(field: str, value: str) -> None:
    err = _error(_cls(**{field: value}))
    assert err.code == "E104" and field in err.message and err.location.line == 14


@pytest.mark.parametrize(
    ("fields", "blamed"),
    [
        ({"cap_diameter": "0.09"}, "cap_diameter"),
        ({"cap_height": "0.07"}, "cap_height"),
        ({"wall": "0.04"}, "wall"),
    ],
)
def test_parts_must_fit_their_body(fields: dict[str, str], blamed: str) -> None:
    err = _error(_cls(**fields))
    assert blamed in err.message and "body" in err.message


def test_the_bundled_catalog_passes() -> None:
    from kb.catalog import load_catalog

    assert len(load_catalog(ROOT / "domains" / "objects.yaml").classes) > 20


def test_a_bad_class_name_is_blamed_on_its_own_line() -> None:
    err = _error(HEAD + "  Red_Apple:\n    categories: [fruit]\n")
    assert (err.code, err.location.line, err.location.col) == ("E109", 5, 3)


def test_a_bad_category_name_is_blamed_on_its_own_line() -> None:
    err = _error("version: 1\ncategories:\n  Fruit:\n    parent: null\nclasses: {}\n")
    assert (err.code, err.location.line) == ("E109", 3)


def test_classes_given_as_a_list_is_blamed_on_classes() -> None:
    err = _error("version: 1\ncategories: {}\nclasses:\n  - apple\n  - pear\n")
    assert err.code == "E102" and "`classes`" in err.message and err.location.line == 4


def test_an_infinite_size_is_exit_2_on_the_command_line(tmp_path: Path) -> None:
    import shutil
    import subprocess
    import sys

    domains = tmp_path / "domains"
    shutil.copytree(ROOT / "domains", domains)
    catalog = domains / "objects.yaml"
    text = catalog.read_text(encoding="utf-8")
    catalog.write_text(
        text.replace("size: [0.20, 0.20, 0.02]", "size: [.inf, 0.20, 0.02]", 1), encoding="utf-8"
    )
    argv = ["kb", "stats", "--domains", str(domains), "--cache-dir", str(tmp_path / "c")]
    run = subprocess.run(
        [sys.executable, "-m", "mimic", *argv], capture_output=True, text=True, cwd=ROOT, timeout=120
    )
    assert run.returncode == 2 and f"{catalog}:" in run.stderr and "E104" in run.stderr


def test_an_unknown_primitive_in_the_lexicon_is_blamed_on_its_key() -> None:
    from kb.lexicon import loads_lexicon

    with pytest.raises(SourceError) as err:
        loads_lexicon("verbs:\n  pick:\n    - grab\n  fly:\n    - soar\n", "lexicon.yaml")
    assert (err.value.code, err.value.location.line, err.value.location.col) == ("E202", 4, 3)


def test_a_flat_class_without_parts_is_not_blamed_for_them() -> None:
    # found by the property test: a zero width with no `wall` must not be refused for its wall
    catalog = loads_catalog(_cls(size="[0.0, 0.07, 0.07]"), "objects.yaml")
    assert catalog.classes["apple"].size == (0.0, 0.07, 0.07)
