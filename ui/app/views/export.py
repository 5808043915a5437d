"""Export page: download the framework in every format of :mod:`kb.formats`;
import a file into the KB (parse errors are shown with their line numbers)."""

from __future__ import annotations

import re
from pathlib import Path

import streamlit as st

from kb import formats
from ui.app import session

AUTO = "from the file name"


def _downloads(framework: str, revision: int) -> None:
    st.subheader("Export")
    st.caption(f"{framework} at revision {revision}")
    stem = re.sub(r"[^\w.-]+", "_", framework)
    writable = [f for f in formats.FORMATS.values() if f.can_write]
    for column, fmt in zip(st.columns(len(writable)), writable, strict=True):
        try:
            data = session.exported_at(framework, revision, fmt.name)
        except formats.FormatError as exc:
            column.caption(f"{fmt.name}: {exc.message}")
            continue
        column.download_button(
            fmt.name,
            data,
            file_name=stem + fmt.extensions[0],
            help=fmt.description,
            key=f"download_{fmt.name}",
        )


def _upload() -> None:
    st.subheader("Import")
    readable = [f.name for f in formats.FORMATS.values() if f.can_read]
    upload = st.file_uploader("Framework file", key="import_file")
    c1, c2 = st.columns(2)
    fmt = c1.selectbox("Format", [AUTO, *readable], key="import_format")
    target = c2.text_input("Into framework (default: the file's)", key="import_target")
    note = st.text_input("Note (why)", key="import_note")
    if not st.button("Import", disabled=upload is None, key="import_button") or upload is None:
        return
    with session.refusals():
        chosen = formats.detect_format(upload.name) if fmt == AUTO else fmt
        doc = formats.parse(upload.getvalue(), chosen, upload.name, Path(upload.name).stem)
        name = target.strip() or doc.name
        txid = session.kb().import_document(doc, name, actor=session.actor(), note=note or None)
        session.flash(
            f"Imported {len(doc.arguments)} arguments and {len(doc.relations)} relations "
            f"into {session.literal(repr(name))} (transaction {txid})."
        )
        session.select_framework(name)
        st.rerun()


def render() -> None:
    """Draw the page."""
    st.title("Export and import")
    session.show_flash()
    framework = session.framework()
    if framework is not None:
        _downloads(framework, session.kb().revision(framework))
    _upload()


render()
