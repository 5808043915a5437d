"""Previewing and committing expert changes (:mod:`ui.app.changes`) and the status
helpers they use (:mod:`ui.app.status`), on a real SQLite KB and the real solver."""

from __future__ import annotations

import pytest

from kb.errors import KBError, StaleRevisionError
from kb.store import KnowledgeBase
from reasoning import AF, BAF
from ui.app.changes import AddArgument, AddRelation, RetractRelation, commit, preview
from ui.app.status import StatusChange, semantics_for, status_diff, statuses


@pytest.fixture
def demo(kb: KnowledgeBase) -> KnowledgeBase:
    with kb.transaction(actor="seed") as tx:
        for name in ("a", "b", "c"):
            tx.add_argument("demo", name)
        tx.add_relation("demo", "attack", "a", "b")
        tx.add_argument("other", "x")
    return kb


def test_grounded_labelling() -> None:
    af = AF(["a", "b", "c", "d"], [("a", "b"), ("c", "d"), ("d", "c")])
    assert statuses(af, "GR") == {"a": "in", "b": "out", "c": "undecided", "d": "undecided"}


def test_multi_extension_statuses() -> None:
    af = AF(["a", "b", "c"], [("a", "b"), ("b", "a"), ("a", "c")])
    assert statuses(af, "PR") == {"a": "credulous", "b": "credulous", "c": "credulous"}
    assert statuses(AF(["a"], [("a", "a")]), "ST") == {"a": "no extension"}


def test_bipolar_semantics_are_offered_for_bafs_only() -> None:
    assert "DPR" not in semantics_for(AF(["a"]))
    assert "DPR" in semantics_for(BAF(["a", "b"], [], [("a", "b")]))


def test_status_diff_lists_new_and_moved_arguments() -> None:
    before = AF(["a", "b"], [("a", "b")])
    after = AF(["a", "b", "z"], [("a", "b"), ("z", "a")])
    assert status_diff(before, after, "GR") == [
        StatusChange("a", "in", "out"),
        StatusChange("b", "out", "in"),
        StatusChange("z", None, "in"),
    ]


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (AddRelation("attack", "zz", "a"), "no live argument 'zz'"),
        (AddRelation("attack", "a", "x"), "no live argument 'x' in framework 'demo'"),
        (AddRelation("support", "a", ""), "no live argument ''"),
        (RetractRelation("attack", "b", "a"), "no live attack 'b' -> 'a'"),
    ],
)
def test_preview_refuses_what_the_kb_refuses_and_writes_nothing(
    demo: KnowledgeBase, change, message: str
) -> None:
    log = len(demo.history())
    with pytest.raises(KBError, match=message):
        preview(demo, "demo", change, "GR")
    assert len(demo.history()) == log
    assert demo.revision("demo") == 1


def test_commit_is_refused_when_the_framework_moved_on(demo: KnowledgeBase) -> None:
    pending = preview(demo, "demo", AddArgument("d", conclusion="cup"), "GR")
    assert pending.effects == (StatusChange("d", None, "in"),)
    demo.add_attack("demo", "c", "a", actor="someone else")
    with pytest.raises(StaleRevisionError):
        commit(pending, demo, actor="me", note=None)
    assert "d" not in demo.snapshot("demo")
    fresh = preview(demo, "demo", AddArgument("d"), "GR")
    txid = commit(fresh, demo, actor="me", note="second try")
    assert demo.revision("demo") == txid and "d" in demo.snapshot("demo")
