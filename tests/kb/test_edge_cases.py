"""Awkward but legal input, handled on both backends; what cannot be stored is refused clearly."""

from __future__ import annotations

import pytest

from kb import formats
from kb.errors import IntegrityError, NotFoundError, UnavailableError
from kb.formats import FormatError
from kb.formats.document import ArgumentRecord, Document, RelationRecord
from kb.store import KnowledgeBase
from reasoning import AF, grounded
from reasoning.framework import FrameworkError

ODD_NAMES = [
    'say "hi"', "it's", "back\\slash", "two words", "ünïcödé ∀x", "🙂", "tab\there",
    "new\nline", "semi;colon", "-- not a comment", "'); DROP TABLE arguments; --",
]  # fmt: skip


def test_odd_names_survive_the_kb_and_every_format_that_can_hold_them(kb):
    doc = Document(
        'odd ∀ "framework"',
        [ArgumentRecord(n, label=n * 3) for n in ODD_NAMES],
        [RelationRecord("attack", a, b) for a, b in zip(ODD_NAMES, ODD_NAMES[1:], strict=False)]
        + [RelationRecord("attack", ODD_NAMES[0], ODD_NAMES[0])],
    )
    kb.import_document(doc)
    back = kb.export_document(doc.name)
    assert [a.name for a in back.arguments] == ODD_NAMES
    assert [a.label for a in back.arguments] == [n * 3 for n in ODD_NAMES]
    assert kb.snapshot(doc.name) == doc.to_framework()
    for fmt, f in formats.FORMATS.items():
        if not f.can_read:
            continue
        try:
            text = formats.write(back, fmt)
        except FormatError as exc:  # refused clearly: the format cannot express a name
            assert "cannot" in str(exc)
            continue
        assert formats.parse(text, fmt, name=doc.name).to_framework() == doc.to_framework()


def test_very_long_names_labels_and_actors(kb):
    name, label = "n" * 10_000, "l" * 1_000_000
    kb.add_argument("long", name, label=label, actor="a" * 5_000)
    (arg,) = kb.arguments("long")
    assert (arg.name, arg.label, arg.actor) == (name, label, "a" * 5_000)


def test_zero_argument_frameworks(kb):
    kb.import_document(Document("empty"))
    kb.create_framework("bare")
    for name in ("empty", "bare"):
        af = kb.snapshot(name)
        assert af == AF([]) and grounded(af) == frozenset()
        assert formats.parse(formats.write(kb.export_document(name), "i23"), "i23").arguments == []
    kb.import_framework(AF([]), "empty2")
    assert len(kb.snapshot("empty2")) == 0


def test_self_attacks_are_kept(kb):
    kb.add_argument("s", "a")
    kb.add_attack("s", "a", "a")
    assert kb.snapshot("s").attacks == {("a", "a")}
    assert grounded(kb.snapshot("s")) == frozenset()


def test_a_million_duplicate_edges_collapse_to_one(kb):
    text = "p af 2\n" + "1 2\n" * 1_000_000
    doc = formats.parse(text, "i23", name="dups")
    assert len(doc.relations) == 1
    kb.import_document(doc)
    kb.import_document(
        Document("dups", [], [RelationRecord("attack", "1", "2")] * 1_000_000)
    )  # again, a million times, against the live KB: nothing new
    assert kb.snapshot("dups") == AF(["1", "2"], [("1", "2")])
    assert kb.frameworks()[0]["relations"] == 1


@pytest.mark.parametrize("name", ["", "   ", None, 7])
def test_unusable_names_are_refused(kb, name):
    with pytest.raises(IntegrityError, match="non-empty string"):
        kb.add_argument("f", name)
    with pytest.raises(IntegrityError, match="non-empty string"):
        kb.import_document(Document("g", [ArgumentRecord(name)]))


@pytest.mark.parametrize("name", ["", "   "])
def test_an_import_into_an_unusable_framework_name_is_refused(kb, name):
    with pytest.raises(IntegrityError, match="framework name must be a non-empty string"):
        kb.import_document(Document("g", [ArgumentRecord("a")]), name)
    assert kb.frameworks() == []


@pytest.mark.parametrize("existing", [False, True])
def test_a_file_that_is_not_an_sqlite_database_is_refused_in_one_line(tmp_path, existing):
    path = tmp_path / "notadb.db"
    path.write_text("hello\n")
    with pytest.raises(UnavailableError) as caught:
        KnowledgeBase(f"sqlite:///{path}", existing=existing)
    assert str(caught.value) == f"sqlite:///{path}: not an SQLite database (file is not a database)"
    assert path.read_text() == "hello\n" and sorted(tmp_path.iterdir()) == [path]


