"""Graph page: the argument graph coloured by status, with source / label filters
and, for large frameworks, a focus view around one argument."""

from __future__ import annotations

import streamlit as st
from st_link_analysis import Event, st_link_analysis

from kb.formats.document import SOURCES
from ui.app import graph_view, session
from ui.app.status import GROUNDED_STATUSES, MULTI_STATUSES, semantics_for

COMPONENT_KEY = "graph_component"


def _remember_selection() -> None:
    """Store the argument tapped in the graph so that the Why page can start from it."""
    event = st.session_state.get(COMPONENT_KEY) or {}
    target = (event.get("data") or {}).get("target_id")
    if target:
        st.session_state[session.SELECTED_KEY] = target


def render() -> None:
    """Draw the page."""
    st.title("Argument graph")
    framework = session.framework()
    if framework is None:
        return
    revision = session.kb().revision(framework)
    fw = session.snapshot(framework, revision)
    records = session.records_at(framework, revision)
    c1, c2, c3 = st.columns([1, 2, 2])
    semantics = c1.selectbox("Semantics", semantics_for(fw), key="graph_semantics")
    sources = c2.multiselect("Sources", SOURCES, default=list(SOURCES), key="graph_sources")
    text = c3.text_input("Label contains", key="graph_text")

    status = session.statuses_at(framework, revision, semantics)
    labels = GROUNDED_STATUSES if semantics == "GR" else MULTI_STATUSES
    counts = st.columns(len(labels))
    for column, label in zip(counts, labels, strict=True):
        column.metric(label, sum(s == label for s in status.values()))

    large = len(fw) > graph_view.FULL_VIEW_LIMIT
    with st.expander("Focus view", expanded=large):
        if large:
            st.caption(f"{len(fw)} arguments: showing the neighbourhood of one argument.")
        f1, f2 = st.columns([3, 1])
        focus = f1.selectbox(
            "Centre",
            fw.names,
            index=0 if large else None,
            key="graph_focus",
            placeholder="whole framework",
        )
        radius = f2.number_input("Radius", min_value=1, max_value=6, value=2, key="graph_radius")
    if st.button("Re-layout", help="Lay the graph out afresh", key="graph_relayout"):
        session.forget_layout(framework, focus, int(radius))
    positions = session.layout_at(framework, revision, focus, int(radius))
    visible = [n for n in fw.names if graph_view.matches(records[n], sources, text)]
    elements = graph_view.elements(fw, positions, status, records, visible)
    st.caption(
        f"revision {revision} · {len(elements['nodes'])} of {len(fw)} arguments shown · "
        "attacks: solid red arrows · supports: dashed green arrows"
    )
    st_link_analysis(
        elements,
        layout=graph_view.PRESET_LAYOUT,
        node_styles=graph_view.node_styles(),
        edge_styles=graph_view.edge_styles(),
        height=560,
        key=COMPONENT_KEY,
        on_change=_remember_selection,
        events=[Event("select", "tap", "node")],
    )
    selected = st.session_state.get(session.SELECTED_KEY)
    if selected in records:
        record = records[selected]
        rule = graph_view.rule_text(record)
        st.markdown(
            f"**Selected:** {session.literal(selected)} ({session.literal(record.display)})"
            + (f" — {session.literal(rule)}" if rule else "")
            + f" · source {record.source} · "
            f"status **{status[selected]}** under {semantics}. Ask why on the Why page."
        )


render()
