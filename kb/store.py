"""The persistent graph knowledge base: frameworks, arguments, relations, facts, change log.

``KnowledgeBase`` is the only place in seewhy that touches storage (DESIGN.md).
Every change happens inside one transaction (:meth:`KnowledgeBase.transaction`),
gets a transaction id that is also the framework's new revision, and is
written to the append-only change log with its actor, time and source.
A refused change (integrity, duplicate, stale revision, bad import) raises a
:class:`~kb.errors.KBError` and rolls the whole transaction back.

Row lifecycle and undo: see :mod:`kb.schema`.
"""

from __future__ import annotations

import getpass
import json
import os
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import Any

import numpy as np
from sqlalchemy import Connection, and_, func, or_, select, update

from kb import schema as s
from kb.engine import make_engine, read_connection, resolve_url, with_retry, write_connection
from kb.errors import DuplicateError, IntegrityError, KBError, NotFoundError, StaleRevisionError
from kb.formats.document import (
    RELATION_KINDS,
    SOURCES,
    ArgumentRecord,
    Document,
    RelationRecord,
)
from kb.migrations import migrate
from reasoning.framework import AF, BAF

ARGUMENT_FIELDS = ("name", "label", "conclusion", "weight", "kind", "source", "actor")
SUMMARY_LIMIT = 100  # names listed in one summarised change-log entry


def default_actor() -> str:
    """``$SEEWHY_ACTOR``, else the login name."""
    try:
        return os.environ.get("SEEWHY_ACTOR") or getpass.getuser()
    except (KeyError, OSError):
        return "seewhy"


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="microseconds")


@dataclass(frozen=True)
class Change:
    """One entry of the append-only change log."""

    seq: int
    txid: int
    op: str
    framework: str | None
    before: Any
    after: Any
    actor: str
    time: str


@dataclass(frozen=True)
class TransactionInfo:
    """One committed transaction (a revision)."""

    txid: int
    actor: str
    source: str
    time: str
    note: str | None
    undoes: int | None


def _live_at(table, revision: int | None):
    """Rows of ``table`` that exist at ``revision`` (now when None)."""
    if revision is None:
        return table.c.retracted_tx.is_(None)
    return and_(
        table.c.created_tx <= revision,
        or_(table.c.retracted_tx.is_(None), table.c.retracted_tx > revision),
    )


def _argument_record(row: Any) -> ArgumentRecord:
    return ArgumentRecord(
        name=row.name,
        label=row.label,
        premises=tuple(json.loads(row.premises)) if row.premises else (),
        conclusion=row.conclusion,
        weight=row.weight,
        kind=row.kind,
        source=row.source,
        actor=row.actor,
    )


def _relation_record(row: Any) -> RelationRecord:
    return RelationRecord(row.kind, row.src, row.dst, row.weight, row.provenance)


