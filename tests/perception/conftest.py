"""Paths of the real clouds committed under data/pointclouds/; a KB and a small
dictionary for the tests of saved models."""

from __future__ import annotations

from pathlib import Path

import pytest

from kb.store import KnowledgeBase

DATA = Path(__file__).resolve().parents[2] / "data" / "pointclouds"


@pytest.fixture(scope="session")
def good_dir() -> Path:
    return DATA / "good"


@pytest.fixture(scope="session")
def mosd_dir() -> Path:
    return DATA / "mosd"


@pytest.fixture
def kb(tmp_path):
    """An empty SQLite KB of the test's own."""
    with KnowledgeBase(f"sqlite:///{tmp_path / 'kb.db'}") as store:
        yield store


@pytest.fixture(scope="module")
def dictionary(views):
    """A 30-word dictionary of the spin images of the module's ``views``."""
    from perception.bow import build_dictionary
    from perception.features import view_spin_images

    return build_dictionary([view_spin_images(v.points) for v in views], 30, seed=0)
