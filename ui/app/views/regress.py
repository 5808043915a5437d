"""Regress page: pick or upload a regression suite (:mod:`ui.regress`), run it,
and show the pass / fail table."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import streamlit as st

from ui.app.session import literal
from ui.iccma import ENGINES
from ui.regress import Report, SuiteError, run_suite

SUITES_ENV = "SEEWHY_SUITES"
DEFAULT_SUITES = "tests/regress"
OWN_ENGINE = "the suite's own"


def suites_dir() -> Path:
    """Where suites are picked from: ``$SEEWHY_SUITES``, else ``tests/regress``."""
    return Path(os.environ.get(SUITES_ENV) or DEFAULT_SUITES)


def _run(path: Path, engine: str | None, hidden: str = "") -> Report | None:
    """The suite's report, or ``None`` with the refusal shown (``hidden``: the folder
    an uploaded suite was put in, left out of the message, which names the upload)."""
    try:
        return run_suite(path, engine)
    except SuiteError as exc:
        message = str(exc).replace(hidden, "") if hidden else str(exc)
        st.error(f"Suite refused: {literal(message)}", icon=":material/block:")
        return None


def _show(report: Report) -> None:
    passed = len(report.outcomes) - report.failed
    c1, c2, c3 = st.columns(3)
    c1.metric("passed", passed)
    c2.metric("failed", report.failed)
    c3.metric("engine", report.engine)
    st.dataframe(
        [
            {
                "framework": o.framework,
                "fact": o.fact,
                "result": "PASS" if o.passed else "FAIL",
                "observed": o.observed,
            }
            for o in report.outcomes
        ],
        hide_index=True,
        width="stretch",
    )


def render() -> None:
    """Draw the page."""
    st.title("Regression suites")
    where = suites_dir()
    suites = sorted(where.glob("*.toml")) if where.is_dir() else []
    c1, c2 = st.columns([2, 1])
    origin = c1.radio("Suite", ("Pick", "Upload"), horizontal=True, key="regress_origin")
    engine = c2.selectbox("Engine", [OWN_ENGINE, *ENGINES], key="regress_engine")
    override = None if engine == OWN_ENGINE else engine
    if origin == "Pick":
        picked = st.selectbox(
            f"Suite in {where}", suites, format_func=lambda p: p.name, key="regress_pick"
        )
        if st.button("Run", disabled=picked is None, key="regress_run_pick") and picked:
            report = _run(picked, override)
            if report is not None:
                _show(report)
        return
    upload = st.file_uploader("Suite (TOML)", type=["toml"], key="regress_upload")
    st.caption(
        "Files named in an uploaded suite are looked up next to it, so use inline or KB entries."
    )
    if st.button("Run", disabled=upload is None, key="regress_run_upload") and upload:
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / upload.name
            path.write_bytes(upload.getvalue())
            report = _run(path, override, hidden=f"{tmp}{os.sep}")
        if report is not None:
            _show(report)


render()
