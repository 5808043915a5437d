"""Crash safety: SIGKILL a writer at random moments, then check the KB.

After every kill: the KB passes its integrity check, every transaction the
writer reported committed (it logs each one after the commit returns) is
there in full, of the one in flight either all or nothing is there, and
nothing later exists.  Ten kills during a stream of single writes and ten
during bulk imports, on each backend.
"""

from __future__ import annotations

import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from kb.store import KnowledgeBase

WRITER = Path(__file__).with_name("crash_writer.py")
BULK_ARGUMENTS = 3000  # crash_writer.BULK_ARGUMENTS
TRIALS = 10


def _run_and_kill(url: str, mode: str, log: Path, prefix: str, delay: float) -> dict[int, int]:
    """Start a writer, SIGKILL it ``delay`` seconds after it is ready; its reported commits."""
    proc = subprocess.Popen(
        [sys.executable, str(WRITER), url, mode, str(log), prefix],
        stdout=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(delay)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    proc.stdout.close()
    lines = log.read_text().splitlines() if log.exists() else []
    return {int(i): int(txid) for i, txid in (line.split() for line in lines)}


def _check_single(kb: KnowledgeBase, name: str, reported: dict[int, int]) -> None:
    done = max(reported, default=-1)
    if name not in {f["name"] for f in kb.frameworks()}:
        assert done == -1
        return
    af = kb.snapshot(name)
    present = {int(arg[1:]) for arg in af.names}
    assert set(range(done + 1)) <= present  # every reported transaction is there
    assert present <= set(range(done + 2))  # besides, at most the one in flight
    expected = {(f"a{i}", f"a{i - 1}") for i in present if i % 3 == 2}
    assert af.attacks == expected  # no transaction half-applied


def _check_bulk(kb: KnowledgeBase, prefix: str, reported: dict[int, int]) -> None:
    done = max(reported, default=-1)
    found = {f["name"]: f for f in kb.frameworks() if f["name"].startswith(prefix)}
    for i in range(done + 2):
        fw = found.pop(f"{prefix}{i}", None)
        if fw is None:
            assert i == done + 1, f"reported import {prefix}{i} is missing"
            continue
        assert (fw["arguments"], fw["relations"]) == (BULK_ARGUMENTS, 2 * (BULK_ARGUMENTS - 1))
        if i in reported:
            assert fw["revision"] == reported[i]
    assert not found, f"frameworks of no transaction: {sorted(found)}"


@pytest.mark.parametrize("mode", ["single", "bulk"])
def test_kill_9_loses_no_committed_transaction(kb_url, tmp_path, mode):
    rng = random.Random(mode)
    KnowledgeBase(kb_url).close()
    for trial in range(TRIALS):
        prefix = f"t{trial}-"
        reported = _run_and_kill(
            kb_url, mode, tmp_path / f"{trial}.log", prefix, rng.uniform(0.0, 0.5)
        )
        with KnowledgeBase(kb_url) as kb:
            assert kb.integrity_problems() == []
            if mode == "single":
                _check_single(kb, prefix, reported)
            else:
                _check_bulk(kb, prefix, reported)
            assert set(reported.values()) <= {t.txid for t in kb.transactions()}
