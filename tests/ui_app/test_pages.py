"""Each page's logic in :class:`~streamlit.testing.v1.AppTest`, on a real SQLite KB.

The seeded framework ``demo`` (see ``conftest.py``): ``a`` attacks ``b``, ``c``
stands alone, ``r`` is a learner rule ``p, q → cup``.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from streamlit.testing.v1 import AppTest

from kb import formats
from kb.formats.document import ArgumentRecord, Document, RelationRecord
from kb.store import KnowledgeBase
from ui.app.graph_view import FULL_VIEW_LIMIT
from ui.app.session import ACTOR_KEY, SELECT_KEY, SELECTED_KEY

SUITES = Path(__file__).resolve().parents[1] / "regress"


def metrics(at: AppTest) -> dict[str, str]:
    return {m.label: m.value for m in at.metric}


def texts(elements) -> str:
    return "\n".join(str(e.value) for e in elements)


def preview_attack(at: AppTest, src: str, dst: str, note: str = "") -> AppTest:
    at.radio(key="inject_action").set_value("Add attack / support").run()
    at.text_input(key="inject_note").set_value(note)
    at.selectbox(key="rel_src").set_value(src)
    at.selectbox(key="rel_dst").set_value(dst)
    return at.button[0].click().run()  # the form's "Preview change"


def commit_button(at: AppTest):
    return next(b for b in at.button if b.label == "Commit")


# -- Graph -------------------------------------------------------------------------------


def test_graph_counts_statuses_under_the_chosen_semantics(open_page) -> None:
    at = open_page("graph")
    assert at.title[0].value == "Argument graph"
    assert metrics(at) == {"in": "3", "out": "1", "undecided": "0"}
    at.selectbox(key="graph_semantics").set_value("PR").run()
    assert metrics(at) == {"skeptical": "3", "credulous": "0", "rejected": "1", "no extension": "0"}


def test_graph_filters_by_source_and_label(open_page) -> None:
    at = open_page("graph")
    at.multiselect(key="graph_sources").set_value(["learner"]).run()
    assert "1 of 4 arguments shown" in texts(at.caption)
    at.multiselect(key="graph_sources").set_value(["expert", "learner"])
    at.text_input(key="graph_text").set_value("claim").run()
    assert "3 of 4 arguments shown" in texts(at.caption)


def test_graph_focus_view_and_selection(open_page) -> None:
    at = open_page("graph")
    at.selectbox(key="graph_focus").set_value("b")
    at.number_input(key="graph_radius").set_value(1).run()
    assert "2 of 4 arguments shown" in texts(at.caption)
    at.session_state[SELECTED_KEY] = "r"  # what tapping a node in the component stores
    at.run()
    assert "p, q → cup" in texts(at.markdown)


def test_graph_of_a_large_framework_starts_in_the_focus_view(open_page, app_kb) -> None:
    n = FULL_VIEW_LIMIT + 1
    names = [f"x{i}" for i in range(n)]
    doc = Document("big", [ArgumentRecord(x) for x in names])
    doc.relations = [RelationRecord("attack", names[i], names[i + 1]) for i in range(n - 1)]
    app_kb.import_document(doc)
    at = open_page("graph", {SELECT_KEY: "big"})
    assert at.selectbox(key="graph_focus").value == "x0"
    assert f"3 of {n} arguments shown" in texts(at.caption)
    assert metrics(at) == {"in": str((n + 1) // 2), "out": str(n // 2), "undecided": "0"}


# -- Why ---------------------------------------------------------------------------------


def test_why_explains_rejection_with_a_graph(open_page) -> None:
    at = open_page("why")
    at.selectbox(key="why_argument").set_value("b").run()
    assert "b** is not accepted (credulous, GR): grounded-undefended" in at.error[0].value
    assert "undefended attackers of b: a" in at.code[0].value
    (chart,) = at.get("graphviz_chart")
    assert '"a" -> "b"' in chart.proto.spec


def test_why_starts_from_the_selected_argument_and_shows_its_rule(open_page) -> None:
    at = open_page("why", {SELECTED_KEY: "r"})
    assert at.selectbox(key="why_argument").value == "r"
    assert "**Rule** (learner): p, q → cup" in texts(at.markdown)
    at.selectbox(key="why_semantics").set_value("PR")
    at.radio(key="why_mode").set_value("skeptical").run()
    assert at.success[0].value.startswith("**r** is accepted (skeptical, PR)")


# -- Inject ------------------------------------------------------------------------------


def test_inject_attack_previews_then_commits(open_page, app_kb: KnowledgeBase) -> None:
    at = open_page("inject")
    preview_attack(at, "c", "r", note="c contradicts r")
    assert at.table[0].value.to_dict("records") == [
        {"argument": "r", "before": "in", "after": "out"}
    ]
    assert app_kb.revision("demo") == 1  # previewing writes nothing
    commit_button(at).click().run()
    assert "Status changes: r: in → out." in at.success[0].value
    assert ("c", "r") in app_kb.snapshot("demo").attacks
    (tx,) = [t for t in app_kb.transactions() if t.txid == app_kb.revision("demo")]
    assert (tx.source, tx.note) == ("expert", "c contradicts r")


def test_inject_learner_argument_with_premises(open_page, app_kb: KnowledgeBase) -> None:
    at = open_page("inject")
    at.text_input(key="arg_name").set_value("rule2")
    at.text_input(key="arg_premises").set_value("handle, cavity")
    at.text_input(key="arg_conclusion").set_value("mug")
    at.button[0].click().run()
    assert at.table[0].value.to_dict("records") == [
        {"argument": "rule2", "before": "—", "after": "in"}
    ]
    commit_button(at).click().run()
    record = {a.name: a for a in app_kb.arguments("demo")}["rule2"]
    assert (record.premises, record.conclusion, record.source) == (
        ("handle", "cavity"),
        "mug",
        "expert",
    )


def test_retract_argument_preview_shows_the_freed_target(open_page, app_kb) -> None:
    at = open_page("inject")
    at.radio(key="inject_action").set_value("Retract argument").run()
    at.selectbox(key="retract_arg").set_value("a")
    at.button[0].click().run()
    rows = at.table[0].value.to_dict("records")
    assert rows == [
        {"argument": "a", "before": "in", "after": "—"},
        {"argument": "b", "before": "out", "after": "in"},
    ]
    commit_button(at).click().run()
    assert [a.name for a in app_kb.arguments("demo")] == ["b", "c", "r"]


def test_discarding_a_preview_writes_nothing(open_page, app_kb: KnowledgeBase) -> None:
    at = preview_attack(open_page("inject"), "c", "a")
    next(b for b in at.button if b.label == "Discard").click().run()
    assert not at.table and not any(b.label == "Commit" for b in at.button)
    assert app_kb.revision("demo") == 1


def test_retract_relation(open_page, app_kb) -> None:
    at = open_page("inject")
    at.radio(key="inject_action").set_value("Retract attack / support").run()
    at.button[0].click().run()
    commit_button(at).click().run()
    assert app_kb.relations("demo") == []


@pytest.mark.parametrize(
    ("action", "fields", "message"),
    [
        ("Add argument", {"arg_name": "  "}, "argument name must be a non-empty string"),
        ("Add argument", {"arg_name": "a"}, "argument 'a' already exists"),
        ("Add attack / support", {"rel_src": "a", "rel_dst": "b"}, "already exists"),
    ],
    ids=["empty-name", "duplicate-argument", "duplicate-attack"],
)
def test_invalid_changes_are_refused_and_nothing_is_written(
    open_page, app_kb: KnowledgeBase, action: str, fields: dict[str, str], message: str
) -> None:
    """Unknown and cross-framework names need typing into the selectbox, which AppTest
    cannot do: test_changes.py and the browser test cover those."""
    before = (app_kb.revision("demo"), len(app_kb.history()))
    at = open_page("inject")
    at.radio(key="inject_action").set_value(action).run()
    for key, value in fields.items():
        widget = at.text_input(key=key) if key.startswith("arg_") else at.selectbox(key=key)
        widget.set_value(value)
    at.button[0].click().run()
    assert message in at.error[0].value
    assert not any(b.label == "Commit" for b in at.button)
    assert (app_kb.revision("demo"), len(app_kb.history())) == before


def test_stale_write_is_refused(open_page, app_kb: KnowledgeBase) -> None:
    first, second = open_page("inject"), open_page("inject")
    preview_attack(first, "c", "r")
    preview_attack(second, "r", "c")
    commit_button(second).click().run()
    assert second.success
    commit_button(first).click().run()
    assert "changed since revision 1" in first.error[0].value
    assert ("c", "r") not in app_kb.snapshot("demo").attacks
    assert ("r", "c") in app_kb.snapshot("demo").attacks


# -- History -----------------------------------------------------------------------------


def test_history_lists_changes_and_undoes_one(open_page, app_kb: KnowledgeBase) -> None:
    txid = app_kb.add_attack("demo", "c", "a", actor="alice", note="c beats a")
    at = open_page("history")
    rows = at.dataframe[0].value.to_dict("records")
    assert rows[0] | {"time": None} == {
        "tx": txid,
        "time": None,
        "actor": "alice",
        "source": "expert",
        "change": "add_attack",
        "what": "c → a",
        "note": "c beats a",
        "undone by": "",
    }
    assert at.selectbox(key="undo_txid").value == txid
    at.text_input(key="undo_note").set_value("mistake")
    at.button[0].click().run()
    assert f"Transaction {txid} undone" in at.success[0].value
    assert ("c", "a") not in app_kb.snapshot("demo").attacks
    assert app_kb.transactions()[-1].undoes == txid
    undo = app_kb.transactions()[-1].txid
    rows = {r["tx"]: r["undone by"] for r in at.dataframe[0].value.to_dict("records")}
    assert rows[txid] == str(undo) and rows[undo] == ""  # the undo itself stands
    # undoing it again is refused, by name; nothing changes
    at.selectbox(key="undo_txid").set_value(txid)
    at.button[0].click().run()
    assert f"transaction {txid} is undone already, by {undo}" in at.error[0].value
    assert app_kb.transactions()[-1].txid == undo


# -- Export / import ---------------------------------------------------------------------


def test_export_offers_every_writable_format(open_page) -> None:
    at = open_page("export")
    labels = [b.label for b in at.get("download_button")]
    assert labels == [f.name for f in formats.FORMATS.values() if f.can_write]


def test_import_creates_a_framework_and_selects_it(open_page, app_kb: KnowledgeBase) -> None:
    at = open_page("export")
    at.file_uploader(key="import_file").set_value(
        ("fig.apx", b"arg(x).\narg(y).\natt(x,y).\n", "text/plain")
    )
    at.run()
    next(b for b in at.button if b.label == "Import").click().run()
    assert "Imported 2 arguments and 1 relations into 'fig'" in at.success[0].value
    assert at.selectbox(key="framework").value == "fig"
    assert app_kb.snapshot("fig").attacks == {("x", "y")}


def test_malformed_import_shows_the_line_and_writes_nothing(open_page, app_kb) -> None:
    before = len(app_kb.history())
    at = open_page("export")
    at.file_uploader(key="import_file").set_value(("bad.tgf", b"a\nb\n#\na c\n", "text/plain"))
    at.run()
    next(b for b in at.button if b.label == "Import").click().run()
    assert "bad.tgf:4:" in at.error[0].value
    assert len(app_kb.history()) == before


# -- Regress -----------------------------------------------------------------------------


def test_regress_runs_a_picked_suite(open_page, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SEEWHY_SUITES", str(SUITES))
    at = open_page("regress")
    at.selectbox(key="regress_engine").set_value("native")
    next(b for b in at.button if b.label == "Run").click().run()
    assert metrics(at)["failed"] == "0"
    results = at.dataframe[0].value["result"].tolist()
    assert results and set(results) == {"PASS"}


def test_regress_upload_reports_failures_and_malformed_suites(open_page) -> None:
    at = open_page("regress")
    at.radio(key="regress_origin").set_value("Upload").run()
    suite = b'[[framework]]\nname = "t"\narguments = ["a", "b"]\nattacks = [["a", "b"]]\n'
    facts = b'expect = ["grounded == [a]", "b accepted credulously under PR"]\n'
    at.file_uploader(key="regress_upload").set_value(
        ("s.toml", suite + facts, "application/toml")
    ).run()
    next(b for b in at.button if b.label == "Run").click().run()
    assert metrics(at)["failed"] == "1"
    at.file_uploader(key="regress_upload").set_value(
        ("bad.toml", b"[[framework]\n", "application/toml")
    ).run()
    next(b for b in at.button if b.label == "Run").click().run()
    assert at.error[0].value.startswith("Suite refused: bad.toml:1")  # the upload, no temp dir
    at.file_uploader(key="regress_upload").set_value(
        ("binary.toml", b"\xff\xfe\x00garbage", "application/toml")
    ).run()
    next(b for b in at.button if b.label == "Run").click().run()
    assert not at.exception
    assert at.error[0].value.startswith("Suite refused: binary.toml:1: not UTF-8 text")


# -- Facts -------------------------------------------------------------------------------


def test_facts_filters_and_retracts_one_under_the_experts_name(
    open_page, app_kb: KnowledgeBase, tmp_path: Path
) -> None:
    from perception.agent import PerceptionAgent
    from perception.bow import build_dictionary
    from perception.features import view_spin_images
    from perception.synthetic import generate_dataset

    (bowl,) = generate_dataset(["bowl"], per_category=1, views=1, seed=0)
    spins = view_spin_images(bowl.points)
    PerceptionAgent.teach_saved(
        tmp_path / "model", "bowl", [(bowl.points, None)], app_kb,
        lambda: build_dictionary([spins], 30, 0),
    )  # fmt: skip
    app_kb.add_fact("vase", "like_category", "bowl", confidence=0.54)
    app_kb.add_fact("bottle", "like_category", "bottle", confidence=0.65)
    at = open_page("facts", {ACTOR_KEY: "dr-vase"})
    assert "4 of 4 live facts shown" in texts(at.caption)
    at.text_input(key="facts_filter").set_value("LIKE_cat").run()
    assert "2 of 4 live facts shown" in texts(at.caption)
    rows = at.dataframe[0].value.to_dict("records")
    assert [(r["subject"], r["object"], r["confidence"]) for r in rows] == [
        ("vase", "bowl", 0.54),
        ("bottle", "bottle", 0.65),
    ]
    wrong = rows[0]["id"]
    at.selectbox(key="facts_retract").set_value(wrong)
    at.text_input(key="facts_note").set_value("it is a vase")
    next(b for b in at.button if b.label == "Retract").click().run()
    assert f"Retracted fact {wrong}" in at.success[0].value
    assert "1 of 3 live facts shown" in texts(at.caption)
    assert [f["subject"] for f in app_kb.facts()] == ["category:bowl"] * 2 + ["bottle"]
    last = app_kb.transactions()[-1]
    assert (last.actor, last.source, last.note) == ("dr-vase", "expert", "it is a vase")
    app_kb.undo(last.txid)
    assert {f["subject"] for f in app_kb.facts()} == {"vase", "bottle", "category:bowl"}
    at.text_input(key="facts_filter").set_value("no such thing").run()
    assert "0 of 4 live facts shown" in texts(at.caption) and not at.dataframe
    at.text_input(key="facts_filter").set_value(str(tmp_path / "model")).run()  # by its model
    rows = at.dataframe[0].value.to_dict("records")
    assert [(r["predicate"], r["model"]) for r in rows] == [
        ("local_hdp_model", str((tmp_path / "model").resolve())),
        ("taught_views", str((tmp_path / "model").resolve())),
    ]
    # a saved model's own fact: the model would keep the category, so it is refused
    at.text_input(key="facts_filter").set_value("taught_views").run()
    (model_fact,) = app_kb.facts(subject="category:bowl")[1:]
    at.selectbox(key="facts_retract").set_value(model_fact["id"])
    next(b for b in at.button if b.label == "Retract").click().run()
    assert "describes a saved model" in texts(at.error) and not at.success
    assert len(app_kb.facts()) == 4


def test_no_page_draws_a_stray_string() -> None:
    """Streamlit's "magic" draws every bare string statement of a page script
    (an attribute docstring, say) except the module docstring; no page has one."""
    import ast

    views = Path(__file__).resolve().parents[2] / "ui" / "app" / "views"
    stray = [
        f"{path.name}:{node.lineno}"
        for path in sorted(views.glob("*.py"))
        for node in ast.parse(path.read_text(encoding="utf-8")).body[1:]
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant)
    ]
    assert len(list(views.glob("*.py"))) >= 7
    assert stray == []


def test_names_are_shown_as_they_are_not_as_markdown(open_page, app_kb: KnowledgeBase) -> None:
    """An argument named like markdown (``*b*``, a colour directive, LaTeX) is shown
    with its characters escaped, so Streamlit draws the name itself."""
    for name in ("*b*", ":red[r]", "$x$"):
        with app_kb.transaction(actor="seed", source="expert") as tx:
            tx.add_argument("demo", name)
        at = open_page("why", {"selected_argument": name})
        headline = (list(at.success) + list(at.error))[0].value
        escaped = {"*b*": r"\*b\*", ":red[r]": r"\:red\[r\]", "$x$": r"\$x\$"}[name]
        assert headline.startswith(f"**{escaped}** is "), headline


def test_a_kb_that_cannot_be_opened_is_said_so_on_every_page(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    junk = tmp_path / "junk.db"
    junk.write_text("not a database\n")
    monkeypatch.setenv("SEEWHY_KB", f"sqlite:///{junk}")
    app = Path(__file__).resolve().parents[2] / "ui" / "app" / "main.py"
    at = AppTest.from_file(str(app), default_timeout=60).run()
    assert not at.exception, at.exception
    shown = at.error[0].value
    assert "Cannot open the KB" in shown and "not an SQLite database" in shown
    assert junk.read_text() == "not a database\n"
