"""Shared fixtures: a fresh SQLite KB per test, in a temporary folder."""

from __future__ import annotations

import pytest

from kb.store import KnowledgeBase


@pytest.fixture
def kb_url(tmp_path) -> str:
    return f"sqlite:///{tmp_path / 'kb.db'}"


@pytest.fixture
def kb(kb_url):
    store = KnowledgeBase(kb_url)
    yield store
    store.close()
