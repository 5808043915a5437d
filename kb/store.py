"""The persistent graph knowledge base: frameworks, arguments, relations, facts, change log.

``KnowledgeBase`` is the only place in seewhy that touches storage (DESIGN.md).
Every change happens inside one transaction (:meth:`KnowledgeBase.transaction`),
gets a transaction id that is also the framework's new revision, and is
written to the append-only change log with its actor, time and source.
A refused change (integrity, duplicate, stale revision, bad import) raises a
:class:`~kb.errors.KBError` and rolls the whole transaction back.

Row lifecycle, argument keys and undo: see :mod:`kb.schema`.  The same code
runs on SQLite and PostgreSQL (:mod:`kb.engine`); only the bulk row writer
differs (``executemany`` on SQLite, ``COPY … FROM STDIN`` on PostgreSQL).
"""

from __future__ import annotations

import functools
import getpass
import json
import math
import numbers
import os
import sqlite3
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from itertools import chain, repeat
from typing import Any

import numpy as np
from sqlalchemy import Connection, and_, exists, func, insert, literal, or_, select, update
from sqlalchemy.exc import ArgumentError, DatabaseError, NoSuchModuleError

from kb import schema as s
from kb.engine import (
    make_engine,
    read_connection,
    resolve_url,
    shown_url,
    sqlite_file,
    with_retry,
    write_connection,
)
from kb.errors import (
    DuplicateError,
    IntegrityError,
    KBError,
    NotFoundError,
    StaleRevisionError,
    UnavailableError,
)
from kb.formats.document import (
    RELATION_KINDS,
    SOURCES,
    ArgumentRecord,
    Document,
    RelationRecord,
)
from kb.migrations import current_version, migrate
from reasoning.framework import AF, BAF, check_framework

SUMMARY_LIMIT = 100  # names listed in one summarised change-log entry
ARG_COLUMNS = (
    "framework_id", "arg_key", "name", "label", "premises", "conclusion", "weight", "kind",
    "source", "actor", "created_tx",
)  # fmt: skip
REL_COLUMNS = (
    "framework_id", "kind", "src_key", "dst_key", "weight", "provenance", "actor", "created_tx",
)  # fmt: skip


def default_actor() -> str:
    """``$SEEWHY_ACTOR``, else the login name."""
    try:
        return os.environ.get("SEEWHY_ACTOR") or getpass.getuser()
    except (KeyError, OSError):
        return "seewhy"


def standing_undos(pairs: Iterable[tuple[int, int]]) -> dict[int, int]:
    """Each transaction that is undone now → the undo that stands for it, from the
    ``(undo, undone)`` pairs of a KB's transactions: an undo stands while no undo
    of it stands (undo 2 by 3, then 3 by 4: 2 is not undone, 3 is, by 4)."""
    undoers: dict[int, list[int]] = {}
    for tx, undoes in pairs:
        undoers.setdefault(undoes, []).append(tx)

    @functools.cache
    def standing(tx: int) -> int | None:
        return next((u for u in undoers.get(tx, []) if standing(u) is None), None)

    undone = {tx: standing(tx) for tx in undoers}
    return {tx: by for tx, by in undone.items() if by is not None}


def _live_copies(conn: Connection, table: Any, txid: int, undoing: int | None) -> list[int]:
    """The live rows of ``table`` that stand for what ``txid`` created but no longer
    holds: after ``txid``'s row was retracted, an undo restored a copy of it (and
    perhaps, after that copy's retraction, a copy of the copy); ``undoing`` is the
    undo being written, whose own rows are none of them. Undoing ``txid`` retracts
    them too: add a, retract a, undo the retraction, undo the add, and a is gone.
    A copy is a row of the same content created by the undo of the transaction
    that retracted the original; the rows are matched by content in memory, one
    generation at a time (linear, where a join on every column would compare each
    original with each candidate)."""
    t, content = s.transactions, _content(table)
    retracted = select(table.c.retracted_tx, *content).where(
        table.c.created_tx == txid, table.c.retracted_tx.is_not(None)
    )
    level = {(row[0], tuple(row[1:])) for row in conn.execute(retracted)}
    found: list[int] = []
    while level:
        undone_by = dict(
            conn.execute(
                select(t.c.txid, t.c.undoes).where(
                    t.c.undoes.in_({gone for gone, _ in level}), t.c.txid != undoing
                )
            ).all()
        )
        candidates = select(table.c.id, table.c.retracted_tx, table.c.created_tx, *content)
        rows = conn.execute(candidates.where(table.c.created_tx.in_(list(undone_by))))
        matched = [row for row in rows if (undone_by[row[2]], tuple(row[3:])) in level]
        found += [row[0] for row in matched if row[1] is None]
        level = {(row[1], tuple(row[3:])) for row in matched if row[1] is not None}
    return found


def _content(table: Any) -> list[Any]:
    """The columns a restored copy shares with its original."""
    return [c for c in table.columns if c.name not in ("id", "created_tx", "retracted_tx")]


def _chunks(ids: list[int], size: int = 10_000) -> Iterator[list[int]]:
    """``ids`` in slices that stay under every backend's limit on bound parameters."""
    for start in range(0, len(ids), size):
        yield ids[start : start + size]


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
    source: str | None = None
    """The transaction's source (learner, perception, expert, import)."""
    note: str | None = None
    """The transaction's note: why the change was made."""


@dataclass(frozen=True)
class TransactionInfo:
    """One committed transaction (a revision)."""

    txid: int
    actor: str
    source: str
    time: str
    note: str | None
    undoes: int | None


def _live_at(table: Any, revision: int | None) -> Any:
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


def _premises(premises: Sequence[str]) -> str | None:
    """The stored form of an argument's premises: a JSON list, NULL when there are none."""
    return json.dumps(list(premises)) if premises else None


def _check_source(source: str) -> None:
    if source not in SOURCES:
        raise IntegrityError(f"source must be one of {', '.join(SOURCES)}, not {source!r}")


def _check_weight(weight: float | None, what: str = "weight") -> None:
    """Refuse a weight that is not a finite number (None: no weight): infinity and
    NaN cannot be exported, and NaN would be stored as no weight at all."""
    if weight is None:
        return
    try:
        finite = math.isfinite(weight)
    except TypeError:
        raise IntegrityError(f"{what} must be a number, not {weight!r}") from None
    if not finite:
        raise IntegrityError(f"{what} must be finite, not {weight!r}")


