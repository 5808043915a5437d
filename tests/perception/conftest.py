"""Paths of the real clouds committed under data/pointclouds/."""

from __future__ import annotations

from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parents[2] / "data" / "pointclouds"


@pytest.fixture(scope="session")
def good_dir() -> Path:
    return DATA / "good"


@pytest.fixture(scope="session")
def mosd_dir() -> Path:
    return DATA / "mosd"
