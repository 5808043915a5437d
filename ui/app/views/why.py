"""Why page: the explanation of an argument's (non-)acceptance, as text and as a graph."""

from __future__ import annotations

import streamlit as st

from reasoning import SEMANTICS
from reasoning.explanation import EXPLAINED, MODES
from ui.app import graph_view, session

EXPLAINED_ORDER = sorted(EXPLAINED, key=list(SEMANTICS).index)


def render() -> None:
    """Draw the page."""
    st.title("Why?")
    framework = session.framework()
    if framework is None:
        return
    revision = session.kb().revision(framework)
    fw = session.snapshot(framework, revision)
    if not fw.names:
        st.info("This framework has no arguments.")
        return
    records = session.records_at(framework, revision)
    selected = st.session_state.get(session.SELECTED_KEY)
    c1, c2, c3 = st.columns([2, 1, 1])
    argument = c1.selectbox(
        "Argument",
        fw.names,
        index=fw.names.index(selected) if selected in records else 0,
        format_func=lambda n: f"{n} — {records[n].label}" if records[n].label else n,
        key="why_argument",
    )
    semantics = c2.selectbox(
        "Semantics", EXPLAINED_ORDER, index=EXPLAINED_ORDER.index("GR"), key="why_semantics"
    )
    mode = c3.radio("Mode", sorted(MODES), horizontal=True, key="why_mode")
    rule = graph_view.rule_text(records[argument])
    if rule:
        st.markdown(f"**Rule** ({records[argument].source}): {session.literal(rule)}")
    with session.refusals():
        explanation = session.explanation_at(framework, revision, argument, semantics, mode)
        verdict = "accepted" if explanation.accepted else "not accepted"
        name = session.literal(argument)
        headline = f"**{name}** is {verdict} ({mode}, {semantics}): {explanation.kind}"
        (st.success if explanation.accepted else st.error)(headline)
        left, right = st.columns(2)
        left.code(explanation.to_text(), language=None)
        right.graphviz_chart(graph_view.explanation_dot(explanation, fw))
    facts = session.kb().facts(subject=argument)
    if facts:
        st.subheader("What was perceived")
        st.dataframe(facts, hide_index=True)


render()
