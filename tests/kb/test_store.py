"""The knowledge base: writes, integrity, soft retraction, undo, revisions, history."""

from __future__ import annotations

import os

import pytest

from kb.engine import sqlite_file
from kb.errors import DuplicateError, IntegrityError, NotFoundError, StaleRevisionError
from kb.formats.document import ArgumentRecord, Document, RelationRecord
from kb.store import KnowledgeBase
from reasoning.framework import AF, BAF


def small(kb: KnowledgeBase, name: str = "f") -> None:
    for a in "abc":
        kb.add_argument(name, a)
    kb.add_attack(name, "a", "b")
    kb.add_attack(name, "b", "c")


def test_a_kb_not_there_is_refused_when_it_must_exist_and_nothing_is_made(kb_url, content):
    with pytest.raises(NotFoundError, match="no knowledge base at .*`seewhy kb init"):
        KnowledgeBase(kb_url, existing=True)
    file = sqlite_file(kb_url)
    assert file is None or not os.path.exists(file)  # no SQLite file made
    assert content() == {}  # and no table
    with KnowledgeBase(kb_url) as kb:
        kb.add_argument("f", "a")
    with KnowledgeBase(kb_url, existing=True) as kb:
        assert [a.name for a in kb.arguments("f")] == ["a"]


def test_snapshot_is_the_reasoning_value(kb):
    small(kb)
    af = kb.snapshot("f")
    assert isinstance(af, AF) and not isinstance(af, BAF)
    assert af == AF("abc", [("a", "b"), ("b", "c")])
    kb.add_support("f", "c", "a", weight=2.0)
    baf = kb.snapshot("f")
    assert isinstance(baf, BAF)
    assert baf.supports == {("c", "a")} and baf.support_weight(("c", "a")) == 2.0
    g = kb.graph("f")
    assert g.has_edge("c", "a", key="support") and g.has_edge("a", "b", key="attack")


def test_argument_structure_and_provenance_round_trip(kb):
    kb.add_argument(
        "learner1", "h1", label="red → push", premises=("color=red",), conclusion="push",
        weight=0.5, kind="hypothesis", source="learner", actor="abl",
    )  # fmt: skip
    (arg,) = kb.arguments("learner1")
    assert arg.premises == ("color=red",) and arg.conclusion == "push"
    assert arg.source == "learner" and arg.actor == "abl" and arg.weight == 0.5


@pytest.mark.parametrize(
    "op",
    [
        lambda kb: kb.add_attack("f", "a", "zz"),
        lambda kb: kb.add_attack("g", "a", "b"),  # other framework
        lambda kb: kb.add_support("f", "zz", "a"),
        lambda kb: kb.add_relation("f", "likes", "a", "b"),
        lambda kb: kb.add_argument("f", "a"),  # duplicate
        lambda kb: kb.add_argument("f", "  "),
        lambda kb: kb.add_attack("f", "a", "b"),  # duplicate edge
        lambda kb: kb.add_argument("f", "d", source="oracle"),
        lambda kb: kb.retract_argument("f", "zz"),
        lambda kb: kb.retract_relation("f", "attack", "c", "a"),
        lambda kb: kb.undo(9999),
    ],
)
def test_refused_changes_change_nothing(kb, content, op):
    small(kb)
    kb.create_framework("g")
    kb.add_argument("g", "x")
    before = content()
    with pytest.raises((IntegrityError, NotFoundError)):
        op(kb)
    assert content() == before


def test_retracted_argument_cannot_be_attacked_and_takes_its_relations(kb):
    small(kb)
    kb.retract_argument("f", "b")
    assert kb.snapshot("f") == AF("ac", [])
    with pytest.raises(IntegrityError):
        kb.add_attack("f", "a", "b")
    assert kb.integrity_problems() == []


def test_failing_bulk_import_leaves_content_unchanged(kb, content):
    small(kb)
    before = content()
    args = [ArgumentRecord(str(i)) for i in range(5000)]
    rels = [RelationRecord("attack", str(i), str(i + 1)) for i in range(4999)]
    rels.append(RelationRecord("attack", "0", "missing"))
    with pytest.raises(IntegrityError, match="missing"):
        kb.import_document(Document("big", args, rels))
    with pytest.raises(DuplicateError):
        kb.import_document(Document("f", [ArgumentRecord("a")]))
    assert content() == before


