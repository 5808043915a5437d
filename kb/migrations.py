"""Numbered, idempotent schema migrations (SQLite and PostgreSQL).

``MIGRATIONS[i]`` upgrades a database from version ``i`` to ``i + 1``; the
applied versions are recorded in ``schema_version``.  Running :func:`migrate`
on an up-to-date database does nothing.
"""

from __future__ import annotations

from collections.abc import Callable
from datetime import UTC, datetime

from sqlalchemy import Connection, inspect, select

from kb.schema import metadata, schema_version


def _create_initial_schema(conn: Connection) -> None:
    """Migration 1: every table and index of :mod:`kb.schema` version 1."""
    metadata.create_all(conn, checkfirst=True)


MIGRATIONS: list[Callable[[Connection], None]] = [_create_initial_schema]
LATEST = len(MIGRATIONS)


def current_version(conn: Connection) -> int:
    if not inspect(conn).has_table("schema_version"):
        return 0
    versions = conn.execute(select(schema_version.c.version)).scalars().all()
    return max(versions, default=0)


def migrate(conn: Connection) -> int:
    """Apply the missing migrations inside the caller's transaction; returns the version."""
    version = current_version(conn)
    for number in range(version + 1, LATEST + 1):
        MIGRATIONS[number - 1](conn)
        conn.execute(
            schema_version.insert().values(
                version=number, applied=datetime.now(UTC).isoformat(timespec="seconds")
            )
        )
    return LATEST
