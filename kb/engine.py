"""Database engines for the KB: URL resolution, SQLite pragmas, write/read transactions.

SQLite: WAL journal, ``busy_timeout``, and every write transaction opened with
``BEGIN IMMEDIATE`` so that two writers never both read-then-upgrade (a
deferred transaction that later writes can fail or lose its update under
concurrency).  Reads open a deferred ``BEGIN``, which in WAL mode gives a
consistent snapshot.  Lock contention that outlasts ``busy_timeout`` is
retried with exponential backoff here, so callers never see
"database is locked".
"""

from __future__ import annotations

import os
import random
import sqlite3
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TypeVar

from sqlalchemy import Connection, Engine, create_engine, event
from sqlalchemy.exc import OperationalError

DEFAULT_URL = "sqlite:///seewhy.db"
BUSY_TIMEOUT_MS = 30_000
RETRIES = 8

T = TypeVar("T")


def resolve_url(url: str | None = None) -> str:
    """``url``, else ``$SEEWHY_KB``, else the embedded default ``sqlite:///seewhy.db``."""
    return url or os.environ.get("SEEWHY_KB") or DEFAULT_URL


def make_engine(url: str) -> Engine:
    """An engine with the KB's connection settings for ``url``."""
    if url.startswith("sqlite"):
        engine = create_engine(url, connect_args={"timeout": BUSY_TIMEOUT_MS / 1000})
        _configure_sqlite(engine)
        return engine
    return create_engine(url, pool_pre_ping=True)


def _configure_sqlite(engine: Engine) -> None:
    @event.listens_for(engine, "connect")
    def _on_connect(dbapi_conn: sqlite3.Connection, _record: object) -> None:
        dbapi_conn.isolation_level = None  # we emit BEGIN ourselves
        cur = dbapi_conn.cursor()
        cur.execute(f"PRAGMA busy_timeout = {BUSY_TIMEOUT_MS}")
        if engine.url.database not in (None, "", ":memory:"):
            cur.execute("PRAGMA journal_mode = WAL")
        cur.execute("PRAGMA synchronous = NORMAL")
        cur.execute("PRAGMA foreign_keys = ON")
        cur.close()

    @event.listens_for(engine, "begin")
    def _on_begin(conn: Connection) -> None:
        mode = conn.get_execution_options().get("sqlite_begin", "IMMEDIATE")
        conn.exec_driver_sql(f"BEGIN {mode}")


def _is_lock_error(exc: OperationalError) -> bool:
    text = str(exc.orig).lower()
    return "locked" in text or "busy" in text or "could not serialize" in text


def with_retry(fn: Callable[[], T]) -> T:
    """Run ``fn`` (one whole transaction), retrying lock contention with backoff."""
    delay = 0.05
    for attempt in range(RETRIES):
        try:
            return fn()
        except OperationalError as exc:
            if not _is_lock_error(exc) or attempt == RETRIES - 1:
                raise
            time.sleep(delay * (1 + random.random()))
            delay = min(delay * 2, 2.0)
    raise AssertionError("unreachable")


@contextmanager
def write_connection(engine: Engine) -> Iterator[Connection]:
    """A connection inside one write transaction (``BEGIN IMMEDIATE`` on SQLite)."""
    with engine.connect() as conn, conn.begin():
        yield conn


@contextmanager
def read_connection(engine: Engine) -> Iterator[Connection]:
    """A connection inside one read transaction: a consistent snapshot."""
    with engine.connect().execution_options(sqlite_begin="DEFERRED") as conn, conn.begin():
        yield conn
