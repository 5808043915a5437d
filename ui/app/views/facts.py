"""Facts page: what perception recorded in the KB, and the expert's retraction of it.

Perception writes facts, not arguments: each recognition's answer
(``recognised_as`` from ``seewhy see``, ``like_category`` from ``seewhy
perceive ask``), the parts it found (``has_part``, ``like``) and where its
models live (``local_hdp_model``, ``taught_views``, ``part_model``; the *model*
column names the directory of the model a fact describes,
:func:`perception.model_sync.fact_models`). The page
lists the live ones, filtered by a text, and lets the expert retract a wrong one: one
transaction logged under the expert's name, which ``seewhy kb undo`` reverses (a
model's own facts are refused, :func:`perception.model_sync.retract_fact`).
"""

from __future__ import annotations

import streamlit as st

from perception.model_sync import fact_models, retract_fact
from ui.app import session

COLUMNS = ("id", "subject", "predicate", "object", "model", "confidence", "provenance", "actor")


def matching(facts: list[dict], text: str) -> list[dict]:
    """The facts whose subject, predicate, object or model contains ``text`` (any case)."""
    needle = text.strip().lower()
    fields = ("subject", "predicate", "object", "model")
    return [f for f in facts if not needle or any(needle in f[k].lower() for k in fields)]


def render() -> None:
    """Draw the page."""
    st.title("Facts")
    session.show_flash()
    models = fact_models(session.kb())
    facts = [{**f, "model": str(models.get(f["id"], ""))} for f in session.kb().facts()]
    text = st.text_input("Subject, predicate, object or model contains", key="facts_filter")
    shown = matching(facts, text)
    st.caption(f"{len(shown)} of {len(facts)} live facts shown")
    if not shown:
        return
    st.dataframe([{k: f[k] for k in COLUMNS} for f in shown], hide_index=True, width="stretch")
    st.subheader("Retract a fact")
    by_id = {f["id"]: f for f in shown}
    chosen = st.selectbox(
        "Fact",
        list(by_id),
        format_func=lambda i: (
            f"{i}: {by_id[i]['subject']} {by_id[i]['predicate']} {by_id[i]['object']}"
        ),
        key="facts_retract",
    )
    note = st.text_input("Why (kept in the change log)", key="facts_note")
    if st.button("Retract", key="facts_retract_button"):
        with session.refusals():
            txid = retract_fact(
                session.kb(), chosen, actor=session.actor(),
                note=note or "retracted on the Facts page",
            )  # fmt: skip
            session.flash(f"Retracted fact {chosen} (transaction {txid}; `seewhy kb undo {txid}`).")
            st.rerun()


render()