def _check_name(name: object, what: str = "argument name") -> None:
    if not isinstance(name, str) or not name.strip():
        raise IntegrityError(f"{what} must be a non-empty string")


def _check_int(value: object, what: str, error: type[KBError] = IntegrityError) -> None:
    """Refuse (``error``) a ``value`` that is not an int (a bool is not one) before it
    reaches SQL."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise error(f"{what} must be an int, not {type(value).__name__}")


def _check_limit(limit: object) -> None:
    """Refuse a history ``limit`` that is not None or an int >= 0."""
    if limit is None:
        return
    _check_int(limit, "limit")
    if limit < 0:  # type: ignore[operator]
        raise IntegrityError(f"limit must not be negative, not {limit}")


def _check_fact(subject: object, predicate: object, obj: object, confidence: object) -> None:
    """Refuse a fact whose subject, predicate or object is not a non-empty string, or
    whose confidence (a share or probability) is not a finite number in [0, 1] or None."""
    for value, what in ((subject, "subject"), (predicate, "predicate"), (obj, "object")):
        _check_name(value, f"fact {what}")
    if confidence is None:
        return
    if isinstance(confidence, bool):
        raise IntegrityError(f"fact confidence must be a number, not {confidence!r}")
    _check_weight(confidence, "fact confidence")  # type: ignore[arg-type]
    if not 0 <= confidence <= 1:  # type: ignore[operator]
        raise IntegrityError(f"fact confidence must be in [0, 1], not {confidence!r}")


def _check_premises(premises: object, label: object) -> None:
    """Refuse premises that are a bare str (its letters are no premises) or not a
    sequence of strings, and a label that is neither a string nor None."""
    if isinstance(premises, str):
        raise IntegrityError("premises must be a sequence of strings, not a str")
    if not isinstance(premises, Iterable) or not all(isinstance(p, str) for p in premises):
        raise IntegrityError("premises must be a sequence of strings")
    if label is not None and not isinstance(label, str):
        raise IntegrityError(f"label must be a string, not {type(label).__name__}")


def check_framework_name(name: object) -> None:
    """Refuse a framework name that is not a non-empty string, or that holds a comma
    (:class:`IntegrityError`), as creating a framework does: for callers that check
    before they open a KB. The change log names the frameworks of an undo that spans
    several joined by commas (:meth:`KnowledgeBase.history`), so a comma in a name
    would put one framework's changes into another's history."""
    _check_name(name, "framework name")
    if "," in name:
        raise IntegrityError(f"framework name must not hold a comma: {name!r}")


def check_argument(framework: object, name: object, weight: float | None, source: str) -> None:
    """Refuse, as :meth:`Transaction.add_argument` does, an argument whose name,
    framework name, weight or source is wrong in itself (:class:`IntegrityError`): for
    callers that check before they open (and so perhaps create) a KB."""
    _check_source(source)
    _check_name(name)
    _check_weight(weight)
    check_framework_name(framework)


class Transaction:
    """The write operations of one KB transaction; obtain via ``KnowledgeBase.transaction``."""

    def __init__(self, conn: Connection, txid: int, actor: str, source: str) -> None:
        self.conn, self.txid, self.actor, self.source = conn, txid, actor, source
        self._touched: dict[int, str] = {}
        self._next_key: dict[int, int] = {}  # framework id -> next free argument key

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
        check_framework_name(name)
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
        if isinstance(expected, bool) or not isinstance(expected, int) or expected < 0:
            raise IntegrityError(f"expected revision must be a number 0 or more, not {expected!r}")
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

    # -- argument keys -----------------------------------------------------------
    def _allocate_keys(self, fid: int, count: int) -> int:
        """Reserve ``count`` fresh argument keys of framework ``fid``; returns the first."""
        if fid not in self._next_key:
            self._next_key[fid] = self.conn.execute(
                select(s.frameworks.c.next_key).where(s.frameworks.c.id == fid)
            ).scalar_one()
        first = self._next_key[fid]
        self._next_key[fid] = first + count
        return first

    def _key_of(self, fid: int, name: str) -> int:
        """The key of ``name`` in framework ``fid``: the one it had before, else a fresh one."""
        a = s.arguments
        key = self.conn.execute(
            select(a.c.arg_key).where(a.c.framework_id == fid, a.c.name == name).limit(1)
        ).scalar_one_or_none()
        return self._allocate_keys(fid, 1) if key is None else key

    def _name_of(self, fid: int, key: int) -> str:
        a = s.arguments
        return self.conn.execute(
            select(a.c.name).where(a.c.framework_id == fid, a.c.arg_key == key).limit(1)
        ).scalar_one()

    # -- arguments ---------------------------------------------------------------
    def _live_argument(self, fid: int, name: str) -> Any:
        a = s.arguments
        return self.conn.execute(
            select(a).where(a.c.framework_id == fid, a.c.name == name, a.c.retracted_tx.is_(None))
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
        _check_name(name)
        _check_weight(weight)
        _check_premises(premises, label)
        fid = self.framework_id(framework, create=create_framework)
        if self._live_argument(fid, name) is not None:
            raise DuplicateError(f"argument {name!r} already exists in framework {framework!r}")
        values = {
            "name": name,
            "label": label,
            "premises": _premises(premises),
            "conclusion": conclusion,
            "weight": weight,
            "kind": kind,
            "source": source,
            "actor": self.actor,
        }
        self.conn.execute(
            s.arguments.insert().values(
                framework_id=fid, arg_key=self._key_of(fid, name), created_tx=self.txid, **values
            )
        )
        self._log("add_argument", framework, None, values)

    def retract_argument(self, framework: str, name: str) -> None:
        """Soft-delete an argument and, with it, every live relation touching it."""
        fid = self.framework_id(framework)
        row = self._live_argument(fid, name)
        if row is None:
            raise NotFoundError(f"no live argument {name!r} in framework {framework!r}")
        for rel in self._live_relations_touching(fid, row.arg_key):
            self._retract_relation_row(framework, rel)
        self.conn.execute(
            update(s.arguments).where(s.arguments.c.id == row.id).values(retracted_tx=self.txid)
        )
        self._log("retract_argument", framework, _argument_record(row).__dict__, None)

    # -- relations ---------------------------------------------------------------
    def _live_relations_touching(self, fid: int, key: int) -> list[Any]:
        r = s.relations
        live = (r.c.framework_id == fid, r.c.retracted_tx.is_(None))
        rows = {
            row.id: row
            for end in (r.c.src_key, r.c.dst_key)
            for row in self.conn.execute(select(r).where(*live, end == key))
        }
        return [rows[i] for i in sorted(rows)]

    def _live_relation(self, fid: int, kind: str, src_key: int, dst_key: int) -> Any:
        r = s.relations
        return self.conn.execute(
            select(r).where(
                r.c.framework_id == fid,
                r.c.kind == kind,
                r.c.src_key == src_key,
                r.c.dst_key == dst_key,
                r.c.retracted_tx.is_(None),
            )
        ).one_or_none()

    def _live_keys(self, framework: str, fid: int, kind: str, src: str, dst: str) -> list[int]:
        keys = []
        for end in (src, dst):
            row = self._live_argument(fid, end)
            if row is None:
                raise IntegrityError(
                    f"{kind} {src!r} -> {dst!r}: no live argument {end!r} "
                    f"in framework {framework!r}"
                )
            keys.append(row.arg_key)
        return keys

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
        _check_weight(weight)
        fid = self.framework_id(framework)
        src_key, dst_key = self._live_keys(framework, fid, kind, src, dst)
        if self._live_relation(fid, kind, src_key, dst_key) is not None:
            raise DuplicateError(f"{kind} {src!r} -> {dst!r} already exists in {framework!r}")
        self.conn.execute(
            s.relations.insert().values(
                framework_id=fid,
                kind=kind,
                src_key=src_key,
                dst_key=dst_key,
                weight=weight,
                provenance=provenance,
                actor=self.actor,
                created_tx=self.txid,
            )
        )
        values = {"kind": kind, "src": src, "dst": dst, "weight": weight, "provenance": provenance}
        self._log(f"add_{kind}", framework, None, values)

    def retract_relation(self, framework: str, kind: str, src: str, dst: str) -> None:
        """Soft-delete the live ``kind`` relation ``src -> dst``."""
        fid = self.framework_id(framework)
        src_row, dst_row = self._live_argument(fid, src), self._live_argument(fid, dst)
        row = None
        if src_row is not None and dst_row is not None:
            row = self._live_relation(fid, kind, src_row.arg_key, dst_row.arg_key)
        if row is None:
            raise NotFoundError(f"no live {kind} {src!r} -> {dst!r} in framework {framework!r}")
        self._retract_relation_row(framework, row)

    def _retract_relation_row(self, framework: str, row: Any) -> None:
        self.conn.execute(
            update(s.relations).where(s.relations.c.id == row.id).values(retracted_tx=self.txid)
        )
        record = RelationRecord(
            row.kind,
            self._name_of(row.framework_id, row.src_key),
            self._name_of(row.framework_id, row.dst_key),
            row.weight,
            row.provenance,
        )
        self._log(f"retract_{row.kind}", framework, record.__dict__, None)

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
        _check_fact(subject, predicate, obj, confidence)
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
        """Soft-delete the live fact ``fact_id``."""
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
    def _import_keys(self, fid: int, names: Sequence[str]) -> tuple[dict[str, int], list[int]]:
        """Validate the new argument ``names`` against framework ``fid``.

        Returns the keys of the framework's live arguments by name, and a key for
        each new name (its old key when the name was in the framework before).
        """
        a = s.arguments
        live: dict[str, int] = {}
        past: dict[str, int] = {}
        for name, key, retracted in self.conn.execute(
            select(a.c.name, a.c.arg_key, a.c.retracted_tx).where(a.c.framework_id == fid)
        ):
            (past if retracted is not None else live)[name] = key
        for name in names:
            _check_name(name, "import: argument name")
        clash = live.keys() & set(names)
        if clash:
            raise DuplicateError(f"import: argument {min(clash)!r} already exists")
        first = self._allocate_keys(fid, len(names))
        if not past:
            return live, list(range(first, first + len(names)))
        return live, [past.get(name, first + i) for i, name in enumerate(names)]

    def import_document(self, doc: Document, framework: str | None = None) -> tuple[int, int]:
        """Insert every argument and relation of ``doc`` in this transaction.

        The document is validated completely before anything is written: names
        must be non-empty, unique and not already live in the framework,
        relations must join arguments of the document or live arguments of the
        framework.  Duplicate relations inside the document, and relations
        already live in the KB, collapse.  Returns the counts
        ``(arguments, relations)`` inserted.
        """
        name = doc.name if framework is None else framework
        fid = self.framework_id(name, create=True)
        names = [arg.name for arg in doc.arguments]
        seen: set[str] = set()
        for arg in doc.arguments:
            if arg.name in seen:
                raise DuplicateError(f"import: argument {arg.name!r} appears twice in the document")
            seen.add(arg.name)
            _check_source(arg.source)
            _check_weight(arg.weight, f"import: argument {arg.name!r}: weight")
        live, keys = self._import_keys(fid, names)
        arg_rows = [
            (fid, key, arg.name, arg.label, _premises(arg.premises), arg.conclusion, arg.weight,
             arg.kind, arg.source, arg.actor or self.actor, self.txid)
            for key, arg in zip(keys, doc.arguments, strict=True)
        ]  # fmt: skip
        key_of = {**live, **dict(zip(names, keys, strict=True))}
        rel_rows = []
        taken: set[tuple[str, int, int]] = set()
        for rel in doc.relations:
            if rel.kind not in RELATION_KINDS:
                raise IntegrityError(
                    f"import: relation kind must be attack or support: {rel.kind!r}"
                )
            for end in (rel.src, rel.dst):
                if end not in key_of:
                    raise IntegrityError(
                        f"import: {rel.kind} {rel.src!r} -> {rel.dst!r} "
                        f"names unknown argument {end!r}"
                    )
            _check_source(rel.provenance)
            _check_weight(rel.weight, f"import: {rel.kind} {rel.src!r} -> {rel.dst!r}: weight")
            edge = (rel.kind, key_of[rel.src], key_of[rel.dst])
            if edge in taken:
                continue
            taken.add(edge)
            if rel.src in live and rel.dst in live and self._live_relation(fid, *edge):
                continue  # already live in the KB: importing it again changes nothing
            rel_rows.append((fid, *edge, rel.weight, rel.provenance, self.actor, self.txid))
        return self._insert_imported(
            name, doc.name, (arg_rows, len(arg_rows)), (rel_rows, len(rel_rows))
        )

    def import_framework(self, fw: AF, framework: str, source: str = "import") -> tuple[int, int]:
        """Insert a reasoning value (names, attacks, and a BAF's supports and weights).

        The fast path for large frameworks: rows are made straight from the
        framework's index arrays.  Every argument of ``fw`` must be new to the
        framework (not live in it).  Returns ``(arguments, relations)`` inserted.
        """
        check_framework(fw)
        _check_source(source)
        fid = self.framework_id(framework, create=True)
        _, keys = self._import_keys(fid, fw.names)
        weights = fw.argument_weights if isinstance(fw, BAF) else {}
        for arg, weight in weights.items():
            _check_weight(weight, f"import: argument {arg!r}: weight")
        for (src, dst), weight in (fw.support_weights if isinstance(fw, BAF) else {}).items():
            _check_weight(weight, f"import: support {src!r} -> {dst!r}: weight")
        arg_rows = zip(
            repeat(fid), keys, fw.names, repeat(None), repeat(None), repeat(None),
            [weights.get(n) for n in fw.names] if weights else repeat(None),
            repeat(None), repeat(source), repeat(self.actor), repeat(self.txid),
        )  # fmt: skip
        key_array = np.asarray(keys, dtype=np.int64)
        edges = [("attack", fw.src, fw.dst, repeat(None))]
        if isinstance(fw, BAF):
            sup_weights = [
                fw.support_weights.get((fw.names[a], fw.names[b]))
                for a, b in zip(fw.sup_src.tolist(), fw.sup_dst.tolist(), strict=True)
            ]
            edges.append(("support", fw.sup_src, fw.sup_dst, sup_weights))
        rel_rows = chain.from_iterable(
            zip(repeat(fid), repeat(kind), key_array[src].tolist(), key_array[dst].tolist(),
                weight, repeat(source), repeat(self.actor), repeat(self.txid))
            for kind, src, dst, weight in edges
        )  # fmt: skip
        n_rels = fw.src.size + (fw.sup_src.size if isinstance(fw, BAF) else 0)
        return self._insert_imported(
            framework, framework, (arg_rows, len(keys)), (rel_rows, n_rels)
        )

    def _insert_imported(
        self,
        framework: str,
        source_name: str,
        arguments: tuple[Iterable[tuple], int],
        relations: tuple[Iterable[tuple], int],
    ) -> tuple[int, int]:
        """Bulk-write ``(rows, count)`` of arguments and relations and log the import."""
        (arg_rows, n_args), (rel_rows, n_rels) = arguments, relations
        _bulk_insert(self.conn, s.arguments, ARG_COLUMNS, arg_rows)
        _bulk_insert(self.conn, s.relations, REL_COLUMNS, rel_rows)
        self._log(
            "import",
            framework,
            None,
            {"arguments": n_args, "relations": n_rels, "source": source_name},
        )
        return n_args, n_rels

    # -- undo --------------------------------------------------------------------
    def undo(self, txid: int) -> dict[str, Any]:
        """Apply the inverse of transaction ``txid``: what it created is retracted
        (with the live relations that touch a retracted argument), what it
        retracted is restored as fresh copies.  Set-based, so undoing a
        million-row import is a few statements.  Returns a summary."""
        _check_int(txid, "transaction id", NotFoundError)
        known = self.conn.execute(
            select(s.transactions.c.txid).where(s.transactions.c.txid == txid)
        ).one_or_none()
        if known is None or txid == self.txid:
            raise NotFoundError(f"no transaction {txid}")
        self._refuse_undone_twice(txid)
        a, r = s.arguments, s.relations
        copies = {
            table: _live_copies(self.conn, table, txid, self.txid)
            for table in s.LIVE_TABLES.values()
        }
        made = {table: and_(table.c.created_tx == txid, table.c.retracted_tx.is_(None))
                for table in s.LIVE_TABLES.values()}  # fmt: skip
        ends = select(a.c.framework_id, a.c.arg_key).where(made[a])
        self._retract_where(
            r,
            and_(
                r.c.retracted_tx.is_(None),
                exists(
                    ends.where(
                        a.c.framework_id == r.c.framework_id,
                        or_(a.c.arg_key == r.c.src_key, a.c.arg_key == r.c.dst_key),
                    )
                ),
            ),
        )
        self._retract_relations_of(copies[a])
        for table in s.LIVE_TABLES.values():
            self._retract_where(table, made[table])
            for chunk in _chunks(copies[table]):
                self._retract_where(table, table.c.id.in_(chunk))
        for entity, table in s.LIVE_TABLES.items():  # arguments before their relations
            gone = and_(table.c.retracted_tx == txid, table.c.created_tx < txid)
            self._check_restorable(entity, gone)
            columns = [c.name for c in _content(table)]
            self.conn.execute(
                insert(table).from_select(
                    [*columns, "created_tx"],
                    select(*(table.c[c] for c in columns), literal(self.txid))
                    .where(gone)
                    .order_by(table.c.id),
                )
            )
        summary = {
            "undoes": txid,
            "retracted": {
                e: self._describe(e, t.c.retracted_tx == self.txid)
                for e, t in s.LIVE_TABLES.items()
            },
            "restored": {
                e: self._describe(e, t.c.created_tx == self.txid) for e, t in s.LIVE_TABLES.items()
            },
        }
        self._refuse_nothing_left(txid, summary)
        for table in s.LIVE_TABLES.values():
            fids = self.conn.execute(
                select(table.c.framework_id)
                .where(or_(table.c.created_tx == self.txid, table.c.retracted_tx == self.txid))
                .where(table.c.framework_id.is_not(None))
                .distinct()
            ).scalars()
            for fid in set(fids) - self._touched.keys():
                self._touched[fid] = self.conn.execute(
                    select(s.frameworks.c.name).where(s.frameworks.c.id == fid)
                ).scalar_one()
        frameworks = sorted(set(self._touched.values()))
        self._log("undo", ",".join(frameworks) or None, {"txid": txid}, summary)
        return summary

    def _retract_relations_of(self, argument_ids: list[int]) -> None:
        """Retract the live relations that touch these arguments (by key, a slice of
        keys at a time, so that each statement can use the relations' indexes)."""
        a, r = s.arguments, s.relations
        keys: dict[int, list[int]] = {}
        for chunk in _chunks(argument_ids):
            for fid, key in self.conn.execute(
                select(a.c.framework_id, a.c.arg_key).where(a.c.id.in_(chunk))
            ):
                keys.setdefault(fid, []).append(key)
        for fid, framework_keys in keys.items():
            for chunk in _chunks(framework_keys):
                touching = or_(r.c.src_key.in_(chunk), r.c.dst_key.in_(chunk))
                self._retract_where(
                    r, and_(r.c.retracted_tx.is_(None), r.c.framework_id == fid, touching)
                )

    def _refuse_undone_twice(self, txid: int) -> None:
        """Refuse to undo ``txid`` while an undo of it stands (one that is not
        itself undone): there is nothing left of it to take back, and what it
        retracted is back already. The standing undo is named; undoing that one
        redoes ``txid``."""
        t = s.transactions
        pairs = select(t.c.txid, t.c.undoes).where(t.c.undoes.is_not(None), t.c.txid != self.txid)
        by = standing_undos(self.conn.execute(pairs)).get(txid)
        if by is not None:
            raise IntegrityError(
                f"cannot undo: transaction {txid} is undone already, by {by} "
                f"(undoing {by} redoes it)"
            )

    def _refuse_nothing_left(self, txid: int, summary: dict[str, Any]) -> None:
        """Refuse an undo that would change nothing although ``txid`` changed rows:
        everything it made is retracted already (by the transactions named), and it
        retracted nothing. Such an undo would stand for ``txid`` and block undoing
        it once what it made is back (undo the retraction, then ``txid``)."""
        if any(part[e]["count"] for part in (summary["retracted"], summary["restored"])
               for e in s.LIVE_TABLES):  # fmt: skip
            return
        by: set[int] = set()
        for table in s.LIVE_TABLES.values():
            by.update(
                self.conn.execute(
                    select(table.c.retracted_tx).where(table.c.created_tx == txid).distinct()
                ).scalars()
            )
        by.discard(None)
        if by:
            names = ", ".join(map(str, sorted(by)))
            raise IntegrityError(
                f"cannot undo: nothing of transaction {txid} is left to undo "
                f"(what it made was retracted by transaction {names})"
            )

    def _retract_where(self, table: Any, condition: Any) -> None:
        self.conn.execute(update(table).where(condition).values(retracted_tx=self.txid))

    def _check_restorable(self, entity: str, gone: Any) -> None:
        """Refuse the undo when a row to restore clashes with the current state."""
        a, r = s.arguments, s.relations
        if entity == "argument":
            live = a.alias("live")
            clash = self.conn.execute(
                select(a.c.name)
                .where(
                    gone,
                    exists().where(
                        live.c.framework_id == a.c.framework_id,
                        live.c.arg_key == a.c.arg_key,
                        live.c.retracted_tx.is_(None),
                    ),
                )
                .limit(1)
            ).scalar_one_or_none()
            if clash is not None:
                raise IntegrityError(f"cannot undo: argument {clash!r} exists again")
        if entity == "relation":
            for end in (r.c.src_key, r.c.dst_key):
                row = self.conn.execute(
                    select(r)
                    .where(
                        gone,
                        ~exists().where(
                            a.c.framework_id == r.c.framework_id,
                            a.c.arg_key == end,
                            a.c.retracted_tx.is_(None),
                        ),
                    )
                    .limit(1)
                ).one_or_none()
                if row is not None:
                    src, dst, missing = (
                        self._name_of(row.framework_id, k)
                        for k in (row.src_key, row.dst_key, getattr(row, end.name))
                    )
                    raise IntegrityError(
                        f"cannot undo: {row.kind} {src!r} -> {dst!r} needs argument "
                        f"{missing!r}, which is no longer live"
                    )
            live = r.alias("live")
            row = self.conn.execute(
                select(r)
                .where(
                    gone,
                    exists().where(
                        live.c.framework_id == r.c.framework_id,
                        live.c.kind == r.c.kind,
                        live.c.src_key == r.c.src_key,
                        live.c.dst_key == r.c.dst_key,
                        live.c.retracted_tx.is_(None),
                    ),
                )
                .limit(1)
            ).one_or_none()
            if row is not None:
                src, dst = (self._name_of(row.framework_id, k) for k in (row.src_key, row.dst_key))
                raise IntegrityError(f"cannot undo: {row.kind} {src!r} -> {dst!r} exists")

    def _describe(self, entity: str, condition: Any) -> dict[str, Any]:
        """Count and the first :data:`SUMMARY_LIMIT` items of the rows matching ``condition``."""
        table = s.LIVE_TABLES[entity]
        count = self.conn.execute(
            select(func.count()).select_from(table).where(condition)
        ).scalar_one()
        rows = self.conn.execute(
            select(table).where(condition).order_by(table.c.id).limit(SUMMARY_LIMIT)
        ).all()
        if entity == "argument":
            items = [row.name for row in rows]
        elif entity == "relation":
            items = [
                f"{row.kind} {self._name_of(row.framework_id, row.src_key)} -> "
                f"{self._name_of(row.framework_id, row.dst_key)}"
                for row in rows
            ]
        else:
            items = [f"fact {row.id}" for row in rows]
        return {"count": count, "items": items}

    def finish(self) -> None:
        """Stamp every framework this transaction touched with the new revision,
        and keep the argument keys it handed out."""
        for fid in self._touched:
            values = {"revision": self.txid}
            if fid in self._next_key:
                values["next_key"] = self._next_key[fid]
            self.conn.execute(update(s.frameworks).where(s.frameworks.c.id == fid).values(values))


def _bulk_insert(
    conn: Connection, table: Any, columns: Sequence[str], rows: Iterable[tuple]
) -> None:
    """Insert many rows fast: ``executemany`` on SQLite, ``COPY … FROM STDIN`` on PostgreSQL."""
    driver = conn.connection.driver_connection
    if conn.dialect.name == "postgresql":
        with (
            driver.cursor() as cursor,
            cursor.copy(f"COPY {table.name} ({', '.join(columns)}) FROM STDIN") as copy,
        ):
            for row in rows:
                copy.write_row(row)
        return
    marks = ", ".join("?" for _ in columns)
    cursor = driver.cursor()
    cursor.executemany(f"INSERT INTO {table.name} ({', '.join(columns)}) VALUES ({marks})", rows)
    cursor.close()


class _KeyIndex:
    """Positions of argument keys in a framework's argument order (vectorised lookup)."""

    def __init__(self, keys: np.ndarray) -> None:
        self.order = np.argsort(keys, kind="stable")
        self.sorted = keys[self.order]

    def positions(self, keys: np.ndarray) -> np.ndarray:
        """The position of each key; a key of no live argument is an integrity error."""
        if keys.size == 0:
            return keys
        idx = np.searchsorted(self.sorted, keys)
        ok = idx < self.sorted.size
        ok[ok] = self.sorted[idx[ok]] == keys[ok]
        if not ok.all():
            raise IntegrityError(
                f"corrupt KB: a relation names argument key {int(keys[~ok][0])}, "
                "which is not live (run `integrity_problems()`)"
            )
        return self.order[idx]


def _int_columns(rows: Sequence[Sequence[int]], width: int) -> list[np.ndarray]:
    """The first ``width`` columns of integer ``rows`` as int64 arrays."""
    flat = np.fromiter(
        chain.from_iterable(row[:width] for row in rows), np.int64, len(rows) * width
    )
    return [flat[i::width] for i in range(width)]


def _unavailable(url: str, exc: Exception) -> str:
    """The one-line reason why the KB at ``url`` cannot be opened, from ``exc`` (a bad
    URL, a missing driver module, or the database's own refusal)."""
    reason = getattr(exc, "orig", None) or exc
    if isinstance(reason, sqlite3.DatabaseError) and "not a database" in str(reason):
        return f"{shown_url(url)}: not an SQLite database ({reason})"
    return f"cannot open the KB {shown_url(url)}: {reason}"


def _no_kb(url: str) -> str:
    return f"no knowledge base at {shown_url(url)} (`seewhy kb init --kb URL` makes one)"


class KnowledgeBase:
    """A seewhy knowledge base at ``url`` (default ``$SEEWHY_KB`` or ``sqlite:///seewhy.db``)."""

    def __init__(self, url: str | None = None, *, existing: bool = False) -> None:
        """Open (creating or upgrading its schema) the KB at ``url``; with ``existing``
        a KB that has no schema yet is refused (:class:`NotFoundError`) and nothing is
        created, not even an SQLite file: what a command that only reads or changes
        what is there wants, so that a mistyped URL is not an empty KB."""
        self.url = resolve_url(url)
        if existing and (path := sqlite_file(self.url)) and not os.path.isfile(path):
            raise NotFoundError(_no_kb(self.url))
        try:
            self.engine = make_engine(self.url)
            with_retry(lambda: self._migrate(existing))
        except NotFoundError:
            self._dispose()
            raise
        except (ArgumentError, NoSuchModuleError, DatabaseError) as exc:
            self._dispose()
            raise UnavailableError(_unavailable(self.url, exc)) from exc
        except ModuleNotFoundError as exc:
            raise UnavailableError(
                f"cannot open the KB {shown_url(self.url)}: its database driver {exc.name!r} is"
                " not installed (seewhy's setup installs the sqlite and postgresql ones)"
            ) from exc

    def _dispose(self) -> None:
        """Release the engine of a KB that could not be opened (if one was made)."""
        engine = getattr(self, "engine", None)
        if engine is not None:
            engine.dispose()

    def _migrate(self, existing: bool) -> None:
        with write_connection(self.engine) as conn:
            if existing and current_version(conn) == 0:
                raise NotFoundError(_no_kb(self.url))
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

        Waiting for the single writer's lock is handled by ``busy_timeout`` on
        SQLite and a blocking advisory lock on PostgreSQL; to retry a whole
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

    def retract_fact(self, fact_id: int, **meta: Any) -> int:
        """Soft-delete the live fact ``fact_id``; returns the txid."""
        return self._write("retract_fact", (fact_id,), {}, **meta)

    def import_document(self, doc: Document, framework: str | None = None, **meta: Any) -> int:
        """Bulk-import ``doc`` in one transaction (all or nothing); returns the txid."""
        meta.setdefault("source", "import")
        name = doc.name if framework is None else framework
        return self._write("import_document", (doc, name), {}, framework=name, **meta)

    def import_framework(self, fw: AF, framework: str, **meta: Any) -> int:
        """Bulk-import an AF/BAF value in one transaction (the fast path for large
        frameworks, e.g. from :func:`kb.formats.read_framework`); returns the txid."""
        check_framework(fw)  # before a transaction is opened for it
        meta.setdefault("source", "import")
        return self._write(
            "import_framework", (fw, framework), {"source": meta["source"]}, framework=framework,
            **meta,
        )  # fmt: skip

    def undo(self, txid: int, **meta: Any) -> int:
        """Undo transaction ``txid`` by applying its inverse in a new transaction."""
        _check_int(txid, "transaction id", NotFoundError)  # before it is logged as undone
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

    @classmethod
    def _framework_at(
        cls, conn: Connection, name: str, at_revision: int | None, *, existed: bool = False
    ) -> Any:
        """The framework row of ``name``, refused (:class:`NotFoundError`) when
        ``at_revision`` is one the KB has not reached, and with ``existed`` when it
        is one before the framework was created (whose state "then" reads as empty)."""
        cls._require_revision(conn, at_revision)
        row = cls._framework(conn, name)
        if existed and at_revision is not None and at_revision < row.created_tx:
            raise NotFoundError(
                f"framework {name!r} did not exist at revision {at_revision} "
                f"(it was created at revision {row.created_tx})"
            )
        return row

    @staticmethod
    def _require_revision(conn: Connection, at_revision: int | None) -> None:
        """Refuse a revision the KB has not reached (or a negative one): reading the
        state "at" a transaction that does not exist would silently give another."""
        if at_revision is None:
            return
        _check_int(at_revision, "revision", NotFoundError)
        latest = conn.execute(select(func.max(s.transactions.c.txid))).scalar() or 0
        if not 0 <= at_revision <= latest:
            raise NotFoundError(f"no revision {at_revision}: this KB's revisions are 0 to {latest}")

    @staticmethod
    def _argument_rows(conn: Connection, fid: int, at_revision: int | None) -> list[Any]:
        a = s.arguments
        return conn.execute(
            select(a).where(a.c.framework_id == fid, _live_at(a, at_revision)).order_by(a.c.id)
        ).all()

    @staticmethod
    def _relation_records(
        conn: Connection, fid: int, at_revision: int | None, name_of: dict[int, str]
    ) -> list[RelationRecord]:
        r = s.relations
        rows = conn.execute(
            select(r.c.kind, r.c.src_key, r.c.dst_key, r.c.weight, r.c.provenance)
            .where(r.c.framework_id == fid, _live_at(r, at_revision))
            .order_by(r.c.id)
        ).all()
        return [RelationRecord(k, name_of[a], name_of[b], w, p) for k, a, b, w, p in rows]

    def arguments(self, framework: str, at_revision: int | None = None) -> list[ArgumentRecord]:
        """The framework's arguments at ``at_revision`` (now when None), in creation order."""
        with self._read() as conn:
            fid = self._framework_at(conn, framework, at_revision).id
            rows = self._argument_rows(conn, fid, at_revision)
        return [_argument_record(row) for row in rows]

    def relations(self, framework: str, at_revision: int | None = None) -> list[RelationRecord]:
        """The framework's attacks and supports at ``at_revision``, in creation order."""
        return self._document(framework, at_revision, existed=False).relations

    def export_document(self, framework: str, at_revision: int | None = None) -> Document:
        """The framework as a :class:`Document` (for the format writers), read in one
        consistent transaction. A revision before the framework was created is
        refused (:class:`NotFoundError`): there is no framework to write."""
        return self._document(framework, at_revision, existed=True)

    def _document(self, framework: str, at_revision: int | None, *, existed: bool) -> Document:
        """The framework at ``at_revision`` as a :class:`Document` (see
        :meth:`_framework_at` for ``existed``)."""
        with self._read() as conn:
            fid = self._framework_at(conn, framework, at_revision, existed=existed).id
            rows = self._argument_rows(conn, fid, at_revision)
            name_of = {row.arg_key: row.name for row in rows}
            relations = self._relation_records(conn, fid, at_revision, name_of)
        return Document(
            name=framework, arguments=[_argument_record(row) for row in rows], relations=relations
        )

    def snapshot(self, framework: str, at_revision: int | None = None) -> AF | BAF:
        """The framework as the reasoning layer's value: a BAF when it has supports
        or argument weights, otherwise an AF.  Read in one consistent transaction."""
        with self._read() as conn:
            fid = self._framework_at(conn, framework, at_revision).id
            return self._snapshot(conn, fid, at_revision)

    def versioned_snapshot(self, framework: str) -> tuple[int, AF | BAF]:
        """The framework's current revision and its snapshot, read in one transaction."""
        with self._read() as conn:
            row = self._framework(conn, framework)
            return row.revision, self._snapshot(conn, row.id, None)

    @staticmethod
    def _snapshot(conn: Connection, fid: int, at_revision: int | None) -> AF | BAF:
        a, r = s.arguments, s.relations
        args = conn.execute(
            select(a.c.arg_key, a.c.name, a.c.weight)
            .where(a.c.framework_id == fid, _live_at(a, at_revision))
            .order_by(a.c.id)
        ).all()
        live = and_(r.c.framework_id == fid, _live_at(r, at_revision))
        attacks = conn.execute(
            select(r.c.src_key, r.c.dst_key).where(live, r.c.kind == "attack")
        ).all()
        supports = conn.execute(
            select(r.c.src_key, r.c.dst_key, r.c.weight).where(live, r.c.kind == "support")
        ).all()
        names = [row[1] for row in args]
        keys = _KeyIndex(_int_columns(args, 1)[0])
        src, dst = (keys.positions(col) for col in _int_columns(attacks, 2))
        arg_weights = {row[1]: row[2] for row in args if row[2] is not None}
        if not supports and not arg_weights:
            return AF.from_indices(names, src, dst)
        ssrc, sdst = (keys.positions(col) for col in _int_columns(supports, 2))
        return BAF.from_indices(
            names,
            src,
            dst,
            ssrc,
            sdst,
            support_weights={
                (names[i], names[j]): w
                for i, j, (_, _, w) in zip(ssrc.tolist(), sdst.tolist(), supports, strict=True)
                if w is not None
            },
            argument_weights=arg_weights,
        )

    def graph(self, framework: str, at_revision: int | None = None):
        """A networkx view of the framework, with the stored attributes on nodes and edges."""
        import networkx as nx

        doc = self.export_document(framework, at_revision)
        g = nx.MultiDiGraph(name=framework)
        for arg in doc.arguments:
            g.add_node(arg.name, **{k: v for k, v in arg.__dict__.items() if k != "name"})
        for rel in doc.relations:
            g.add_edge(
                rel.src,
                rel.dst,
                key=rel.kind,
                kind=rel.kind,
                weight=rel.weight,
                provenance=rel.provenance,
            )
        return g

    def facts(
        self,
        subject: str | None = None,
        framework: str | None = None,
        *,
        predicate: str | None = None,
        retracted: bool = False,
    ) -> list[dict]:
        """Live facts, optionally of one subject, framework or predicate, oldest first.

        With ``retracted`` the retracted ones come too, and every fact says in which
        transaction it was created and retracted (``created_tx``, ``retracted_tx``,
        None while live): what a caller needs to see what an undo will bring back."""
        f = s.facts
        query = select(f).order_by(f.c.id)
        if not retracted:
            query = query.where(f.c.retracted_tx.is_(None))
        if subject is not None:
            query = query.where(f.c.subject == subject)
        if predicate is not None:
            query = query.where(f.c.predicate == predicate)
        with self._read() as conn:
            if framework is not None:
                query = query.where(f.c.framework_id == self._framework(conn, framework).id)
            rows = conn.execute(query).all()
        keys = ("id", "subject", "predicate", "object", "confidence", "provenance", "actor")
        keys += ("created_tx", "retracted_tx") if retracted else ()
        return [{k: getattr(row, k) for k in keys} for row in rows]

    def history(self, framework: str | None = None, limit: int | None = None) -> list[Change]:
        """Change-log entries, oldest first (only the last ``limit`` when given), of
        ``framework`` when given (:class:`NotFoundError` if there is none of that name).

        An undo spanning several frameworks is logged once with their names joined
        by commas; it belongs to the history of each of them."""
        _check_limit(limit)
        c = s.changes.c
        query = _with_transaction(select(s.changes)).order_by(c.seq.desc())
        if framework is not None:
            query = query.where(
                or_(c.framework == framework, c.framework.contains(",")),
            )
        with self._read() as conn:
            if framework is not None:
                self._framework(conn, framework)  # an unknown name is an error, not no history
            rows = conn.execute(query).all()
        entries = [_change(row) for row in reversed(rows)]
        if framework is not None:
            entries = [e for e in entries if framework in (e.framework or "").split(",")]
        return entries if limit is None else entries[-limit:] if limit else []

    def changes_since(self, seq: int) -> list[Change]:
        """Every change-log entry with sequence number greater than ``seq``."""
        with self._read() as conn:
            rows = conn.execute(
                _with_transaction(select(s.changes))
                .where(s.changes.c.seq > seq)
                .order_by(s.changes.c.seq)
            ).all()
        return [_change(row) for row in rows]

    def live_fact_copies(self, txid: int) -> list[int]:
        """The ids of the live facts that an undo of ``txid`` retracts although
        ``txid`` did not create them: copies of its facts that undos restored
        (:meth:`Transaction.undo`)."""
        with self._read() as conn:
            return _live_copies(conn, s.facts, txid, None)

    def undone(self, transactions: Iterable[TransactionInfo] | None = None) -> dict[int, int]:
        """Each transaction that is undone now → the undo that stands for it
        (:func:`standing_undos`); undoing that undo redoes the transaction.
        ``transactions``: every one of the KB, when the caller has read them already."""
        every = self.transactions() if transactions is None else transactions
        return standing_undos((t.txid, t.undoes) for t in every if t.undoes)

    def transactions(self) -> list[TransactionInfo]:
        """Every committed transaction, oldest first."""
        with self._read() as conn:
            rows = conn.execute(select(s.transactions).order_by(s.transactions.c.txid)).all()
        return [TransactionInfo(r.txid, r.actor, r.source, r.time, r.note, r.undoes) for r in rows]

    def integrity_problems(self) -> list[str]:
        """Every violated invariant (empty when the KB is sound), checked set-wise in SQL."""
        with self._read() as conn:
            return [problem for check in _INTEGRITY_CHECKS for problem in check(conn)]


def _count(conn: Connection, query: Any) -> int:
    return conn.execute(select(func.count()).select_from(query.subquery())).scalar_one()


def _check_argument_keys(conn: Connection) -> list[str]:
    """Live names unique; name ↔ key a bijection per framework; keys below ``next_key``."""
    a, f = s.arguments, s.frameworks
    problems = []
    live = a.c.retracted_tx.is_(None)
    dup = select(a.c.framework_id, a.c.name).where(live).group_by(a.c.framework_id, a.c.name)
    if _count(conn, dup.having(func.count() > 1)):
        problems.append("duplicate live argument names")
    for one, many in ((a.c.name, a.c.arg_key), (a.c.arg_key, a.c.name)):
        query = (
            select(a.c.framework_id, one)
            .group_by(a.c.framework_id, one)
            .having(func.count(many.distinct()) > 1)
        )
        if _count(conn, query):
            problems.append(f"arguments: an argument {one.name} has several {many.name}s")
    beyond = select(a.c.id).join(f, f.c.id == a.c.framework_id).where(a.c.arg_key >= f.c.next_key)
    if _count(conn, beyond):
        problems.append("arguments: keys at or beyond their framework's next_key")
    return problems


def _check_relation_ends(conn: Connection) -> list[str]:
    """Every live relation joins two live arguments of its own framework."""
    a, r = s.arguments, s.relations
    problems = []
    for end in (r.c.src_key, r.c.dst_key):
        dangling = select(r.c.id, r.c.kind).where(
            r.c.retracted_tx.is_(None),
            ~exists().where(
                a.c.framework_id == r.c.framework_id,
                a.c.arg_key == end,
                a.c.retracted_tx.is_(None),
            ),
        )
        n = _count(conn, dangling)
        if n:
            problems.append(
                f"relations: {n} live relations whose {end.name} is not a live argument"
            )
    return problems


def _check_row_transactions(conn: Connection) -> list[str]:
    """Rows are created by, and retracted after, committed transactions."""
    t = s.transactions
    problems = []
    for table in s.LIVE_TABLES.values():
        bad = select(table.c.id).where(table.c.retracted_tx < table.c.created_tx)
        n = _count(conn, bad)
        if n:
            problems.append(f"{table.name}: {n} rows retracted before created")
        for column in (table.c.created_tx, table.c.retracted_tx):
            orphan = select(table.c.id).where(
                column.is_not(None), ~exists().where(t.c.txid == column)
            )
            n = _count(conn, orphan)
            if n:
                problems.append(f"{table.name}: {n} rows name a missing {column.name}")
    return problems


_INTEGRITY_CHECKS = (_check_argument_keys, _check_relation_ends, _check_row_transactions)


def _split_opts(opts: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """Separate transaction metadata (actor, source, note, expected_revision) from the rest."""
    keys = ("actor", "source", "note", "expected_revision")
    meta = {k: opts.pop(k) for k in keys if k in opts}
    return meta, opts


def _with_transaction(query: Any) -> Any:
    """``query`` of change-log rows with their transaction's source and note."""
    t = s.transactions
    return query.add_columns(t.c.source.label("tx_source"), t.c.note.label("tx_note")).join(
        t, t.c.txid == s.changes.c.txid
    )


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
        source=row.tx_source,
        note=row.tx_note,
    )


__all__ = [
    "Change",
    "KBError",
    "KnowledgeBase",
    "Transaction",
    "TransactionInfo",
    "check_framework_name",
    "default_actor",
]
