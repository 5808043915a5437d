"""What every page shares: the KB (one cached engine per URL), the chosen framework,
the expert's name, and cached snapshots and statuses keyed by revision.

The KB URL is ``$SEEWHY_KB`` (set by ``seewhy ui --kb URL``), else the CLI's
default, so the app and the CLI work on the same knowledge base.  Snapshots,
records, statuses, explanations and exports are cached per ``(url, framework,
revision)``: a revision is immutable, so a cache entry never goes stale, and a
write (which makes a new revision) is seen on the next rerun.  Layouts are kept
per view and carried from one revision to the next (:func:`layout_at`).
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import streamlit as st

from kb import formats
from kb.engine import resolve_url
from kb.errors import KBError, StaleRevisionError
from kb.formats import FormatError
from kb.formats.document import ArgumentRecord
from kb.store import KnowledgeBase, default_actor
from reasoning import AF, FrameworkError
from reasoning.explanation import Explanation, ExplanationError, explain
from ui.app import graph_view
from ui.app.graph_view import Positions
from ui.app.status import statuses

FRAMEWORK_KEY = "framework"
ACTOR_KEY = "actor"
SELECT_KEY = "select_framework"
FLASH_KEY = "flash"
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
    """The app's knowledge base; one that cannot be opened (a file that is no
    database, a folder that is not there) stops the page with the reason."""
    try:
        return knowledge_base(kb_url())
    except KBError as exc:
        st.error(f"Cannot open the KB: {literal(str(exc))}", icon=":material/database:")
        st.stop()


def literal(text: str) -> str:
    """``text`` shown as it is in Streamlit's markdown: names and messages may hold
    ``*``, ``_``, `` ` ``, ``$`` (LaTeX), ``:red[…]`` (a colour directive) or
    ``:smile:`` (an emoji); a colon before a digit or a space (``file:3: …``) stays."""
    return re.sub(r"([\\`*_{}\[\]<>#|~$]|:(?=[A-Za-z]))", r"\\\1", text)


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


@st.cache_resource(max_entries=64, show_spinner=False)
def _layouts(url: str, framework: str, focus: str | None, radius: int) -> dict[str, Any]:
    """The last layout drawn of one view: ``{"revision": r, "positions": {...}}``."""
    return {}


def layout_at(framework: str, revision: int, focus: str | None, radius: int) -> Positions:
    """Positions of the whole framework, or of the neighbourhood of ``focus``, at
    ``revision``; built from the view's previous layout when there is one (see
    :func:`ui.app.graph_view.layout`), so that an edit does not redraw the picture."""
    memo = _layouts(kb_url(), framework, focus, radius)
    if memo.get("revision") != revision:
        fw = snapshot(framework, revision)
        nodes = None if focus is None else graph_view.focus_nodes(fw, focus, radius)
        with st.spinner("Laying out the graph…"):
            memo["positions"] = graph_view.layout(fw, nodes, memo.get("positions"))
        memo["revision"] = revision
    return memo["positions"]


def forget_layout(framework: str, focus: str | None, radius: int) -> None:
    """Drop the view's layout so that the next one is computed from scratch."""
    _layouts(kb_url(), framework, focus, radius).clear()


@st.cache_data(max_entries=64, show_spinner="Explaining…")
def _explanation(
    url: str, framework: str, revision: int, argument: str, semantics: str, mode: str
) -> Explanation:
    return explain(_snapshot(url, framework, revision), argument, semantics, mode)


def explanation_at(
    framework: str, revision: int, argument: str, semantics: str, mode: str
) -> Explanation:
    """Why ``argument`` is (not) accepted at ``revision``
    (see :func:`reasoning.explanation.explain`)."""
    return _explanation(kb_url(), framework, revision, argument, semantics, mode)


@st.cache_data(max_entries=32, show_spinner=False)
def _exported(url: str, framework: str, revision: int, fmt: str) -> str:
    return formats.write(knowledge_base(url).export_document(framework, revision), fmt)


def exported_at(framework: str, revision: int, fmt: str) -> str:
    """The framework at ``revision`` written in format ``fmt`` (raises ``FormatError``
    when the format cannot express it)."""
    return _exported(kb_url(), framework, revision, fmt)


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


def flash(message: str) -> None:
    """Show ``message`` (markdown: pass names through :func:`literal`) as a success
    after the next rerun (see :func:`show_flash`)."""
    st.session_state[FLASH_KEY] = message


def show_flash() -> None:
    """Show the message left by :func:`flash`, once."""
    message = st.session_state.pop(FLASH_KEY, None)
    if message:
        st.success(message, icon=":material/check_circle:")


@contextmanager
def refusals() -> Iterator[None]:
    """Show a refused action (KB, format, framework, explanation errors) as a message."""
    try:
        yield
    except StaleRevisionError as exc:
        st.error(f"Not saved: {literal(str(exc))}.", icon=":material/sync_problem:")
    except (KBError, FormatError, FrameworkError, ExplanationError) as exc:
        st.error(f"Refused: {literal(str(exc))}", icon=":material/block:")