class Transaction:
    """The write operations of one KB transaction; obtain via ``KnowledgeBase.transaction``."""

    def __init__(self, conn: Connection, txid: int, actor: str, source: str) -> None:
        self.conn, self.txid, self.actor, self.source = conn, txid, actor, source
        self._touched: dict[int, str] = {}

    # -- frameworks --------------------------------------------------------------
    def _framework_row(self, name: str) -> Any:
        return self.conn.execute(
            select(s.frameworks).where(s.frameworks.c.name == name)
        ).one_or_none()

    def framework_id(self, name: str, *, create: bool = False) -> int:
        """Id of framework ``name``; with ``create`` it is made when missing."""
        row = self._framework_row(name)
        if row is not None:
            self._touched[row.id] = name
            return row.id
        if not create:
            raise NotFoundError(f"no framework named {name!r}")
        if not name or not name.strip():
            raise IntegrityError("framework name must not be empty")
        fid = self.conn.execute(
            s.frameworks.insert().values(name=name, created_tx=self.txid, revision=self.txid)
        ).inserted_primary_key[0]
        self._log("create_framework", name, None, {"name": name})
        self._touched[fid] = name
        return fid

    def create_framework(self, name: str) -> None:
        """Create the empty framework ``name``; an existing name is refused."""
        if self._framework_row(name) is not None:
            raise DuplicateError(f"framework {name!r} already exists")
        self.framework_id(name, create=True)

    def check_revision(self, framework: str, expected: int | None) -> None:
        """Refuse the transaction when ``framework`` moved past revision ``expected``."""
        if expected is None:
            return
        row = self.conn.execute(
            select(s.frameworks.c.revision)
            .where(s.frameworks.c.name == framework)
            .with_for_update()
        ).one_or_none()
        actual = 0 if row is None else row.revision
        if actual != expected:
            raise StaleRevisionError(framework, expected, actual)

    # -- change log --------------------------------------------------------------
    def _log(self, op: str, framework: str | None, before: Any, after: Any) -> None:
        self.conn.execute(
            s.changes.insert().values(
                txid=self.txid,
                op=op,
                framework=framework,
                before=None if before is None else json.dumps(before, sort_keys=True),
                after=None if after is None else json.dumps(after, sort_keys=True),
                actor=self.actor,
                time=_now(),
            )
        )

    # -- arguments ---------------------------------------------------------------
    def _live_argument(self, fid: int, name: str) -> Any:
        return self.conn.execute(
            select(s.arguments).where(
                s.arguments.c.framework_id == fid,
                s.arguments.c.name == name,
                s.arguments.c.retracted_tx.is_(None),
            )
        ).one_or_none()

    def add_argument(
        self,
        framework: str,
        name: str,
        *,
        label: str | None = None,
        premises: Sequence[str] = (),
        conclusion: str | None = None,
        weight: float | None = None,
        kind: str | None = None,
        source: str | None = None,
        create_framework: bool = True,
    ) -> None:
        """Add a live argument ``name`` to ``framework`` (created on first use)."""
        source = source or self.source
        _check_source(source)
        if not isinstance(name, str) or not name.strip():
            raise IntegrityError("argument name must be a non-empty string")
        fid = self.framework_id(framework, create=create_framework)
        if self._live_argument(fid, name) is not None:
            raise DuplicateError(f"argument {name!r} already exists in framework {framework!r}")
        values = {
            "name": name,
            "label": label,
            "premises": json.dumps(list(premises)) if premises else None,
            "conclusion": conclusion,
            "weight": weight,
            "kind": kind,
            "source": source,
            "actor": self.actor,
        }
        self.conn.execute(
            s.arguments.insert().values(framework_id=fid, created_tx=self.txid, **values)
        )
        self._log("add_argument", framework, None, values)

    def retract_argument(self, framework: str, name: str) -> None:
        """Soft-delete an argument and, with it, every live relation touching it."""
        fid = self.framework_id(framework)
        row = self._live_argument(fid, name)
        if row is None:
            raise NotFoundError(f"no live argument {name!r} in framework {framework!r}")
        for rel in self._live_relations_touching(fid, name):
            self._retract_relation_row(framework, rel)
        self.conn.execute(
            update(s.arguments).where(s.arguments.c.id == row.id).values(retracted_tx=self.txid)
        )
        self._log("retract_argument", framework, _argument_record(row).__dict__, None)

    # -- relations ---------------------------------------------------------------
    def _live_relations_touching(self, fid: int, name: str) -> list[Any]:
        r = s.relations
        return self.conn.execute(
            select(r).where(
                r.c.framework_id == fid,
                r.c.retracted_tx.is_(None),
                or_(r.c.src == name, r.c.dst == name),
            )
        ).all()

    def _live_relation(self, fid: int, kind: str, src: str, dst: str) -> Any:
        r = s.relations
        return self.conn.execute(
            select(r).where(
                r.c.framework_id == fid,
                r.c.kind == kind,
                r.c.src == src,
                r.c.dst == dst,
                r.c.retracted_tx.is_(None),
            )
        ).one_or_none()

    def add_relation(
        self,
        framework: str,
        kind: str,
        src: str,
        dst: str,
        *,
        weight: float | None = None,
        provenance: str | None = None,
    ) -> None:
        """Add an attack or support between two live arguments of ``framework``."""
        provenance = provenance or self.source
        _check_source(provenance)
        if kind not in RELATION_KINDS:
            raise IntegrityError(f"relation kind must be attack or support, not {kind!r}")
        fid = self.framework_id(framework)
        for end in (src, dst):
            if self._live_argument(fid, end) is None:
                raise IntegrityError(
                    f"{kind} {src!r} -> {dst!r}: no live argument {end!r} "
                    f"in framework {framework!r}"
                )
        if self._live_relation(fid, kind, src, dst) is not None:
            raise DuplicateError(f"{kind} {src!r} -> {dst!r} already exists in {framework!r}")
        values = {"kind": kind, "src": src, "dst": dst, "weight": weight, "provenance": provenance}
        self.conn.execute(
            s.relations.insert().values(
                framework_id=fid, actor=self.actor, created_tx=self.txid, **values
            )
        )
        self._log(f"add_{kind}", framework, None, values)

    def retract_relation(self, framework: str, kind: str, src: str, dst: str) -> None:
        """Soft-delete the live ``kind`` relation ``src -> dst``."""
        fid = self.framework_id(framework)
        row = self._live_relation(fid, kind, src, dst)
        if row is None:
            raise NotFoundError(f"no live {kind} {src!r} -> {dst!r} in framework {framework!r}")
        self._retract_relation_row(framework, row)

    def _retract_relation_row(self, framework: str, row: Any) -> None:
        self.conn.execute(
            update(s.relations).where(s.relations.c.id == row.id).values(retracted_tx=self.txid)
        )
        self._log(f"retract_{row.kind}", framework, _relation_record(row).__dict__, None)

    # -- facts -------------------------------------------------------------------
    def add_fact(
        self,
        subject: str,
        predicate: str,
        obj: str,
        *,
        confidence: float | None = None,
        provenance: str = "perception",
        framework: str | None = None,
    ) -> int:
        """Record a fact ``(subject, predicate, object)``; returns its id."""
        _check_source(provenance)
        fid = None if framework is None else self.framework_id(framework, create=True)
        values = {
            "subject": subject,
            "predicate": predicate,
            "object": obj,
            "confidence": confidence,
            "provenance": provenance,
        }
        fact_id = self.conn.execute(
            s.facts.insert().values(
                framework_id=fid, actor=self.actor, created_tx=self.txid, **values
            )
        ).inserted_primary_key[0]
        self._log("add_fact", framework, None, {"id": fact_id, **values})
        return fact_id

    def retract_fact(self, fact_id: int) -> None:
        row = self.conn.execute(
            select(s.facts).where(s.facts.c.id == fact_id, s.facts.c.retracted_tx.is_(None))
        ).one_or_none()
        if row is None:
            raise NotFoundError(f"no live fact with id {fact_id}")
        self.conn.execute(
            update(s.facts).where(s.facts.c.id == fact_id).values(retracted_tx=self.txid)
        )
        self._log("retract_fact", None, {"id": fact_id, "subject": row.subject}, None)

    # -- bulk import -------------------------------------------------------------
    def import_document(self, doc: Document, framework: str | None = None) -> tuple[int, int]:
        """Insert every argument and relation of ``doc`` in this transaction.

        The document is validated completely before anything is written: names
        must be non-empty and not already live in the framework, relations must
        join arguments of the document or live arguments of the framework.
        Duplicate relations inside the document collapse.  Returns the counts
        ``(arguments, relations)`` inserted.
        """
        name = framework or doc.name
        fid = self.framework_id(name, create=True)
        existing = set(
            self.conn.execute(
                select(s.arguments.c.name).where(
                    s.arguments.c.framework_id == fid, s.arguments.c.retracted_tx.is_(None)
                )
            ).scalars()
        )
        arg_rows = _validated_argument_rows(doc, existing, fid, self.txid, self.actor)
        known = existing.union(row[1] for row in arg_rows)
        rel_rows = _validated_relation_rows(doc, known, existing, fid, self.txid, self.actor, self)
        _bulk_insert(self.conn, s.arguments, ARG_COLUMNS, arg_rows)
        _bulk_insert(self.conn, s.relations, REL_COLUMNS, rel_rows)
        self._log(
            "import",
            name,
            None,
            {"arguments": len(arg_rows), "relations": len(rel_rows), "source": doc.name},
        )
        return len(arg_rows), len(rel_rows)

    # -- undo --------------------------------------------------------------------
    def undo(self, txid: int) -> dict[str, Any]:
        """Apply the inverse of transaction ``txid``: what it created is retracted,
        what it retracted is restored (as fresh copies).  Returns a summary."""
        known = self.conn.execute(
            select(s.transactions.c.txid).where(s.transactions.c.txid == txid)
        ).one_or_none()
        if known is None or txid == self.txid:
            raise NotFoundError(f"no transaction {txid}")
        summary: dict[str, Any] = {"undoes": txid, "retracted": {}, "restored": {}}
        for entity, table in s.LIVE_TABLES.items():
            created = self.conn.execute(
                select(table).where(table.c.created_tx == txid, table.c.retracted_tx.is_(None))
            ).all()
            self.conn.execute(
                update(table)
                .where(table.c.created_tx == txid, table.c.retracted_tx.is_(None))
                .values(retracted_tx=self.txid)
            )
            summary["retracted"][entity] = _describe(entity, created)
            self._touch_rows(created)
        # restore arguments before the relations that need them
        for entity, table in s.LIVE_TABLES.items():
            gone = self.conn.execute(
                select(table).where(table.c.retracted_tx == txid).order_by(table.c.id)
            ).all()
            for row in gone:
                self._restore(entity, table, row)
            summary["restored"][entity] = _describe(entity, gone)
            self._touch_rows(gone)
        frameworks = sorted(set(self._touched.values()))
        self._log("undo", ",".join(frameworks) or None, {"txid": txid}, summary)
        return summary

    def _touch_rows(self, rows: Iterable[Any]) -> None:
        ids = {row.framework_id for row in rows if row.framework_id is not None}
        for fid in ids - self._touched.keys():
            self._touched[fid] = self.conn.execute(
                select(s.frameworks.c.name).where(s.frameworks.c.id == fid)
            ).scalar_one()

    def _restore(self, entity: str, table: Any, row: Any) -> None:
        if entity == "argument" and self._live_argument(row.framework_id, row.name) is not None:
            raise IntegrityError(f"cannot undo: argument {row.name!r} exists again")
        if entity == "relation":
            for end in (row.src, row.dst):
                if self._live_argument(row.framework_id, end) is None:
                    raise IntegrityError(
                        f"cannot undo: {row.kind} {row.src!r} -> {row.dst!r} needs argument "
                        f"{end!r}, which is no longer live"
                    )
            if self._live_relation(row.framework_id, row.kind, row.src, row.dst) is not None:
                raise IntegrityError(f"cannot undo: {row.kind} {row.src!r} -> {row.dst!r} exists")
        values = {
            c.name: getattr(row, c.name)
            for c in table.columns
            if c.name not in ("id", "created_tx", "retracted_tx")
        }
        self.conn.execute(table.insert().values(created_tx=self.txid, **values))

    def finish(self) -> None:
        """Stamp every framework this transaction touched with the new revision."""
        if self._touched:
            self.conn.execute(
                update(s.frameworks)
                .where(s.frameworks.c.id.in_(list(self._touched)))
                .values(revision=self.txid)
            )


