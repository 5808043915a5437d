"""Concurrent writers on one SQLite file: no lost writes, no 'database is locked'.

Each writer is a separate Python process running :data:`WRITER` (a script, so
the child needs nothing of the test module), printing the transaction ids it
saw committed.
"""

from __future__ import annotations

import subprocess
import sys

from kb.store import KnowledgeBase

WRITERS = 4
TRANSACTIONS = 200

WRITER = """
import sys
from kb.store import KnowledgeBase

url, worker, count = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
kb = KnowledgeBase(url)
for i in range(count):
    name = f"w{worker}-{i}"
    print(kb.add_argument("shared", name, actor=f"writer{worker}"), flush=True)
    if i % 10 == 9:  # a mix of ops: retract and undo too
        tx = kb.retract_argument("shared", name)
        print(tx, flush=True)
        print(kb.undo(tx), flush=True)
kb.close()
"""


def test_four_processes_lose_no_write(kb_url):
    KnowledgeBase(kb_url).create_framework("shared")
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", WRITER, kb_url, str(w), str(TRANSACTIONS)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for w in range(WRITERS)
    ]
    committed = []
    for proc in procs:
        stdout, stderr = proc.communicate(timeout=300)
        assert proc.returncode == 0, stderr
        assert "locked" not in stderr
        committed += [int(line) for line in stdout.split()]
    kb = KnowledgeBase(kb_url)
    names = set(kb.snapshot("shared").names)
    assert names == {f"w{w}-{i}" for w in range(WRITERS) for i in range(TRANSACTIONS)}
    assert len(committed) == WRITERS * TRANSACTIONS * 12 // 10  # add, plus retract+undo every 10th
    assert len(set(committed)) == len(committed)  # no transaction id handed out twice
    assert set(committed) <= {t.txid for t in kb.transactions()}
    assert kb.integrity_problems() == []
