"""The seewhy Streamlit app for experts (``seewhy ui``).

Pages: Graph, Why, Inject, History, Export, Regress (:mod:`ui.app.main`).  The
app composes :mod:`kb` and :mod:`reasoning`; it decides nothing itself.
"""
