"""The KB's narrow table schema (SQLAlchemy Core, portable SQLite / PostgreSQL).

Every row of ``arguments``, ``relations`` and ``facts`` is written once and
carries the transaction that created it (``created_tx``) and, once retracted,
the transaction that retracted it (``retracted_tx``).  A row is *live* while
``retracted_tx`` is NULL.  Rows are never updated except to set
``retracted_tx``; bringing a retracted row back (undo of a retraction) inserts
a fresh copy.  So the state at any revision R is exactly the rows with
``created_tx <= R`` and (``retracted_tx`` NULL or ``> R``), and undo is the
inverse of a transaction's row effects.  Relations name their endpoints by
argument *name*, so a restored argument copy keeps its relations valid.

Revisions are transaction ids: a global, strictly increasing counter.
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
    Column("actor", String(200), nullable=False),
    Column("source", String(20), nullable=False),
    Column("time", String(40), nullable=False),
    Column("note", Text),
    Column("undoes", Integer),
)

frameworks = Table(
    "frameworks",
    metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("name", String(400), nullable=False),
    Column("created_tx", Integer, ForeignKey("transactions.txid"), nullable=False),
    Column("revision", Integer, nullable=False),
    UniqueConstraint("name", name="uq_framework_name"),
)

arguments = Table(
    "arguments",
    metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("framework_id", Integer, ForeignKey("frameworks.id"), nullable=False),
    Column("name", Text, nullable=False),
    Column("label", Text),
    Column("premises", Text),  # JSON list of premise / precondition items
    Column("conclusion", Text),
    Column("weight", Float),
    Column("kind", String(100)),
    Column("source", String(20), nullable=False),
    Column("actor", String(200)),
    Column("created_tx", Integer, nullable=False),
    Column("retracted_tx", Integer),
)
Index(
    "uq_live_argument",
    arguments.c.framework_id,
    arguments.c.name,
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
    Column("src", Text, nullable=False),
    Column("dst", Text, nullable=False),
    Column("weight", Float),
    Column("provenance", String(20), nullable=False),
    Column("actor", String(200)),
    Column("created_tx", Integer, nullable=False),
    Column("retracted_tx", Integer),
)
Index(
    "uq_live_relation",
    relations.c.framework_id,
    relations.c.kind,
    relations.c.src,
    relations.c.dst,
    unique=True,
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
    Column("actor", String(200)),
    Column("created_tx", Integer, nullable=False),
    Column("retracted_tx", Integer),
)
Index("ix_facts_subject", facts.c.subject)

changes = Table(
    "changes",
    metadata,
    Column("seq", Integer, primary_key=True, autoincrement=True),
    Column("txid", Integer, ForeignKey("transactions.txid"), nullable=False),
    Column("op", String(40), nullable=False),
    Column("framework", String(400)),
    Column("before", Text),  # JSON
    Column("after", Text),  # JSON
    Column("actor", String(200), nullable=False),
    Column("time", String(40), nullable=False),
)
Index("ix_changes_txid", changes.c.txid)

LIVE_TABLES = {"argument": arguments, "relation": relations, "fact": facts}
