"""Project-wide test setup: every test gets its own knowledge-base cache, never the user's."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
DOMAINS = REPO / "domains"


@pytest.fixture(autouse=True)
def _isolated_cache(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> None:
    # One cache per test worker: tests stay independent of ~/.cache, and the bundled corpus is
    # parsed once per worker rather than once per test.
    monkeypatch.setenv("MIMIC_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "mimic-cache"))
