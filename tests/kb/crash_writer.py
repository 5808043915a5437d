"""A KB writer for the crash tests: ``python crash_writer.py URL single|bulk LOG PREFIX``.

It prints ``ready`` once the KB is open, then writes transactions for ever and
appends ``<i> <txid>`` to ``LOG`` (flushed) after each one commits; the test
kills it with SIGKILL at a random moment.

- ``single``: transaction ``i`` adds argument ``a<i>`` to framework ``PREFIX``
  and, when ``i % 3 == 2``, in the same transaction the attack ``a<i> -> a<i-1>``;
- ``bulk``: transaction ``i`` imports framework ``PREFIX<i>`` (:func:`bulk_document`).
"""

from __future__ import annotations

import os
import sys

from kb.formats.document import ArgumentRecord, Document, RelationRecord
from kb.store import KnowledgeBase

BULK_ARGUMENTS = 3000


def bulk_document(name: str) -> Document:
    """A chain of :data:`BULK_ARGUMENTS` arguments, attacking both ways."""
    n = BULK_ARGUMENTS
    args = [ArgumentRecord(f"x{k}") for k in range(n)]
    rels = [RelationRecord("attack", f"x{k}", f"x{k + 1}") for k in range(n - 1)]
    rels += [RelationRecord("attack", f"x{k + 1}", f"x{k}") for k in range(n - 1)]
    return Document(name, args, rels)


def main(url: str, mode: str, log_path: str, prefix: str) -> None:
    kb = KnowledgeBase(url)
    with open(log_path, "a", encoding="utf-8") as log:
        print("ready", flush=True)
        i = 0
        while True:
            if mode == "bulk":
                txid = kb.import_document(bulk_document(f"{prefix}{i}"))
            else:
                with kb.transaction(actor="crash") as tx:
                    tx.add_argument(prefix, f"a{i}")
                    if i % 3 == 2:
                        tx.add_relation(prefix, "attack", f"a{i}", f"a{i - 1}")
                txid = tx.txid
            log.write(f"{i} {txid}\n")
            log.flush()
            os.fsync(log.fileno())
            i += 1


if __name__ == "__main__":
    main(*sys.argv[1:5])
