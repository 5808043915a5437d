"""The KB's narrow table schema (SQLAlchemy Core, portable SQLite / PostgreSQL).

Every row of ``arguments``, ``relations`` and ``facts`` is written once and
carries the transaction that created it (``created_tx``) and, once retracted,
the transaction that retracted it (``retracted_tx``).  A row is *live* while
``retracted_tx`` is NULL.  Rows are never updated except to set
``retracted_tx``; bringing a retracted row back (undo of a retraction) inserts
a fresh copy.  So the state at any revision R is exactly the rows with
``created_tx <= R`` and (``retracted_tx`` NULL or ``> R``), and undo is the
inverse of a transaction's row effects.

**Argument keys** (schema version 2).  Every argument name of a framework has
one integer ``arg_key`` for ever: the first row made for the name takes the
framework's ``next_key``, and every later row of the same name (a copy
restored by undo, or the name added again after a retraction) carries the same
key.  Relations name their endpoints by these keys (``src_key``, ``dst_key``),
so a restored argument copy keeps its relations valid, exactly as naming them
by argument name did in version 1, while the relation table and its indexes
hold integers (bulk import and snapshots of million-argument frameworks stay
fast).  Within a framework name ↔ key is a bijection; with the unique index on
live ``(framework_id, arg_key)`` it makes live names unique.

Revisions are transaction ids: a global, strictly increasing counter, handed
out in commit order (one writer at a time, :mod:`kb.engine`).
"""

from __future__ import annotations

from sqlalchemy import (
    Column,
    Float,
    ForeignKey,
    Index,
    Integer,
    MetaData,
    String,
    Table,
    Text,
    UniqueConstraint,
)

metadata = MetaData()

schema_version = Table(
    "schema_version",
    metadata,
    Column("version", Integer, primary_key=True, autoincrement=False),
    Column("applied", String(40), nullable=False),
)

transactions = Table(
    "transactions",
    metadata,
    Column("txid", Integer, primary_key=True, autoincrement=True),
    Column("actor", Text, nullable=False),
    Column("source", String(20), nullable=False),
    Column("time", String(40), nullable=False),
    Column("note", Text),
    Column("undoes", Integer),
)

frameworks = Table(
    "frameworks",
    metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("name", Text, nullable=False),
    Column("created_tx", Integer, ForeignKey("transactions.txid"), nullable=False),
    Column("revision", Integer, nullable=False),
    Column("next_key", Integer, nullable=False, server_default="1"),
    UniqueConstraint("name", name="uq_framework_name"),
)

arguments = Table(
    "arguments",
    metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("framework_id", Integer, ForeignKey("frameworks.id"), nullable=False),
    Column("arg_key", Integer, nullable=False),
    Column("name", Text, nullable=False),
    Column("label", Text),
    Column("premises", Text),  # JSON list of premise / precondition items
    Column("conclusion", Text),
    Column("weight", Float),
    Column("kind", Text),
    Column("source", String(20), nullable=False),
    Column("actor", Text),
    Column("created_tx", Integer, nullable=False),
    Column("retracted_tx", Integer),
)
Index("ix_arguments_name", arguments.c.framework_id, arguments.c.name)
Index(
    "uq_live_argument",
    arguments.c.framework_id,
    arguments.c.arg_key,
    unique=True,
    sqlite_where=arguments.c.retracted_tx.is_(None),
    postgresql_where=arguments.c.retracted_tx.is_(None),
)
Index("ix_arguments_created", arguments.c.created_tx)
Index("ix_arguments_retracted", arguments.c.retracted_tx)

relations = Table(
    "relations",
    metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("framework_id", Integer, ForeignKey("frameworks.id"), nullable=False),
    Column("kind", String(10), nullable=False),  # attack | support
    Column("src_key", Integer, nullable=False),
    Column("dst_key", Integer, nullable=False),
    Column("weight", Float),
    Column("provenance", String(20), nullable=False),
    Column("actor", Text),
    Column("created_tx", Integer, nullable=False),
    Column("retracted_tx", Integer),
)
Index(
    "uq_live_relation",
    relations.c.framework_id,
    relations.c.kind,
    relations.c.src_key,
    relations.c.dst_key,
    unique=True,
    sqlite_where=relations.c.retracted_tx.is_(None),
    postgresql_where=relations.c.retracted_tx.is_(None),
)
Index(
    "ix_live_relation_dst",
    relations.c.framework_id,
    relations.c.dst_key,
    sqlite_where=relations.c.retracted_tx.is_(None),
    postgresql_where=relations.c.retracted_tx.is_(None),
)
Index("ix_relations_created", relations.c.created_tx)
Index("ix_relations_retracted", relations.c.retracted_tx)

facts = Table(
    "facts",
    metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("framework_id", Integer, ForeignKey("frameworks.id")),
    Column("subject", Text, nullable=False),
    Column("predicate", Text, nullable=False),
    Column("object", Text, nullable=False),
    Column("confidence", Float),
    Column("provenance", String(20), nullable=False),
    Column("actor", Text),
    Column("created_tx", Integer, nullable=False),
    Column("retracted_tx", Integer),
)
Index("ix_facts_subject", facts.c.subject)
Index("ix_facts_predicate", facts.c.predicate)  # a saved model's facts (version 3)

changes = Table(
    "changes",
    metadata,
    Column("seq", Integer, primary_key=True, autoincrement=True),
    Column("txid", Integer, ForeignKey("transactions.txid"), nullable=False),
    Column("op", String(40), nullable=False),
    Column("framework", Text),
    Column("before", Text),  # JSON
    Column("after", Text),  # JSON
    Column("actor", Text, nullable=False),
    Column("time", String(40), nullable=False),
)
Index("ix_changes_txid", changes.c.txid)

LIVE_TABLES = {"argument": arguments, "relation": relations, "fact": facts}