@pytest.mark.parametrize(
    ("url", "shown", "reason"),
    [
        ("bogus://x", "bogus://x", "Can't load plugin"),
        ("sqlite:////no/such/dir/kb.db", "sqlite:////no/such/dir/kb.db", "unable to open"),
        ("postgresql://bob:secret@127.0.0.1:1/db", "postgresql://bob:***@127.0.0.1:1/db", "1"),
        ("not a url", "not a url", "Could not parse"),
        ("mysql://x/y", "mysql://x/y", "database driver 'MySQLdb' is not installed"),
    ],
)
def test_a_kb_that_cannot_be_opened_is_named_without_its_password(url, shown, reason):
    with pytest.raises(UnavailableError) as caught:
        KnowledgeBase(url)
    message = str(caught.value)
    assert message.startswith(f"cannot open the KB {shown}: ") and reason in message
    assert "secret" not in message


@pytest.mark.parametrize(
    ("args", "opts", "message"),
    [
        ((None, "p", "o"), {}, "fact subject must be a non-empty string"),
        (("s", "", "o"), {}, "fact predicate must be a non-empty string"),
        (("s", "p", 3), {}, "fact object must be a non-empty string"),
        (("s", "p", "o"), {"confidence": "high"}, "fact confidence must be a number"),
        (("s", "p", "o"), {"confidence": True}, "fact confidence must be a number"),
        (("s", "p", "o"), {"confidence": float("nan")}, "fact confidence must be finite"),
        (("s", "p", "o"), {"confidence": 5.0}, r"fact confidence must be in \[0, 1\]"),
        (("s", "p", "o"), {"confidence": -0.1}, r"fact confidence must be in \[0, 1\]"),
    ],
)
def test_unusable_facts_are_refused_before_any_sql(kb, args, opts, message):
    with pytest.raises(IntegrityError, match=message):
        kb.add_fact(*args, **opts)
    with pytest.raises(IntegrityError, match=message), kb.transaction() as tx:
        tx.add_fact(*args, **opts)
    assert kb.facts() == []


def test_facts_at_the_edges_of_what_is_usable_are_stored(kb):
    kb.add_fact("s", "p", "1", confidence=0)
    kb.add_fact("s", "p", '{"mug": 0.5}', confidence=1)
    kb.add_fact("s", "p", "o", confidence=None)
    assert [f["confidence"] for f in kb.facts()] == [0, 1, None]


@pytest.mark.parametrize("txid", [True, "1", 1.0, None])
def test_a_transaction_id_that_is_no_int_is_refused_before_any_sql(kb, txid):
    kb.add_argument("f", "a")
    with pytest.raises(NotFoundError, match="transaction id must be an int"):
        kb.undo(txid)
    assert len(kb.transactions()) == 1


@pytest.mark.parametrize("revision", [True, "1", 1.0])
def test_a_revision_that_is_no_int_is_refused(kb, revision):
    kb.add_argument("f", "a")
    with pytest.raises(NotFoundError, match="revision must be an int"):
        kb.snapshot("f", at_revision=revision)


def test_history_limits_zero_and_negative(kb):
    kb.add_argument("f", "a")
    kb.add_argument("f", "b")
    assert kb.history(limit=0) == []
    assert len(kb.history(limit=1)) == 1
    assert len(kb.history(limit=10)) == len(kb.history()) == 3  # create_framework, a, b
    with pytest.raises(IntegrityError, match="limit must not be negative"):
        kb.history(limit=-1)
    with pytest.raises(IntegrityError, match="limit must be an int"):
        kb.history(limit="1")


@pytest.mark.parametrize(
    ("opts", "message"),
    [
        ({"premises": "rain"}, "premises must be a sequence of strings, not a str"),
        ({"premises": ["rain", 1]}, "premises must be a sequence of strings"),
        ({"premises": 3}, "premises must be a sequence of strings"),
        ({"label": 123}, "label must be a string, not int"),
    ],
)
def test_unusable_premises_and_labels_are_refused(kb, opts, message):
    with pytest.raises(IntegrityError, match=message):
        kb.add_argument("f", "a", **opts)
    kb.add_argument("f", "a", premises=("rain", "wind"), label="A")
    assert kb.arguments("f")[0].premises == ("rain", "wind")


@pytest.mark.parametrize("fw", [[("x", "y")], None, "xy"])
def test_importing_what_is_no_framework_is_refused(kb, fw):
    with pytest.raises(FrameworkError, match="an AF or BAF is expected"):
        kb.import_framework(fw, "g")
    assert kb.frameworks() == [] and kb.transactions() == []
