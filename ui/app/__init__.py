"""The seewhy Streamlit app for experts (``seewhy ui``).

Pages: Graph, Why, Inject, History, Export, Regress, See, Categories, Facts (:mod:`ui.app.main`).
The app composes :mod:`kb`, :mod:`reasoning` and :mod:`perception`; it decides
nothing itself.
"""
