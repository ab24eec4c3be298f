"""Fixtures of the kb tests: a private cache folder for every test, and small domains in tmp dirs."""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path

import pytest

from kb.catalog import load_catalog
from kb.extract import Extractor
from kb.lexicon import load_lexicon
from kb.parse import parse_texts

ROOT = Path(__file__).resolve().parents[2]
DOMAINS = ROOT / "domains"

TINY_A = """# tiny corpus, file a
Pick up the banana.
Grab the apple and put it on the plate.
Put the banana into the plastic box.
Drop the grapes into the bowl.
The sky is blue.
"""
TINY_B = """Pour the blue bottle into the paper box.
Unscrew the cap of the blue bottle.
Give the grape to the person.
Push the croissant across the table.
"""


@pytest.fixture(autouse=True)
def cache_dir(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> Path:
    folder = tmp_path_factory.mktemp("mimic-cache")
    monkeypatch.setenv("MIMIC_CACHE_DIR", str(folder))
    return folder


@pytest.fixture
def tiny(tmp_path: Path) -> Path:
    """A domains folder with the real catalog and lexicon and a 9-sentence corpus in two files."""
    root = tmp_path / "domains"
    (root / "corpus").mkdir(parents=True)
    shutil.copy(DOMAINS / "objects.yaml", root / "objects.yaml")
    shutil.copy(DOMAINS / "lexicon.yaml", root / "lexicon.yaml")
    (root / "corpus" / "a.txt").write_text(TINY_A, encoding="utf-8")
    (root / "corpus" / "b.txt").write_text(TINY_B, encoding="utf-8")
    return root


@pytest.fixture(scope="session")
def extractor() -> Extractor:
    """The extractor over the bundled catalog and lexicon (spaCy loads once per worker)."""
    return Extractor(load_catalog(DOMAINS / "objects.yaml"), load_lexicon(DOMAINS / "lexicon.yaml"))


@pytest.fixture(scope="session")
def facts_of(extractor: Extractor) -> Callable[[str], list[tuple]]:
    """A sentence's facts as (primitive, verb, object, target, preposition, attributes) tuples, with
    the source appended when a fact has one ("... off the tray")."""

    def facts(text: str) -> list[tuple]:
        got = parse_texts(extractor, [text])[0]
        return [
            (
                f.primitive,
                f.verb,
                f.object,
                f.target,
                f.preposition,
                f.attributes,
                *((f.source,) if f.source else ()),
            )
            for f in got.facts
        ]

    return facts