def _describe(entity: str, rows: Sequence[Any]) -> dict[str, Any]:
    if entity == "argument":
        names = [r.name for r in rows]
    elif entity == "relation":
        names = [f"{r.kind} {r.src} -> {r.dst}" for r in rows]
    else:
        names = [f"fact {r.id}" for r in rows]
    return {"count": len(rows), "items": names[:SUMMARY_LIMIT]}


def _check_source(source: str) -> None:
    if source not in SOURCES:
        raise IntegrityError(f"source must be one of {', '.join(SOURCES)}, not {source!r}")


ARG_COLUMNS = (
    "framework_id",
    "name",
    "label",
    "premises",
    "conclusion",
    "weight",
    "kind",
    "source",
    "actor",
    "created_tx",
)
REL_COLUMNS = (
    "framework_id",
    "kind",
    "src",
    "dst",
    "weight",
    "provenance",
    "actor",
    "created_tx",
)


def _validated_argument_rows(
    doc: Document, existing: set[str], fid: int, txid: int, actor: str
) -> list[tuple]:
    seen: set[str] = set()
    rows = []
    for arg in doc.arguments:
        if not isinstance(arg.name, str) or not arg.name.strip():
            raise IntegrityError("import: argument name must be a non-empty string")
        if arg.name in seen:
            raise DuplicateError(f"import: argument {arg.name!r} appears twice in the document")
        if arg.name in existing:
            raise DuplicateError(f"import: argument {arg.name!r} already exists")
        _check_source(arg.source)
        seen.add(arg.name)
        premises = json.dumps(list(arg.premises)) if arg.premises else None
        rows.append(
            (
                fid,
                arg.name,
                arg.label,
                premises,
                arg.conclusion,
                arg.weight,
                arg.kind,
                arg.source,
                arg.actor or actor,
                txid,
            )
        )
    return rows