def test_bulk_import_collapses_duplicate_edges_and_links_to_existing(kb):
    small(kb)
    doc = Document(
        "f",
        [ArgumentRecord("d"), ArgumentRecord("e", source="perception")],
        [RelationRecord("attack", "d", "a"), RelationRecord("attack", "d", "a"),
         RelationRecord("attack", "a", "b"), RelationRecord("support", "e", "e")],
    )  # fmt: skip
    kb.import_document(doc)
    fw = kb.snapshot("f")
    assert set(fw.names) == set("abcde")
    assert fw.attacks == {("a", "b"), ("b", "c"), ("d", "a")}
    assert fw.supports == {("e", "e")}
    assert kb.integrity_problems() == []


def test_undo_of_every_op_restores_the_previous_state(kb):
    small(kb)
    steps = [
        lambda: kb.add_argument("f", "d"),
        lambda: kb.add_attack("f", "c", "a"),
        lambda: kb.add_support("f", "a", "c", weight=3.0),
        lambda: kb.retract_relation("f", "attack", "a", "b"),
        lambda: kb.retract_argument("f", "b"),
        lambda: kb.import_document(Document("f", [ArgumentRecord("x")],
                                            [RelationRecord("attack", "x", "a")])),
        lambda: kb.create_framework("other"),
    ]  # fmt: skip
    for step in steps:
        before_fw, before_doc = kb.snapshot("f"), kb.export_document("f")
        txid = step()
        undo_tx = kb.undo(txid)
        assert kb.snapshot("f") == before_fw
        assert sorted(kb.export_document("f").relations, key=repr) == sorted(
            before_doc.relations, key=repr
        )
        assert {a.name for a in kb.export_document("f").arguments} == {
            a.name for a in before_doc.arguments
        }
        kb.undo(undo_tx)  # redo: the undo is itself undoable
        kb.undo(undo_tx + 1)  # and back again
        assert kb.snapshot("f") == before_fw
    assert kb.integrity_problems() == []


def test_undo_refuses_when_a_restored_relation_lost_its_argument(kb, content):
    small(kb)
    tx = kb.retract_relation("f", "attack", "a", "b")
    kb.retract_argument("f", "b")
    before = content()
    with pytest.raises(IntegrityError, match="no longer live"):
        kb.undo(tx)
    assert content() == before


def test_snapshot_at_a_revision_is_time_travel(kb):
    small(kb)
    r1 = kb.revision("f")
    tx = kb.retract_argument("f", "a")
    kb.undo(tx)
    kb.add_argument("f", "z")
    assert kb.snapshot("f", at_revision=r1) == AF("abc", [("a", "b"), ("b", "c")])
    assert kb.snapshot("f", at_revision=tx) == AF("bc", [("b", "c")])
    assert set(kb.snapshot("f").names) == set("abcz")


def test_a_revision_the_kb_has_not_reached_is_refused_not_read_as_now(kb):
    small(kb)
    latest = kb.revision("f")
    assert kb.snapshot("f", at_revision=0) == AF("", [])
    for read in (kb.snapshot, kb.export_document, kb.arguments):
        for revision in (latest + 1, -1):
            with pytest.raises(NotFoundError, match=f"no revision {revision}: .* 0 to {latest}"):
                read("f", at_revision=revision)


def test_the_history_of_an_unknown_framework_is_an_error(kb):
    small(kb)
    with pytest.raises(NotFoundError, match="no framework named 'nope'"):
        kb.history("nope")


def test_stale_revision_is_refused(kb):
    small(kb)
    seen = kb.revision("f")
    kb.add_argument("f", "d", expected_revision=seen)
    with pytest.raises(StaleRevisionError, match="reload"):
        kb.add_argument("f", "e", expected_revision=seen)
    assert "e" not in kb.snapshot("f")


