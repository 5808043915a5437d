"""Entry point of the Streamlit app: ``streamlit run ui/app/main.py`` (or ``seewhy ui``).

The sidebar (KB, framework, the expert's name) is shared by every page; the
pages themselves live in ``ui/app/pages/``.
"""

from __future__ import annotations

from pathlib import Path

import streamlit as st

from ui.app import session

PAGES_DIR = Path(__file__).parent / "pages"
PAGES = (
    ("graph.py", "Graph", ":material/hub:"),
    ("why.py", "Why", ":material/help:"),
    ("inject.py", "Inject", ":material/edit:"),
    ("history.py", "History", ":material/history:"),
    ("export.py", "Export", ":material/swap_vert:"),
    ("regress.py", "Regress", ":material/checklist:"),
)

st.set_page_config(page_title="seewhy", page_icon=":material/hub:", layout="wide")
navigation = st.navigation(
    [st.Page(PAGES_DIR / file, title=title, icon=icon) for file, title, icon in PAGES]
)
session.sidebar()
navigation.run()