def _validated_relation_rows(
    doc: Document,
    known: set[str],
    existing: set[str],
    fid: int,
    txid: int,
    actor: str,
    tx: Transaction,
) -> list[tuple]:
    seen: set[tuple[str, str, str]] = set()
    rows = []
    for rel in doc.relations:
        if rel.kind not in RELATION_KINDS:
            raise IntegrityError(f"import: relation kind must be attack or support: {rel.kind!r}")
        for end in (rel.src, rel.dst):
            if end not in known:
                raise IntegrityError(
                    f"import: {rel.kind} {rel.src!r} -> {rel.dst!r} names unknown argument {end!r}"
                )
        key = (rel.kind, rel.src, rel.dst)
        if key in seen:
            continue
        if rel.src in existing and rel.dst in existing and tx._live_relation(fid, *key):
            continue  # already live in the KB: importing it again changes nothing
        _check_source(rel.provenance)
        seen.add(key)
        rows.append((fid, rel.kind, rel.src, rel.dst, rel.weight, rel.provenance, actor, txid))
    return rows


def _bulk_insert(conn: Connection, table: Any, columns: Sequence[str], rows: list[tuple]) -> None:
    """Insert many rows fast: the DB-API ``executemany`` on SQLite, Core elsewhere."""
    if not rows:
        return
    if conn.dialect.name == "sqlite":
        marks = ", ".join("?" for _ in columns)
        sql = f"INSERT INTO {table.name} ({', '.join(columns)}) VALUES ({marks})"
        cursor = conn.connection.driver_connection.cursor()
        cursor.executemany(sql, rows)
        cursor.close()
    else:
        conn.execute(table.insert(), [dict(zip(columns, row, strict=True)) for row in rows])


