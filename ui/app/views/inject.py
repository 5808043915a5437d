"""Inject page: add or retract arguments, attacks and supports, after a preview of
which arguments would change status (see :mod:`ui.app.changes`)."""

from __future__ import annotations

import streamlit as st

from kb.formats.document import RELATION_KINDS
from reasoning import AF
from ui.app import session
from ui.app.changes import (
    AddArgument,
    AddRelation,
    Change,
    Preview,
    RetractArgument,
    RetractRelation,
    commit,
    preview,
)
from ui.app.status import semantics_for

ACTIONS = ("Add argument", "Add attack / support", "Retract argument", "Retract attack / support")
ADD_ARGUMENT, ADD_RELATION, RETRACT_ARGUMENT, RETRACT_RELATION = ACTIONS
PENDING_KEY = "inject_pending"


def _split(text: str) -> tuple[str, ...]:
    """The comma-separated items of ``text``, stripped, empty ones dropped."""
    return tuple(p.strip() for p in text.split(",") if p.strip())


def _form(action: str, fw: AF, relations: list[tuple[str, str, str]]) -> Change | None:
    """The form for ``action``; returns the change when it is submitted."""
    change: Change | None = None
    with st.form(f"inject_{ACTIONS.index(action)}"):
        if action == ADD_ARGUMENT:
            name = st.text_input("Name (identifier)", key="arg_name")
            label = st.text_input("Label (shown on the graph; optional)", key="arg_label")
            premises = st.text_input(
                "Premises / preconditions (comma-separated; learner frameworks)",
                key="arg_premises",
            )
            conclusion = st.text_input("Conclusion (optional)", key="arg_conclusion")
            change = AddArgument(
                name.strip(), label.strip() or None, _split(premises), conclusion.strip() or None
            )
        elif action == ADD_RELATION:
            kind = st.radio("Kind", RELATION_KINDS, horizontal=True, key="rel_kind")
            c1, c2 = st.columns(2)
            src = c1.selectbox("From", fw.names, index=None, key="rel_src", accept_new_options=True)
            dst = c2.selectbox("To", fw.names, index=None, key="rel_dst", accept_new_options=True)
            change = AddRelation(kind, src or "", dst or "")
        elif action == RETRACT_ARGUMENT:
            name = st.selectbox("Argument", fw.names, key="retract_arg")
            change = RetractArgument(name) if name else None
        elif relations:
            rel = st.selectbox(
                "Relation",
                relations,
                format_func=lambda r: f"{r[0]} {r[1]} → {r[2]}",
                key="retract_rel",
            )
            change = RetractRelation(*rel)
        else:
            st.caption("This framework has no attack or support to retract.")
        st.text_input("Note (why)", key="inject_note")
        submitted = st.form_submit_button("Preview change")
    return change if submitted else None


def _show_pending(pending: Preview, note: str) -> None:
    """The previewed change with its effect, and the buttons to commit or discard it."""
    st.subheader("Pending change")
    described = session.literal(pending.change.describe())
    st.markdown(f"**{described}** · checked against revision {pending.revision}")
    if pending.effects:
        st.table(
            [
                {"argument": e.argument, "before": e.before or "—", "after": e.after or "—"}
                for e in pending.effects
            ]
        )
    else:
        st.info(f"No argument changes status under {pending.semantics}.")
    c1, c2, _ = st.columns([1, 1, 4])
    if c1.button("Commit", type="primary", key="inject_commit"):
        del st.session_state[PENDING_KEY]
        with session.refusals():
            txid = commit(pending, session.kb(), actor=session.actor(), note=note)
            moved = ", ".join(
                f"{session.literal(e.argument)}: {e.before or '—'} → {e.after or '—'}"
                for e in pending.effects
            )
            session.flash(
                f"Committed transaction {txid}: {session.literal(pending.change.describe())}. "
                + (f"Status changes: {moved}." if moved else "No status changes.")
            )
            st.rerun()
    if c2.button("Discard", key="inject_discard"):
        del st.session_state[PENDING_KEY]
        st.rerun()


def render() -> None:
    """Draw the page."""
    st.title("Inject or retract")
    framework = session.framework()
    if framework is None:
        return
    session.show_flash()
    revision = session.kb().revision(framework)
    fw = session.snapshot(framework, revision)
    relations = [(r.kind, r.src, r.dst) for r in session.kb().relations(framework, revision)]
    c1, c2 = st.columns([3, 1])
    action = c1.radio("Change", ACTIONS, horizontal=True, key="inject_action")
    semantics = c2.selectbox("Preview under", semantics_for(fw), key="inject_semantics")
    change = _form(action, fw, relations)
    if change is not None:
        st.session_state.pop(PENDING_KEY, None)
        with session.refusals():
            checked = preview(session.kb(), framework, change, semantics)
            st.session_state[PENDING_KEY] = (checked, st.session_state.get("inject_note", ""))
    pending = st.session_state.get(PENDING_KEY)
    if pending is not None and pending[0].framework == framework:
        _show_pending(*pending)


render()