def test_history_and_changes_since(kb):
    small(kb)
    entries = kb.history("f")
    assert [e.op for e in entries] == [
        "create_framework", "add_argument", "add_argument", "add_argument",
        "add_attack", "add_attack",
    ]  # fmt: skip
    assert len({e.txid for e in entries}) == 5  # create+first argument share a transaction
    last = entries[-1].seq
    kb.add_argument("f", "d", actor="alice", note="why not")
    new = kb.changes_since(last)
    assert [(e.op, e.actor, e.after["name"]) for e in new] == [("add_argument", "alice", "d")]
    assert kb.history("f", limit=1) == new
    assert kb.transactions()[-1].note == "why not"


def test_facts_are_recorded_with_provenance(kb):
    kb.add_fact("obj1", "has_part", "handle", confidence=0.9, framework="scene")
    (fact,) = kb.facts("obj1")
    assert fact["predicate"] == "has_part" and fact["confidence"] == 0.9
    assert fact["provenance"] == "perception"


def test_facts_with_retracted_ones_say_which_transactions_made_and_retracted_them(kb):
    first = kb.add_fact("obj1", "has_part", "handle")
    kb.add_fact("obj1", "like", "mug")
    (handle,) = kb.facts(predicate="has_part")
    gone = kb.retract_fact(handle["id"])
    assert kb.facts(predicate="has_part") == []
    (row,) = kb.facts(predicate="has_part", retracted=True)
    assert (row["object"], row["created_tx"], row["retracted_tx"]) == ("handle", first, gone)
    back = kb.undo(gone)
    rows = kb.facts("obj1", predicate="has_part", retracted=True)
    assert [(r["created_tx"], r["retracted_tx"]) for r in rows] == [(first, gone), (back, None)]
    assert [f["object"] for f in kb.facts("obj1")] == ["mug", "handle"]


def test_transaction_groups_operations(kb):
    with kb.transaction(actor="bob", note="batch") as tx:
        tx.add_argument("f", "a")
        tx.add_argument("f", "b")
        tx.add_relation("f", "attack", "a", "b")
    assert kb.revision("f") == tx.txid
    with pytest.raises(IntegrityError), kb.transaction() as tx2:
        tx2.add_argument("f", "c")
        tx2.add_relation("f", "attack", "c", "nope")
    assert "c" not in kb.snapshot("f")
    kb.undo(tx.txid)
    assert len(kb.snapshot("f")) == 0


def test_migrations_are_idempotent(kb_url, content):
    KnowledgeBase(kb_url).close()
    before = content()
    KnowledgeBase(kb_url).close()
    assert content() == before


def test_undo_follows_the_copies_that_an_undo_restored(kb):
    """Add, retract, undo the retraction, undo the add: what the add created is gone,
    whether it is an argument, a relation or a fact; undoing that undo brings it back."""
    small(kb)
    cases = [
        (lambda: kb.add_argument("f", "x"), lambda: kb.retract_argument("f", "x"),
         lambda: "x" in kb.snapshot("f").names),
        (lambda: kb.add_attack("f", "c", "a"), lambda: kb.retract_relation("f", "attack", "c", "a"),
         lambda: ("c", "a") in kb.snapshot("f").attacks),
        (lambda: kb.add_fact("o", "like", "mug"),
         lambda: kb.retract_fact(kb.facts("o")[0]["id"]), lambda: bool(kb.facts("o"))),
    ]  # fmt: skip
    for add, retract, present in cases:
        before = kb.snapshot("f")
        added = add()
        retracted = retract()
        kb.undo(retracted)
        assert present()
        gone = kb.undo(added)
        assert not present() and kb.snapshot("f") == before
        kb.undo(gone)  # redo the add: the thing is back, once
        assert present()
        kb.undo(kb.transactions()[-1].txid)
        assert not present()
    assert kb.integrity_problems() == []


def test_a_transaction_undone_already_is_not_undone_again(kb, content):
    small(kb)
    kb.add_fact("o", "like", "mug")
    retracted = kb.retract_fact(kb.facts("o")[0]["id"])
    back = kb.undo(retracted)
    before = content()
    with pytest.raises(IntegrityError, match=f"{retracted} is undone already, by {back}"):
        kb.undo(retracted)  # would restore a second copy of the fact
    assert content() == before and len(kb.facts("o")) == 1
    assert kb.undone() == {retracted: back}
    redo = kb.undo(back)  # undoing the undo redoes the retraction …
    assert kb.undone() == {back: redo} == kb.undone(kb.transactions())
    kb.undo(retracted)  # … after which it can be undone again
    assert len(kb.facts("o")) == 1


