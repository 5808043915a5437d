"""Numbered, idempotent schema migrations (SQLite and PostgreSQL).

``MIGRATIONS[i]`` upgrades a database from version ``i + 1`` to ``i + 2``
(version 1 is the initial schema, which only databases made before version 2
carry); the applied versions are recorded in ``schema_version``.  A new,
empty database gets the current :mod:`kb.schema` directly and is stamped with
every version.  Running :func:`migrate` on an up-to-date database does
nothing, and every migration runs inside the caller's write transaction (the
KB's single writer, :mod:`kb.engine`), so concurrent openers never race.

Versions:

1. the initial schema: relations name their endpoints by argument name;
2. integer argument keys (``arguments.arg_key``, ``frameworks.next_key``,
   ``relations.src_key`` / ``dst_key``, see :mod:`kb.schema`), and free-length
   text for names and actors (PostgreSQL enforced the old ``VARCHAR(n)``);
3. an index on ``facts.predicate``: every save of a perception model reads its
   facts by predicate (:mod:`perception.model_facts`), which otherwise scans
   every fact perception ever wrote (``bench/model_save.py``).
"""

from __future__ import annotations

from collections.abc import Callable
from datetime import UTC, datetime

from sqlalchemy import Connection, Index, inspect, select

from kb import schema as s

TEXT_COLUMNS = {
    "transactions": ("actor",),
    "frameworks": ("name",),
    "arguments": ("kind", "actor"),
    "relations": ("actor",),
    "facts": ("actor",),
    "changes": ("framework", "actor"),
}
"""Version-1 ``VARCHAR(n)`` columns that version 2 makes ``TEXT`` (PostgreSQL only:
SQLite never enforced the lengths)."""


def _index(table: object, name: str) -> Index:
    return next(ix for ix in table.indexes if ix.name == name)


def _integer_argument_keys(conn: Connection) -> None:
    """Migration 1 → 2: integer argument keys; relations by key; text columns.

    An argument's key is the smallest row id among the rows of its name, so
    every copy of a name shares it; ``next_key`` continues after the largest.
    """
    run = conn.exec_driver_sql
    pg = conn.dialect.name == "postgresql"
    run("ALTER TABLE frameworks ADD COLUMN next_key INTEGER NOT NULL DEFAULT 1")
    run("ALTER TABLE arguments ADD COLUMN arg_key INTEGER")
    run("DROP INDEX uq_live_argument")
    _index(s.arguments, "ix_arguments_name").create(conn)
    run(
        "UPDATE arguments SET arg_key = (SELECT MIN(a.id) FROM arguments a"
        " WHERE a.framework_id = arguments.framework_id AND a.name = arguments.name)"
    )
    run(
        "UPDATE frameworks SET next_key = 1 + COALESCE("
        "(SELECT MAX(a.arg_key) FROM arguments a WHERE a.framework_id = frameworks.id), 0)"
    )
    _index(s.arguments, "uq_live_argument").create(conn)
    run("ALTER TABLE relations ADD COLUMN src_key INTEGER")
    run("ALTER TABLE relations ADD COLUMN dst_key INTEGER")
    for end in ("src", "dst"):
        run(
            f"UPDATE relations SET {end}_key = (SELECT MIN(a.arg_key) FROM arguments a"
            f" WHERE a.framework_id = relations.framework_id AND a.name = relations.{end})"
        )
    run("DROP INDEX uq_live_relation")
    run("ALTER TABLE relations DROP COLUMN src")
    run("ALTER TABLE relations DROP COLUMN dst")
    for name in ("uq_live_relation", "ix_live_relation_dst"):
        _index(s.relations, name).create(conn)
    if pg:  # SQLite cannot add NOT NULL columns without a default, nor retype columns
        for table, column in (("arguments", "arg_key"), ("relations", "src_key"),
                              ("relations", "dst_key")):  # fmt: skip
            run(f"ALTER TABLE {table} ALTER COLUMN {column} SET NOT NULL")
        for table, columns in TEXT_COLUMNS.items():
            for column in columns:
                run(f"ALTER TABLE {table} ALTER COLUMN {column} TYPE TEXT")


def _facts_by_predicate(conn: Connection) -> None:
    """Migration 2 → 3: the index on ``facts.predicate``."""
    _index(s.facts, "ix_facts_predicate").create(conn)


MIGRATIONS: list[Callable[[Connection], None]] = [_integer_argument_keys, _facts_by_predicate]
LATEST = len(MIGRATIONS) + 1


def current_version(conn: Connection) -> int:
    """The schema version of the database (0: no KB tables yet)."""
    if not inspect(conn).has_table("schema_version"):
        return 0
    versions = conn.execute(select(s.schema_version.c.version)).scalars().all()
    return max(versions, default=0)


def _stamp(conn: Connection, versions: range) -> None:
    applied = datetime.now(UTC).isoformat(timespec="seconds")
    for number in versions:
        conn.execute(s.schema_version.insert().values(version=number, applied=applied))


def migrate(conn: Connection) -> int:
    """Create or upgrade the schema inside the caller's transaction; returns the version."""
    version = current_version(conn)
    if version == 0:
        s.metadata.create_all(conn, checkfirst=True)
        _stamp(conn, range(1, LATEST + 1))
        return LATEST
    for number in range(version + 1, LATEST + 1):
        MIGRATIONS[number - 2](conn)
        _stamp(conn, range(number, number + 1))
    return LATEST
