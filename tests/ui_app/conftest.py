"""Fixtures for the Streamlit app tests: a seeded KB the app is pointed at, and a
way to open one of its pages in :class:`~streamlit.testing.v1.AppTest`."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

import pytest
from streamlit.testing.v1 import AppTest

from kb.store import KnowledgeBase

APP = Path(__file__).resolve().parents[2] / "ui" / "app" / "main.py"
TIMEOUT = 60


def _seed(kb: KnowledgeBase, framework: str = "demo") -> None:
    """``a`` attacks ``b``; ``c`` stands alone; ``r`` is a learner rule ``p, q → cup``.

    Grounded: ``a``, ``c``, ``r`` in, ``b`` out."""
    with kb.transaction(actor="seed", source="expert", note="seed") as tx:
        for name in ("a", "b", "c"):
            tx.add_argument(framework, name, label=f"claim {name}")
        tx.add_argument(framework, "r", premises=("p", "q"), conclusion="cup", source="learner")
        tx.add_relation(framework, "attack", "a", "b")


@pytest.fixture
def app_kb(kb_url: str, monkeypatch: pytest.MonkeyPatch) -> Iterator[KnowledgeBase]:
    """A seeded KB at ``$SEEWHY_KB``, so the app opens it."""
    monkeypatch.setenv("SEEWHY_KB", kb_url)
    store = KnowledgeBase(kb_url)
    _seed(store)
    yield store
    store.close()


@pytest.fixture(scope="module")
def seeded_kb_url(tmp_path_factory: pytest.TempPathFactory) -> str:
    """The URL of a seeded KB shared by one test module."""
    url = f"sqlite:///{tmp_path_factory.mktemp('kb') / 'kb.db'}"
    with KnowledgeBase(url) as kb:
        _seed(kb)
    return url


@pytest.fixture
def open_page(app_kb: KnowledgeBase) -> Callable[..., AppTest]:
    """Open ``views/<name>.py`` of the app on ``app_kb`` in a fresh session, with
    ``state`` in its session state."""

    def open_(name: str, state: Mapping[str, Any] | None = None) -> AppTest:
        at = AppTest.from_file(str(APP), default_timeout=TIMEOUT)
        for key, value in (state or {}).items():
            at.session_state[key] = value
        at.run()
        at.switch_page(f"views/{name}.py").run()
        assert not at.exception, at.exception
        return at

    return open_
