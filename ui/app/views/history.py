"""History page: the framework's change log with actor, time and source, and which
undo stands for each undone transaction; undo."""

from __future__ import annotations

import json

import streamlit as st

from kb.store import Change
from perception.model_sync import undo
from ui.app import session

LIMIT = 500


def _what(change: Change) -> str:
    """A one-line summary of what a change-log entry touched."""
    payload = change.after if change.after is not None else change.before
    if isinstance(payload, dict) and "src" in payload:
        return f"{payload['src']} → {payload['dst']}"
    if isinstance(payload, dict) and "name" in payload:
        return str(payload["name"])
    return json.dumps(payload, sort_keys=True)[:120]


def render() -> None:
    """Draw the page."""
    st.title("History")
    framework = session.framework()
    if framework is None:
        return
    session.show_flash()
    kb = session.kb()
    transactions = {t.txid: t for t in kb.transactions()}
    undone = kb.undone(transactions.values())
    entries = list(reversed(kb.history(framework, limit=LIMIT)))
    st.caption(f"revision {kb.revision(framework)} · newest first · last {LIMIT} entries at most")
    st.dataframe(
        [
            {
                "tx": e.txid,
                "time": e.time,
                "actor": e.actor,
                "source": transactions[e.txid].source,
                "change": e.op,
                "what": _what(e),
                "note": transactions[e.txid].note or "",
                "undone by": str(undone[e.txid]) if e.txid in undone else "",  # not a float
            }
            for e in entries
        ],
        hide_index=True,
        width="stretch",
    )
    txids = list(dict.fromkeys(e.txid for e in entries))
    if not txids:
        return
    st.subheader("Undo a transaction")
    with st.form("undo"):
        txid = st.selectbox(
            "Transaction",
            txids,
            format_func=lambda t: (
                f"{t} · {transactions[t].actor} · {transactions[t].time}"
                + (f" · undone by {undone[t]}" if t in undone else "")
            ),
            key="undo_txid",
        )
        note = st.text_input("Note (why)", key="undo_note")
        submitted = st.form_submit_button("Undo")
    if submitted:
        with session.refusals():
            new = undo(kb, txid, actor=session.actor(), note=note or None, source="expert")
            session.flash(f"Transaction {txid} undone by transaction {new}.")
            st.rerun()


render()