def test_an_undo_that_would_change_nothing_is_refused_and_blocks_no_later_undo(kb, content):
    small(kb)
    kb.add_argument("f", "p")
    attack = kb.add_attack("f", "p", "c")
    gone = kb.retract_argument("f", "p")  # retracts the attack with p
    before = content()
    with pytest.raises(IntegrityError, match=rf"nothing of transaction {attack} is left.*by "
                       rf"transaction {gone}\b"):  # fmt: skip
        kb.undo(attack)
    assert content() == before  # no undo recorded
    kb.undo(gone)  # p and its attack are back …
    assert ("p", "c") in kb.snapshot("f").attacks
    kb.undo(attack)  # … and the attack can be undone, once
    assert ("p", "c") not in kb.snapshot("f").attacks and "p" in kb.snapshot("f").names


def test_an_undo_of_a_change_without_rows_still_works(kb):
    created = kb.create_framework("empty")
    assert kb.undo(created) > created  # nothing but the framework: not "taken away"


@pytest.mark.parametrize("weight", [float("inf"), float("-inf"), float("nan")])
def test_non_finite_weights_are_refused_and_nothing_is_written(kb, content, weight):
    small(kb)
    before = content()
    with pytest.raises(IntegrityError, match="weight must be finite"):
        kb.add_argument("f", "w", weight=weight)
    for kind in ("attack", "support"):
        with pytest.raises(IntegrityError, match="weight must be finite"):
            kb.add_relation("f", kind, "a", "c", weight=weight)
    with pytest.raises(IntegrityError, match="'x': weight must be finite"):
        kb.import_document(Document("g", [ArgumentRecord("x", weight=weight)]))
    doc = Document("g", [ArgumentRecord("x")], [RelationRecord("support", "x", "x", weight)])
    with pytest.raises(IntegrityError, match="support 'x' -> 'x': weight must be finite"):
        kb.import_document(doc)
    with pytest.raises(IntegrityError, match="weight must be finite"):
        kb.import_framework(BAF(["x"], argument_weights={"x": weight}), "g")
    assert content() == before


def test_history_entries_carry_their_transaction_source_and_note(kb):
    kb.add_argument("f", "a", note="why a")
    kb.add_fact("o", "like", "mug", note="seen")
    entries = kb.history()
    assert [(e.op, e.source, e.note) for e in entries] == [
        ("create_framework", "expert", "why a"),
        ("add_argument", "expert", "why a"),
        ("add_fact", "perception", "seen"),
    ]
    assert kb.changes_since(0) == entries


def test_an_expected_revision_ahead_or_negative_is_refused_as_such(kb):
    small(kb)
    now = kb.revision("f")
    with pytest.raises(StaleRevisionError, match=rf"revision 99 is ahead of framework 'f' "
                       rf"\(at revision {now}\)"):  # fmt: skip
        kb.add_argument("f", "z", expected_revision=99)
    with pytest.raises(IntegrityError, match="expected revision must be a number 0 or more"):
        kb.add_argument("f", "z", expected_revision=-1)
    assert kb.revision("f") == now


def test_export_before_the_framework_existed_is_refused(kb):
    small(kb)
    created = kb.add_argument("g", "x")
    with pytest.raises(NotFoundError, match=f"'g' did not exist at revision 1 .* at revision "
                       f"{created}"):  # fmt: skip
        kb.export_document("g", 1)
    assert [a.name for a in kb.export_document("g", created).arguments] == ["x"]
    assert kb.snapshot("g", at_revision=1) == AF("", [])  # time travel reads it as empty


def test_a_framework_name_with_a_comma_is_refused(kb):
    """The change log joins the frameworks of an undo that spans several with commas,
    so a comma in a name would put that framework's changes into another's history."""
    with pytest.raises(IntegrityError, match="must not hold a comma"), kb.transaction() as tx:
        tx.add_argument("x,y", "a")
    assert kb.frameworks() == []
