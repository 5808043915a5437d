"""Numbered migrations: a version-1 database upgrades in place, on both backends."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import psycopg
from sqlalchemy import create_engine, inspect, select

from kb import schema as s
from kb.migrations import LATEST
from kb.store import KnowledgeBase
from reasoning import AF

V1 = Path(__file__).with_name("data")


V1_DATA = """
INSERT INTO schema_version VALUES (1, '2024-01-01T00:00:00+00:00');
INSERT INTO transactions (actor, source, time) VALUES ('old', 'expert', 't');
INSERT INTO frameworks (name, created_tx, revision) VALUES ('f', 1, 1);
INSERT INTO arguments (framework_id, name, source, created_tx, retracted_tx) VALUES
  (1, 'a', 'expert', 1, NULL), (1, 'b', 'expert', 1, NULL),
  (1, 'c', 'expert', 1, 1), (1, 'c', 'expert', 1, NULL);
INSERT INTO relations (framework_id, kind, src, dst, provenance, created_tx) VALUES
  (1, 'attack', 'a', 'b', 'expert', 1), (1, 'attack', 'c', 'a', 'expert', 1);
"""
"""One framework, with a retracted and a live copy of argument ``c``."""


def _make_v1(url: str) -> None:
    """A version-1 KB: the frozen version-1 DDL and :data:`V1_DATA`."""
    if url.startswith("sqlite"):
        con = sqlite3.connect(url.removeprefix("sqlite:///"))
        con.executescript((V1 / "schema_v1.sqlite.sql").read_text() + V1_DATA)
        con.close()
        return
    with psycopg.connect(url.replace("+psycopg", "")) as con:
        con.execute((V1 / "schema_v1.postgresql.sql").read_text() + V1_DATA)


def test_version_1_database_upgrades_and_keeps_its_content(kb_url, content):
    _make_v1(kb_url)
    with KnowledgeBase(kb_url) as kb:
        assert kb.snapshot("f") == AF("abc", [("a", "b"), ("c", "a")])
        assert kb.integrity_problems() == []
        kb.add_argument("f", "d" * 5000, actor="x" * 1000)  # v2: no VARCHAR limits
        tx = kb.retract_argument("f", "c")
        kb.undo(tx)  # the restored copy of c keeps its key, so its attack comes back
        assert ("c", "a") in kb.snapshot("f").attacks
    before = content()
    KnowledgeBase(kb_url).close()  # idempotent: nothing more to do
    assert content() == before
    engine = create_engine(kb_url)
    with engine.connect() as conn:
        versions = sorted(conn.execute(select(s.schema_version.c.version)).scalars())
        indexes = {ix["name"] for ix in inspect(conn).get_indexes("facts")}
    engine.dispose()
    assert versions == list(range(1, LATEST + 1))
    assert {"ix_facts_subject", "ix_facts_predicate"} <= indexes  # versions 1 and 3
