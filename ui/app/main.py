"""Entry point of the Streamlit app: ``streamlit run ui/app/main.py`` (or ``seewhy ui``).

The sidebar (KB, framework, the expert's name) is shared by every page; the
pages themselves live in ``ui/app/views/`` (not ``pages/``: Streamlit treats a
``pages/`` folder next to the entry point as old-style pages, and AppTest then
runs a page without this script).
"""

from __future__ import annotations

from pathlib import Path

import streamlit as st

from ui.app import session

VIEWS = Path(__file__).parent / "views"
PAGES = (
    ("graph.py", "Graph", ":material/hub:"),
    ("why.py", "Why", ":material/help:"),
    ("inject.py", "Inject", ":material/edit:"),
    ("history.py", "History", ":material/history:"),
    ("export.py", "Export", ":material/swap_vert:"),
    ("regress.py", "Regress", ":material/checklist:"),
    ("see.py", "See", ":material/visibility:"),
    ("categories.py", "Categories", ":material/category:"),
    ("facts.py", "Facts", ":material/fact_check:"),
)

st.set_page_config(page_title="seewhy", page_icon=":material/hub:", layout="wide")
session.sidebar()
st.navigation([st.Page(VIEWS / file, title=title, icon=icon) for file, title, icon in PAGES]).run()
