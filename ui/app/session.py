"""What every page shares: the KB (one cached engine per URL), the chosen framework,
the expert's name, and cached snapshots and statuses keyed by revision.

The KB URL is ``$SEEWHY_KB`` (set by ``seewhy ui --kb URL``), else the CLI's
default, so the app and the CLI work on the same knowledge base.  Snapshots and
statuses are cached per ``(url, framework, revision)``: a revision is
immutable, so a cache entry never goes stale, and a write (which makes a new
revision) is seen on the next rerun.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import streamlit as st

from kb.engine import resolve_url
from kb.errors import KBError, StaleRevisionError
from kb.formats import FormatError
from kb.store import KnowledgeBase, default_actor
from reasoning import AF, FrameworkError
from reasoning.explain import Explanation, ExplanationError, explain
from kb.formats.document import ArgumentRecord
from ui.app import graph_view
from ui.app.status import statuses

FRAMEWORK_KEY = "framework"
ACTOR_KEY = "actor"
SELECT_KEY = "select_framework"
SELECTED_KEY = "selected_argument"
"""The argument last tapped on the Graph page; the Why page starts from it."""


def kb_url() -> str:
    """The URL of the KB this app works on."""
    return resolve_url()


@st.cache_resource(show_spinner=False)
def knowledge_base(url: str) -> KnowledgeBase:
    """One :class:`KnowledgeBase` (and so one SQLAlchemy engine and pool) per URL,
    shared by every session of this server."""
    return KnowledgeBase(url)


def kb() -> KnowledgeBase:
    """The app's knowledge base."""
    return knowledge_base(kb_url())


@st.cache_resource(max_entries=32, show_spinner=False)
def _snapshot(url: str, framework: str, revision: int) -> AF:
    return knowledge_base(url).snapshot(framework, at_revision=revision)


def snapshot(framework: str, revision: int) -> AF:
    """The framework's reasoning value at ``revision`` (cached; values are immutable)."""
    return _snapshot(kb_url(), framework, revision)


@st.cache_data(max_entries=64, show_spinner="Computing statuses…")
def _statuses(url: str, framework: str, revision: int, semantics: str) -> dict[str, str]:
    return statuses(_snapshot(url, framework, revision), semantics)


def statuses_at(framework: str, revision: int, semantics: str) -> dict[str, str]:
    """Status of every argument of ``framework`` at ``revision`` under ``semantics``."""
    return _statuses(kb_url(), framework, revision, semantics)


@st.cache_data(max_entries=16, show_spinner=False)
def _records(url: str, framework: str, revision: int) -> dict[str, ArgumentRecord]:
    return {a.name: a for a in knowledge_base(url).arguments(framework, at_revision=revision)}


def records_at(framework: str, revision: int) -> dict[str, ArgumentRecord]:
    """The framework's argument records at ``revision``, by name."""
    return _records(kb_url(), framework, revision)


@st.cache_data(max_entries=16, show_spinner="Laying out the graph…")
def _layout(
    url: str, framework: str, revision: int, focus: str | None, radius: int
) -> dict[str, tuple[float, float]]:
    fw = _snapshot(url, framework, revision)
    nodes = None if focus is None else graph_view.focus_nodes(fw, focus, radius)
    return graph_view.layout(fw, nodes)


def layout_at(
    framework: str, revision: int, focus: str | None, radius: int
) -> dict[str, tuple[float, float]]:
    """Positions of the whole framework, or of the neighbourhood of ``focus``."""
    return _layout(kb_url(), framework, revision, focus, radius)


@st.cache_data(max_entries=64, show_spinner="Explaining…")
def _explanation(
    url: str, framework: str, revision: int, argument: str, semantics: str, mode: str
) -> Explanation:
    return explain(_snapshot(url, framework, revision), argument, semantics, mode)


def explanation_at(
    framework: str, revision: int, argument: str, semantics: str, mode: str
) -> Explanation:
    """Why ``argument`` is (not) accepted at ``revision`` (see :func:`reasoning.explain`)."""
    return _explanation(kb_url(), framework, revision, argument, semantics, mode)


def sidebar() -> None:
    """The controls every page shares: KB, framework and the expert's name."""
    with st.sidebar:
        st.caption(f"KB: `{kb_url()}`")
        names = [f["name"] for f in kb().frameworks()]
        chosen = st.session_state.pop(SELECT_KEY, None)
        if chosen in names:
            st.session_state[FRAMEWORK_KEY] = chosen
        if names:
            st.selectbox("Framework", names, key=FRAMEWORK_KEY)
        else:
            st.info("The KB has no framework yet: import one on the Export page.")
        st.text_input("Your name", value=default_actor(), key=ACTOR_KEY)


def framework() -> str | None:
    """The framework chosen in the sidebar (``None`` when the KB has none)."""
    return st.session_state.get(FRAMEWORK_KEY)


def select_framework(name: str) -> None:
    """Make ``name`` the sidebar's framework from the next rerun on."""
    st.session_state[SELECT_KEY] = name


def actor() -> str:
    """The name changes are logged under."""
    return st.session_state.get(ACTOR_KEY) or default_actor()


@contextmanager
def refusals() -> Iterator[None]:
    """Show a refused action (KB, format, framework, explanation errors) as a message."""
    try:
        yield
    except StaleRevisionError as exc:
        st.error(f"Not saved: {exc}.", icon="🔄")
    except (KBError, FormatError, FrameworkError, ExplanationError) as exc:
        st.error(f"Refused: {exc}", icon="🚫")