class KnowledgeBase:
    """A seewhy knowledge base at ``url`` (default ``$SEEWHY_KB`` or ``sqlite:///seewhy.db``)."""

    def __init__(self, url: str | None = None) -> None:
        self.url = resolve_url(url)
        self.engine = make_engine(self.url)
        with_retry(self._migrate)

    def _migrate(self) -> None:
        with write_connection(self.engine) as conn:
            migrate(conn)

    def close(self) -> None:
        self.engine.dispose()

    def __enter__(self) -> KnowledgeBase:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- writing -----------------------------------------------------------------
    @contextmanager
    def transaction(
        self,
        actor: str | None = None,
        source: str = "expert",
        note: str | None = None,
        *,
        undoes: int | None = None,
    ) -> Iterator[Transaction]:
        """One write transaction: everything inside commits together or not at all.

        Lock contention is handled by ``busy_timeout`` on SQLite; to retry a whole
        transaction use the single-operation methods, which go through
        :func:`kb.engine.with_retry`.
        """
        _check_source(source)
        actor = actor or default_actor()
        with write_connection(self.engine) as conn:
            txid = conn.execute(
                s.transactions.insert().values(
                    actor=actor, source=source, time=_now(), note=note, undoes=undoes
                )
            ).inserted_primary_key[0]
            tx = Transaction(conn, txid, actor, source)
            yield tx
            tx.finish()

    def _write(
        self,
        op: str,
        args: tuple,
        kwargs: dict[str, Any],
        *,
        framework: str | None = None,
        actor: str | None = None,
        source: str = "expert",
        note: str | None = None,
        expected_revision: int | None = None,
    ) -> int:
        """Run ``Transaction.<op>(*args, **kwargs)`` in its own transaction, with retry,
        after checking ``framework``'s revision against ``expected_revision``."""

        def run() -> int:
            undoes = args[0] if op == "undo" else None
            with self.transaction(actor, source, note, undoes=undoes) as tx:
                if framework is not None:
                    tx.check_revision(framework, expected_revision)
                getattr(tx, op)(*args, **kwargs)
                return tx.txid

        return with_retry(run)

    def create_framework(self, name: str, **meta: Any) -> int:
        """Create an empty framework; returns the transaction id (its first revision)."""
        return self._write("create_framework", (name,), {}, **meta)

    def add_argument(self, framework: str, name: str, **opts: Any) -> int:
        """Add an argument (see :meth:`Transaction.add_argument`); returns the txid."""
        meta, rest = _split_opts(opts)
        return self._write("add_argument", (framework, name), rest, framework=framework, **meta)

    def retract_argument(self, framework: str, name: str, **meta: Any) -> int:
        """Retract an argument and its relations; returns the txid."""
        return self._write("retract_argument", (framework, name), {}, framework=framework, **meta)

    def add_relation(self, framework: str, kind: str, src: str, dst: str, **opts: Any) -> int:
        """Add an attack or support; returns the txid."""
        meta, rest = _split_opts(opts)
        return self._write(
            "add_relation", (framework, kind, src, dst), rest, framework=framework, **meta
        )

    def add_attack(self, framework: str, src: str, dst: str, **opts: Any) -> int:
        return self.add_relation(framework, "attack", src, dst, **opts)

    def add_support(self, framework: str, src: str, dst: str, **opts: Any) -> int:
        return self.add_relation(framework, "support", src, dst, **opts)

    def retract_relation(self, framework: str, kind: str, src: str, dst: str, **meta: Any) -> int:
        """Retract a relation; returns the txid."""
        return self._write(
            "retract_relation", (framework, kind, src, dst), {}, framework=framework, **meta
        )

    def add_fact(self, subject: str, predicate: str, obj: str, **opts: Any) -> int:
        """Record a perception fact; returns the txid."""
        meta, rest = _split_opts(opts)
        meta.setdefault("source", rest.get("provenance", "perception"))
        return self._write("add_fact", (subject, predicate, obj), rest, **meta)

    def import_document(self, doc: Document, framework: str | None = None, **meta: Any) -> int:
        """Bulk-import ``doc`` in one transaction (all or nothing); returns the txid."""
        meta.setdefault("source", "import")
        name = framework or doc.name
        return self._write("import_document", (doc, name), {}, framework=name, **meta)

    def undo(self, txid: int, **meta: Any) -> int:
        """Undo transaction ``txid`` by applying its inverse in a new transaction."""
        return self._write("undo", (txid,), {}, **meta)

    # -- reading -----------------------------------------------------------------
    @contextmanager
    def _read(self) -> Iterator[Connection]:
        with read_connection(self.engine) as conn:
            yield conn

    def frameworks(self) -> list[dict[str, Any]]:
        """Every framework with its revision and live argument / relation counts."""
        a, r, f = s.arguments, s.relations, s.frameworks
        n_args = (
            select(func.count()).where(a.c.framework_id == f.c.id, a.c.retracted_tx.is_(None))
        ).scalar_subquery()
        n_rels = (
            select(func.count()).where(r.c.framework_id == f.c.id, r.c.retracted_tx.is_(None))
        ).scalar_subquery()
        with self._read() as conn:
            rows = conn.execute(
                select(f.c.name, f.c.revision, n_args.label("a"), n_rels.label("r")).order_by(
                    f.c.name
                )
            ).all()
        return [
            {"name": n, "revision": rev, "arguments": na, "relations": nr}
            for n, rev, na, nr in rows
        ]

    def revision(self, framework: str) -> int:
        """The framework's current revision (the last transaction that changed it)."""
        with self._read() as conn:
            return self._framework(conn, framework).revision

    @staticmethod
    def _framework(conn: Connection, name: str) -> Any:
        row = conn.execute(select(s.frameworks).where(s.frameworks.c.name == name)).one_or_none()
        if row is None:
            raise NotFoundError(f"no framework named {name!r}")
        return row

    def arguments(self, framework: str, at_revision: int | None = None) -> list[ArgumentRecord]:
        """The framework's arguments at ``at_revision`` (now when None), in creation order."""
        with self._read() as conn:
            fid = self._framework(conn, framework).id
            rows = conn.execute(
                select(s.arguments)
                .where(s.arguments.c.framework_id == fid, _live_at(s.arguments, at_revision))
                .order_by(s.arguments.c.id)
            ).all()
        return [_argument_record(row) for row in rows]

    def relations(self, framework: str, at_revision: int | None = None) -> list[RelationRecord]:
        with self._read() as conn:
            fid = self._framework(conn, framework).id
            rows = conn.execute(
                select(s.relations)
                .where(s.relations.c.framework_id == fid, _live_at(s.relations, at_revision))
                .order_by(s.relations.c.id)
            ).all()
        return [_relation_record(row) for row in rows]

    def export_document(self, framework: str, at_revision: int | None = None) -> Document:
        """The framework as a :class:`Document` (for the format writers)."""
        return Document(
            name=framework,
            arguments=self.arguments(framework, at_revision),
            relations=self.relations(framework, at_revision),
        )

    def snapshot(self, framework: str, at_revision: int | None = None) -> AF | BAF:
        """The framework as the reasoning layer's value: a BAF when it has supports
        or argument weights, otherwise an AF.  Read in one consistent transaction."""
        a, r = s.arguments, s.relations
        with self._read() as conn:
            fid = self._framework(conn, framework).id
            args = conn.execute(
                select(a.c.name, a.c.weight)
                .where(a.c.framework_id == fid, _live_at(a, at_revision))
                .order_by(a.c.id)
            ).all()
            rels = conn.execute(
                select(r.c.kind, r.c.src, r.c.dst, r.c.weight).where(
                    r.c.framework_id == fid, _live_at(r, at_revision)
                )
            ).all()
        names = [row[0] for row in args]
        index = {n: i for i, n in enumerate(names)}
        att = [(index[src], index[dst]) for kind, src, dst, _ in rels if kind == "attack"]
        sup = [row for row in rels if row[0] == "support"]
        src, dst = _pairs_to_arrays(att)
        arg_weights = {row[0]: row[1] for row in args if row[1] is not None}
        if not sup and not arg_weights:
            return AF.from_indices(names, src, dst)
        ssrc, sdst = _pairs_to_arrays([(index[row[1]], index[row[2]]) for row in sup])
        return BAF.from_indices(
            names,
            src,
            dst,
            ssrc,
            sdst,
            support_weights={(row[1], row[2]): row[3] for row in sup if row[3] is not None},
            argument_weights=arg_weights,
        )

    def graph(self, framework: str, at_revision: int | None = None):
        """A networkx view of the framework, with the stored attributes on nodes and edges."""
        import networkx as nx

        g = nx.MultiDiGraph(name=framework)
        for arg in self.arguments(framework, at_revision):
            g.add_node(arg.name, **{k: v for k, v in arg.__dict__.items() if k != "name"})
        for rel in self.relations(framework, at_revision):
            g.add_edge(
                rel.src,
                rel.dst,
                key=rel.kind,
                kind=rel.kind,
                weight=rel.weight,
                provenance=rel.provenance,
            )
        return g

    def facts(self, subject: str | None = None, framework: str | None = None) -> list[dict]:
        """Live facts, optionally of one subject or framework."""
        f = s.facts
        query = select(f).where(f.c.retracted_tx.is_(None)).order_by(f.c.id)
        if subject is not None:
            query = query.where(f.c.subject == subject)
        with self._read() as conn:
            if framework is not None:
                query = query.where(f.c.framework_id == self._framework(conn, framework).id)
            rows = conn.execute(query).all()
        return [
            {
                k: getattr(row, k)
                for k in (
                    "id",
                    "subject",
                    "predicate",
                    "object",
                    "confidence",
                    "provenance",
                    "actor",
                )
            }
            for row in rows
        ]

    def history(self, framework: str | None = None, limit: int | None = None) -> list[Change]:
        """Change-log entries, oldest first (only the last ``limit`` when given).

        An undo spanning several frameworks is logged once with their names joined
        by commas; it belongs to the history of each of them."""
        c = s.changes.c
        query = select(s.changes).order_by(c.seq.desc())
        if framework is not None:
            query = query.where(
                or_(c.framework == framework, c.framework.contains(",")),
            )
        with self._read() as conn:
            rows = conn.execute(query).all()
        entries = [_change(row) for row in reversed(rows)]
        if framework is not None:
            entries = [e for e in entries if framework in (e.framework or "").split(",")]
        return entries if limit is None else entries[-limit:]

    def changes_since(self, seq: int) -> list[Change]:
        """Every change-log entry with sequence number greater than ``seq``."""
        with self._read() as conn:
            rows = conn.execute(
                select(s.changes).where(s.changes.c.seq > seq).order_by(s.changes.c.seq)
            ).all()
        return [_change(row) for row in rows]

    def transactions(self) -> list[TransactionInfo]:
        with self._read() as conn:
            rows = conn.execute(select(s.transactions).order_by(s.transactions.c.txid)).all()
        return [TransactionInfo(r.txid, r.actor, r.source, r.time, r.note, r.undoes) for r in rows]

    def integrity_problems(self) -> list[str]:
        """Every violated invariant (empty when the KB is sound)."""
        a, r = s.arguments, s.relations
        problems = []
        with self._read() as conn:
            live = {
                (fid, name)
                for fid, name in conn.execute(
                    select(a.c.framework_id, a.c.name).where(a.c.retracted_tx.is_(None))
                )
            }
            n_live = conn.execute(
                select(func.count()).select_from(a).where(a.c.retracted_tx.is_(None))
            ).scalar_one()
            if n_live != len(live):
                problems.append("duplicate live argument names")
            for kind, fid, src, dst in conn.execute(
                select(r.c.kind, r.c.framework_id, r.c.src, r.c.dst).where(
                    r.c.retracted_tx.is_(None)
                )
            ):
                for end in (src, dst):
                    if (fid, end) not in live:
                        problems.append(f"{kind} {src!r} -> {dst!r}: {end!r} is not live")
            for table in s.LIVE_TABLES.values():
                bad = conn.execute(
                    select(func.count())
                    .select_from(table)
                    .where(table.c.retracted_tx < table.c.created_tx)
                ).scalar_one()
                if bad:
                    problems.append(f"{table.name}: {bad} rows retracted before created")
        return problems


def _split_opts(opts: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """Separate transaction metadata (actor, source, note, expected_revision) from the rest."""
    keys = ("actor", "source", "note", "expected_revision")
    meta = {k: opts.pop(k) for k in keys if k in opts}
    return meta, opts


def _change(row: Any) -> Change:
    return Change(
        seq=row.seq,
        txid=row.txid,
        op=row.op,
        framework=row.framework,
        before=None if row.before is None else json.loads(row.before),
        after=None if row.after is None else json.loads(row.after),
        actor=row.actor,
        time=row.time,
    )


def _pairs_to_arrays(pairs: list[tuple[int, int]]) -> tuple[np.ndarray, np.ndarray]:
    if not pairs:
        return np.empty(0, np.int64), np.empty(0, np.int64)
    arr = np.asarray(pairs, dtype=np.int64)
    return arr[:, 0], arr[:, 1]


__all__ = [
    "Change",
    "KBError",
    "KnowledgeBase",
    "Transaction",
    "TransactionInfo",
    "default_actor",
]
