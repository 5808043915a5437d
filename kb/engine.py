"""Database engines for the KB: URL resolution, connection settings, write/read transactions.

The KB has one writer at a time on every backend, so that transaction ids
(= revisions) are handed out in commit order: a reader that has seen revision
R has seen every change up to R, and ``changes_since(seq)`` never skips an
entry that commits later with a smaller number.

SQLite: WAL journal, ``busy_timeout``, and every write transaction opened with
``BEGIN IMMEDIATE`` so that two writers never both read-then-upgrade (a
deferred transaction that later writes can fail or lose its update under
concurrency).  Reads open a deferred ``BEGIN``, which in WAL mode gives a
consistent snapshot.

PostgreSQL (``postgresql+psycopg://…``): write transactions run at READ
COMMITTED and first take the transaction-scoped advisory lock
:data:`WRITE_LOCK` (``pg_advisory_xact_lock``), the equivalent of
``BEGIN IMMEDIATE``; every statement after it sees all earlier commits.
Reads run at REPEATABLE READ, READ ONLY: one snapshot for the whole read.

Lock contention that outlasts ``busy_timeout``, and PostgreSQL's
serialisation failures and deadlocks (SQLSTATE 40001, 40P01, 55P03), are
retried with exponential backoff by :func:`with_retry`, so callers never see
"database is locked".  Only errors that guarantee the transaction was rolled
back are retried; a lost connection is not (its commit may have happened).
"""

from __future__ import annotations

import os
import random
import sqlite3
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TypeVar

from sqlalchemy import Connection, Engine, create_engine, event, make_url, text
from sqlalchemy.exc import ArgumentError, OperationalError

DEFAULT_URL = "sqlite:///seewhy.db"
BUSY_TIMEOUT_MS = 30_000
SQLITE_CACHE_KB = 256 * 1024
"""SQLite page cache per connection (the default 2 MB makes million-row index builds thrash)."""
RETRIES = 12
WRITE_LOCK = 0x5EE_C0DE
"""PostgreSQL advisory lock key held by every KB write transaction."""
RETRY_SQLSTATES = frozenset({"40001", "40P01", "55P03"})
"""serialization_failure, deadlock_detected, lock_not_available: always rolled back."""

T = TypeVar("T")


def resolve_url(url: str | None = None) -> str:
    """``url``, else ``$SEEWHY_KB``, else the embedded default ``sqlite:///seewhy.db``."""
    return url or os.environ.get("SEEWHY_KB") or DEFAULT_URL


def shown_url(url: str) -> str:
    """``url`` as it may be printed: any password replaced by ``***``."""
    try:
        return make_url(url).render_as_string(hide_password=True)
    except ArgumentError:  # not a URL at all: nothing in it is known to be a password
        return url


def sqlite_file(url: str) -> str | None:
    """The database file of an SQLite ``url`` (None for another database, an in-memory
    one, a ``file:`` URI or no URL at all)."""
    try:
        parsed = make_url(url)
    except ArgumentError:
        return None
    database = parsed.database
    if parsed.get_backend_name() != "sqlite" or database in (None, "", ":memory:"):
        return None
    return None if database.startswith("file:") else database


def make_engine(url: str) -> Engine:
    """An engine with the KB's connection settings for ``url``."""
    if url.startswith("sqlite"):
        engine = create_engine(url, connect_args={"timeout": BUSY_TIMEOUT_MS / 1000})
        _configure_sqlite(engine)
        return engine
    return create_engine(url, pool_pre_ping=True, isolation_level="READ COMMITTED")


def _configure_sqlite(engine: Engine) -> None:
    @event.listens_for(engine, "connect")
    def _on_connect(dbapi_conn: sqlite3.Connection, _record: object) -> None:
        dbapi_conn.isolation_level = None  # we emit BEGIN ourselves
        cur = dbapi_conn.cursor()
        cur.execute(f"PRAGMA busy_timeout = {BUSY_TIMEOUT_MS}")
        if engine.url.database not in (None, "", ":memory:"):
            cur.execute("PRAGMA journal_mode = WAL")
        cur.execute("PRAGMA synchronous = NORMAL")
        cur.execute(f"PRAGMA cache_size = -{SQLITE_CACHE_KB}")
        cur.execute("PRAGMA foreign_keys = ON")
        cur.close()

    @event.listens_for(engine, "begin")
    def _on_begin(conn: Connection) -> None:
        mode = conn.get_execution_options().get("sqlite_begin", "IMMEDIATE")
        conn.exec_driver_sql(f"BEGIN {mode}")


def is_retryable(exc: OperationalError) -> bool:
    """Whether ``exc`` is lock contention after which the transaction was rolled back."""
    if getattr(exc.orig, "sqlstate", None) in RETRY_SQLSTATES:
        return True
    if isinstance(exc.orig, sqlite3.OperationalError):
        text_ = str(exc.orig).lower()
        return "locked" in text_ or "busy" in text_
    return False


def with_retry(fn: Callable[[], T]) -> T:
    """Run ``fn`` (one whole transaction), retrying lock contention with backoff."""
    delay = 0.02
    for attempt in range(RETRIES):
        try:
            return fn()
        except OperationalError as exc:
            if not is_retryable(exc) or attempt == RETRIES - 1:
                raise
            time.sleep(delay * (1 + random.random()))
            delay = min(delay * 2, 2.0)
    raise AssertionError("unreachable")


@contextmanager
def write_connection(engine: Engine) -> Iterator[Connection]:
    """A connection inside one write transaction: the KB's single writer."""
    with engine.connect() as conn, conn.begin():
        if conn.dialect.name == "postgresql":
            conn.execute(text("SELECT pg_advisory_xact_lock(:key)"), {"key": WRITE_LOCK})
        yield conn


@contextmanager
def read_connection(engine: Engine) -> Iterator[Connection]:
    """A connection inside one read transaction: a consistent snapshot."""
    options = {"sqlite_begin": "DEFERRED"}
    if engine.dialect.name == "postgresql":
        options = {"isolation_level": "REPEATABLE READ", "postgresql_readonly": True}
    with engine.connect().execution_options(**options) as conn, conn.begin():
        yield conn
