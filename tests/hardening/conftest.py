"""Fixtures of the hardening tests: a small domains folder and a private cache per test."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOMAINS = ROOT / "domains"


@pytest.fixture
def cache_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    folder = tmp_path / "cache"
    monkeypatch.setenv("MIMIC_CACHE_DIR", str(folder))
    return folder


@pytest.fixture
def tiny(tmp_path: Path) -> Path:
    """Domains with the real catalog and lexicon and a three-sentence corpus."""
    root = tmp_path / "domains"
    (root / "corpus").mkdir(parents=True)
    shutil.copy(DOMAINS / "objects.yaml", root / "objects.yaml")
    shutil.copy(DOMAINS / "lexicon.yaml", root / "lexicon.yaml")
    (root / "corpus" / "a.txt").write_text(
        "Pick up the banana.\nPut the banana into the plastic box.\nThe sky is blue.\n", encoding="utf-8"
    )
    return root


@pytest.fixture(scope="session")
def built_cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A cache with the bundled knowledge base built once per session (spaCy parses once)."""
    from kb.api import KnowledgeBase

    folder = tmp_path_factory.mktemp("bundled-cache")
    KnowledgeBase.load(DOMAINS, cache_dir=folder)
    return folder


@pytest.fixture
def cli(built_cache: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]):  # type: ignore[no-untyped-def]
    """Run `mimic ARGS...` in-process: (exit code, stdout, stderr)."""
    from mimic.cli import main

    monkeypatch.setenv("MIMIC_CACHE_DIR", str(built_cache))

    def run(*argv: str) -> tuple[int, str, str]:
        with pytest.raises(SystemExit) as info:
            main(list(argv))
        out, err = capsys.readouterr()
        return int(info.value.code or 0), out, err

    return run
