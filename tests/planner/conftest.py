"""Fixtures of the planner tests: the real knowledge base (built once per session into a private
cache), the shipped domain, and every paper task."""

from __future__ import annotations

from pathlib import Path

import pytest

from kb.api import KnowledgeBase
from planner.domain import Domain, load_domain

ROOT = Path(__file__).resolve().parents[2]
DOMAINS = ROOT / "domains"
DOMAIN_FILE = DOMAINS / "manipulation.pddl"


@pytest.fixture(scope="session")
def kb_cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("planner-kb-cache")


@pytest.fixture(scope="session")
def kb(kb_cache: Path) -> KnowledgeBase:
    return KnowledgeBase.load(DOMAINS, None, kb_cache)


@pytest.fixture(scope="session")
def domain() -> Domain:
    return load_domain(DOMAIN_FILE)
