"""KB benchmark (issue 2): bulk import and snapshot of 10k / 100k / 1M arguments.

Each size is a random AF with two attacks per argument (uniform ends, seed
fixed), passed to :meth:`KnowledgeBase.import_document` as a
:class:`~kb.formats.Document` (the general bulk-import path: one transaction,
validated, ``executemany`` on SQLite and ``COPY`` on PostgreSQL) into an empty
KB; then :meth:`KnowledgeBase.snapshot` reads it back as an AF (checked equal).
SQLite always; PostgreSQL (a throw-away server, :mod:`kb.pgserver`) unless
``--backends sqlite``.

    .venv/bin/python bench/kb.py [--sizes 10000,100000,1000000] [--backends ...] [--json FILE]

``--json FILE`` writes ``{"<n>": {"import_s": x, "snapshot_s": y}}`` for SQLite and,
beside them, ``"postgresql_import_s"`` / ``"postgresql_snapshot_s"``.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table

_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from kb.formats.document import Document  # noqa: E402
from kb.pgserver import PostgresServer, chosen_backends, find_bindir  # noqa: E402
from kb.store import KnowledgeBase  # noqa: E402
from reasoning import AF  # noqa: E402

SEED = 20230901


def random_af(n: int) -> AF:
    rng = np.random.default_rng(SEED)
    return AF.from_indices(
        [str(i) for i in range(n)], rng.integers(0, n, 2 * n), rng.integers(0, n, 2 * n)
    )


def measure(url: str, af: AF) -> dict[str, float]:
    """Seconds to import ``af`` as a Document into the empty KB at ``url``, and to snapshot it."""
    doc = Document.from_framework(af, name="bench")
    with KnowledgeBase(url) as kb:
        start = time.perf_counter()
        kb.import_document(doc)
        imported = time.perf_counter()
        snap = kb.snapshot("bench")
        done = time.perf_counter()
    assert snap == af
    return {"import_s": round(imported - start, 3), "snapshot_s": round(done - imported, 3)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--sizes",
        default="10000,100000,1000000",
        help="comma-separated numbers of arguments (default: %(default)s)",
    )
    parser.add_argument(
        "--backends",
        default="sqlite,postgresql",
        help="comma-separated, of sqlite, postgresql (default: %(default)s)",
    )
    parser.add_argument("--json", type=Path)
    opts = parser.parse_args()
    try:
        sizes = [int(n) for n in opts.sizes.split(",")]
        backends = chosen_backends(opts.backends)
    except ValueError as exc:
        parser.error(str(exc))
    if min(sizes) < 1:
        parser.error("--sizes: every size must be 1 or more")
    server = None
    if "postgresql" in backends and (bindir := find_bindir()) is not None:
        server = PostgresServer(bindir).start()
    results: dict[str, dict[str, float]] = {}
    try:
        with tempfile.TemporaryDirectory(prefix="seewhy-kb-bench-") as tmp:
            for n in sizes:
                af = random_af(n)
                results[str(n)] = measure(f"sqlite:///{tmp}/kb{n}.db", af)
                if server is not None:
                    schema, url = server.new_schema_url()
                    pg = measure(url, af)
                    server.drop_schema(schema)
                    results[str(n)] |= {f"postgresql_{k}": v for k, v in pg.items()}
    finally:
        if server is not None:
            server.stop()
    table = Table(title="KB bulk import and snapshot (seconds; 2 attacks per argument)")
    columns = list(next(iter(results.values())))
    table.add_column("arguments", justify="right")
    for column in columns:
        table.add_column(column.removesuffix("_s").replace("_", " "), justify="right")
    for n, row in results.items():
        table.add_row(f"{int(n):,}", *(f"{row[c]:.2f}" for c in columns))
    Console().print(table)
    if opts.json:
        opts.json.write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
