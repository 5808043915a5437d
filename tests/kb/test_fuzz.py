"""A few thousand fuzzed inputs (bench/fuzz.py runs 100k per format): only FormatError,
no hang, and a refused import leaves the KB unchanged."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

from kb.store import KnowledgeBase

_spec = importlib.util.spec_from_file_location(
    "bench_fuzz", Path(__file__).resolve().parents[2] / "bench" / "fuzz.py"
)
fuzz = sys.modules["bench_fuzz"] = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fuzz)


@pytest.mark.parametrize("fmt", fuzz.READABLE)
def test_fuzzed_inputs_raise_only_format_errors(fmt, tmp_path):
    with KnowledgeBase(f"sqlite:///{tmp_path / 'kb.db'}") as kb:
        tally = fuzz.fuzz(fmt, 600, kb, limit=2.0, import_every=10)
        assert tally.findings == []
        assert tally.inputs == 600 and tally.format_errors > 0 and tally.parsed > 0
        assert kb.integrity_problems() == []
