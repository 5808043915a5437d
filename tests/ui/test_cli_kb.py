"""``seewhy kb …`` and ``seewhy demo`` against a real SQLite KB."""

from __future__ import annotations

import importlib.metadata
import json
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from kb import formats
from kb.store import KnowledgeBase
from reasoning.framework import AF
from ui.cli import app
from ui.cli_kb import _brief

runner = CliRunner()
FIG21 = "arg(a). arg(b). arg(c). arg(d). arg(e).\natt(a,b). att(b,a). att(c,d). att(c,e).\n"


def kb_cmd(url: str, *args: str):
    return runner.invoke(app, ["kb", *args, "--kb", url])


def test_edit_list_history_undo_round_trip(kb_url, tmp_path):
    src = tmp_path / "fig21.apx"
    src.write_text(FIG21)
    assert kb_cmd(kb_url, "import", str(src), "-F", "f").exit_code == 0
    assert kb_cmd(kb_url, "add", "argument", "x", "-F", "f", "--actor", "alice").exit_code == 0
    added = kb_cmd(kb_url, "add", "attack", "x", "c", "-F", "f", "--note", "doubt")
    assert added.exit_code == 0, added.output
    listing = json.loads(kb_cmd(kb_url, "list", "-F", "f", "--json").stdout)
    assert {r["src"] for r in listing["relations"] if r["dst"] == "c"} == {"x"}
    history = json.loads(kb_cmd(kb_url, "history", "-F", "f", "--json").stdout)
    assert [h["op"] for h in history][-2:] == ["add_argument", "add_attack"]
    assert history[-2]["actor"] == "alice"
    assert kb_cmd(kb_url, "undo", str(history[-1]["txid"])).exit_code == 0
    assert ("x", "c") not in KnowledgeBase(kb_url).snapshot("f").attacks
    assert kb_cmd(kb_url, "retract", "argument", "x", "-F", "f").exit_code == 0
    out = tmp_path / "f.graphml"
    assert kb_cmd(kb_url, "export", "-F", "f", "--format", "graphml", "-o", str(out)).exit_code == 0
    assert formats.read_framework(out) == formats.read_framework(src)


@pytest.mark.parametrize(
    ("name", "text", "where"),
    [
        ("bad.af", "p af 2\n1 2\n1 3\n", "bad.af:3:"),
        ("bad.apx", "arg(a).\natt(a,b).\n", "bad.apx:2:"),
        ("bad.json", '{"format": "seewhy", "version": 1, "arguments": [', "bad.json:1:"),
    ],
)
def test_malformed_import_exits_2_with_file_line_and_writes_nothing(
    kb_url, tmp_path, name, text, where
):
    kb_cmd(kb_url, "init")
    path = tmp_path / name
    path.write_text(text)
    before = KnowledgeBase(kb_url).transactions()
    result = kb_cmd(kb_url, "import", str(path), "-F", "f")
    assert result.exit_code == 2
    assert where in result.stderr.replace("\n", "")
    assert KnowledgeBase(kb_url).transactions() == before


@pytest.mark.parametrize(
    "args",
    [
        ("add", "attack", "a", "nope", "-F", "f"),
        ("add", "argument", "a", "-F", "f"),
        ("retract", "support", "a", "b", "-F", "f"),
        ("undo", "999"),
        ("export", "-F", "missing"),
        ("add", "argument", "z", "-F", "f", "--expected-revision", "1"),
    ],
)
def test_refused_edits_exit_2_and_change_nothing(kb_url, tmp_path, args):
    src = tmp_path / "fig21.apx"
    src.write_text(FIG21)
    kb_cmd(kb_url, "import", str(src), "-F", "f")
    kb_cmd(kb_url, "add", "argument", "y", "-F", "f")  # moves past revision 1
    before = KnowledgeBase(kb_url).export_document("f")
    result = kb_cmd(kb_url, *args)
    assert result.exit_code == 2
    assert "error:" in result.stderr
    assert KnowledgeBase(kb_url).export_document("f") == before


def test_demo_runs_twice_on_the_same_kb(kb_url, tmp_path):
    """Every step of the main job (``--quick``: fewer training objects), twice."""
    outputs = []
    for _ in range(2):
        args = ["demo", "--kb", kb_url, "--out", str(tmp_path / "out"), "--quick"]
        result = runner.invoke(app, args)
        assert result.exit_code == 0, result.output
        outputs.append(result.output)
    store = KnowledgeBase(kb_url)
    names = ["thesis-fig2.1", "thesis-fig2.3", "demo:recovery-aabl", "see:aabl"]
    assert sorted(f["name"] for f in store.frameworks()) == sorted(names)
    exported = formats.read_framework(tmp_path / "out" / "thesis-fig2.3.json")
    assert exported == store.snapshot("thesis-fig2.3")
    text = " ".join(outputs[-1].split())  # rich wraps long lines
    assert "AABL predicts" in text  # the failure-recovery learner explains a prediction
    assert "demo-mug (a held-out mug) → mug" in text
    assert "demo-mug-occluded (a held-out mug) →" in text
    # §6.4 open-ended: labelled lamp files, taught as see-teach does, and a lamp recognised
    assert "demo-lamp (a held-out lamp) → lamp" in text and "lamp (" in text
    listing = json.loads((tmp_path / "out" / "labelled" / "parts.json").read_text())
    assert (
        sorted(listing) == ["lamp"]
        and len(list((tmp_path / "out" / "labelled" / "lamp").iterdir())) == 2
    )
    assert "expert argument 'some mugs have no handle' by dr-mug" in text
    assert "retracted: → cup (as before: True)" in text
    assert not [a for a in store.arguments("see:aabl") if a.source == "expert"]
    assert (tmp_path / "out" / "see-aabl.dot").exists()
    assert f"seewhy ui --kb {store.url}" in text
    assert store.facts("demo-mug")
    # 3b: Local-HDP on the seven real scans; two runs leave one model fact of each kind
    assert "asked a new view of each:" in text and "the closest call:" in text
    assert "keypoints, " in text and "have visual words likelier under" in text
    assert (tmp_path / "out" / "real-closest.png").read_bytes()[:4] == b"\x89PNG"
    answers = [f for f in store.facts() if f["subject"].startswith("demo-real-")]
    assert len(answers) == 2 * 7 * 3  # per answer: its bounds, its evidence, its category
    assert {f["predicate"] for f in answers} == {
        "like_category",
        "local_hdp_bounds",
        "local_hdp_evidence",
    }
    model = [
        (f["subject"], f["predicate"])
        for f in store.facts()
        if f["subject"].startswith("category:")
    ]
    assert len(model) == len(set(model)) == 2 * 7
    assert (tmp_path / "out" / "perceive-model" / "descriptor.json").exists()


def test_a_kb_that_cannot_be_opened_is_one_line_and_exit_2(tmp_path):
    res = kb_cmd(f"sqlite:///{tmp_path / 'no' / 'such' / 'kb.db'}", "add", "argument", "a")
    assert res.exit_code == 2
    assert "error: cannot open the KB sqlite:///" in res.output and "Traceback" not in res.output


@pytest.mark.parametrize(
    "command",
    [
        ["kb", "list"],
        ["kb", "facts"],
        ["kb", "history"],
        ["kb", "export", "-F", "default"],
        ["kb", "undo", "1"],
        ["kb", "retract", "argument", "a"],
        ["kb", "add", "attack", "a", "b"],
        ["why", "a"],
        ["why", "o", "--object"],
        ["learner", "why", "-F", "abl", "--instance", "x=1"],
    ],
)
def test_a_mistyped_kb_is_refused_by_what_reads_it_and_not_made(tmp_path, command):
    url = f"sqlite:///{tmp_path / 'typo.db'}"
    res = runner.invoke(app, [*command, "--kb", url])
    assert res.exit_code == 2, res.output
    assert f"no knowledge base at {url} (`seewhy kb init --kb URL` makes one)" in res.output
    assert list(tmp_path.iterdir()) == []
    assert kb_cmd(url, "init").exit_code == 0  # what makes one
    assert kb_cmd(url, "list").exit_code == 0


def test_a_long_fact_object_is_cut_in_the_table_and_whole_in_json(kb_url):
    ranking = json.dumps({f"category{i}": -3.0 - i / 7 for i in range(6)})
    KnowledgeBase(kb_url).add_fact("vase", "local_hdp_bounds", ranking)
    res = kb_cmd(kb_url, "facts")
    table = " ".join(res.stdout.split())
    assert res.exit_code == 0 and ranking not in table and "…" in table
    assert "objects cut at 32 characters; --json gives them whole" in table
    (fact,) = json.loads(kb_cmd(kb_url, "facts", "--json").stdout)
    assert fact["object"] == ranking


def test_facts_are_listed_retracted_and_restored(kb_url):
    store = KnowledgeBase(kb_url)
    store.add_fact("vase", "like_category", "bowl", confidence=0.54)
    store.add_fact("bottle", "like_category", "bottle", confidence=0.65)
    (fact,) = store.facts("vase")
    table = " ".join(kb_cmd(kb_url, "facts").stdout.split())
    assert "vase like_category bowl 0.540 perception" in table and "bottle" in table
    only = json.loads(kb_cmd(kb_url, "facts", "--subject", "vase", "--json").stdout)
    assert [(f["id"], f["object"]) for f in only] == [(fact["id"], "bowl")]
    none = kb_cmd(kb_url, "facts", "--subject", "jug")
    assert none.exit_code == 0 and none.stdout.strip() == "no live fact about jug"
    res = kb_cmd(
        kb_url, "retract", "fact", str(fact["id"]), "--actor", "dr-vase", "--note", "a vase"
    )
    assert res.exit_code == 0 and f"retracted fact {fact['id']}" in res.stdout, res.output
    assert store.facts("vase") == []
    last = store.transactions()[-1]
    assert (last.actor, last.note, last.source) == ("dr-vase", "a vase", "expert")
    again = kb_cmd(kb_url, "retract", "fact", str(fact["id"]))
    assert again.exit_code == 2 and f"no live fact with id {fact['id']}" in again.output
    assert kb_cmd(kb_url, "undo", str(last.txid)).exit_code == 0
    assert [f["object"] for f in store.facts("vase")] == ["bowl"]
    (added,) = [e for e in store.history() if e.op == "add_fact" and e.after["subject"] == "vase"]
    assert _brief(added.after) == "subject=vase, predicate=like_category, object=bowl"


def test_startup_bench_times_every_command_against_the_bare_interpreter(tmp_path):
    bench = Path(__file__).resolve().parents[2] / "bench" / "startup.py"
    out = tmp_path / "s.json"
    subprocess.run([sys.executable, str(bench), "--rounds", "1", "--json", str(out)],
                   check=True, capture_output=True)  # fmt: skip
    doc = json.loads(out.read_text())
    assert doc["python -c pass"]["ratio"] == 1.0
    assert {"seewhy --help", "seewhy kb list", "seewhy perceive --help"} <= set(doc)
    commands = [r for name, r in doc.items() if name.startswith("seewhy")]
    assert all(r["seconds"] > 0 and r["ratio"] > 1 for r in commands)


def test_every_top_level_command_is_built_from_the_module_that_registers_it():
    import typer

    from ui.cli import COMMANDS, build, listing

    assert list(typer.main.get_command(app).commands) == list(COMMANDS)
    for name, command in COMMANDS.items():
        assert name in typer.main.get_command(build([command.module])).commands
    # --help lists the commands from their summaries, exactly as the full app does
    assert runner.invoke(listing(), ["--help"]).output == runner.invoke(app, ["--help"]).output
    assert runner.invoke(listing(), ["nosuch"]).output == runner.invoke(app, ["nosuch"]).output
    version = runner.invoke(listing(), ["--version"])
    installed = importlib.metadata.version("seewhy")  # pyproject.toml's
    assert version.exit_code == 0 and version.output == f"seewhy {installed}\n"
    assert runner.invoke(app, ["--version"]).output == version.output


def _modules_after(argv: list[str]) -> list[str]:
    """The modules a ``seewhy`` run with ``argv`` has imported when it is done."""
    probe = (
        "import sys\n"
        "import ui.cli\n"
        f"sys.argv = ['seewhy', *{argv!r}]\n"
        "try:\n"
        "    ui.cli.main()\n"
        "finally:\n"
        "    print(' '.join(sorted(sys.modules)), file=sys.stderr)\n"
    )
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    return done.stderr.split()


def test_help_imports_no_command():
    loaded = _modules_after(["--help"])
    assert "typer" in loaded and not [m for m in loaded if m.startswith(("ui.cli_", "kb"))]


def test_a_kb_command_imports_neither_the_perception_stack_nor_the_learners(kb_url):
    KnowledgeBase(kb_url).close()
    loaded = _modules_after(["kb", "list", "--kb", kb_url])
    assert "kb.store" in loaded and "ui.cli_kb" in loaded  # it did list the KB
    assert "reasoning.framework" in loaded  # the KB's values, without the engines:
    heavy = {"numba", "open3d", "perception.features", "learners.aabl", "ui.cli_perceive"}
    heavy |= {"reasoning.api", "clingo", "scipy.sparse"}
    assert heavy.isdisjoint(loaded), heavy & set(loaded)


def _one_line_error(result) -> str:
    """The error a refused command printed, checked to be one line with exit code 2."""
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output and len(result.stderr.strip().splitlines()) == 1
    return result.stderr.strip()


@pytest.mark.parametrize("command", ["list", "init"])
def test_a_file_that_is_not_an_sqlite_database_is_one_line(tmp_path, command):
    path = tmp_path / "notadb.db"
    path.write_text("hello\n")
    message = _one_line_error(kb_cmd(f"sqlite:///{path}", command))
    assert message == f"error: sqlite:///{path}: not an SQLite database (file is not a database)"


def test_undo_of_a_change_already_taken_away_is_refused_and_a_later_undo_works(kb_url):
    for args in (("argument", "p"), ("argument", "q"), ("attack", "p", "q")):
        kb_cmd(kb_url, "add", *args, "-F", "h")
    assert kb_cmd(kb_url, "retract", "argument", "p", "-F", "h").exit_code == 0  # tx 4
    before = KnowledgeBase(kb_url).transactions()
    message = _one_line_error(kb_cmd(kb_url, "undo", "3"))
    assert "nothing of transaction 3 is left to undo" in message and "transaction 4" in message
    assert KnowledgeBase(kb_url).transactions() == before
    assert kb_cmd(kb_url, "undo", "4").exit_code == 0
    assert kb_cmd(kb_url, "undo", "3").exit_code == 0
    assert KnowledgeBase(kb_url).snapshot("h") == AF("qp", [])


@pytest.mark.parametrize("weight", ["inf", "-inf", "nan"])
def test_non_finite_weights_are_refused(kb_url, weight):
    kb_cmd(kb_url, "add", "argument", "a", "-F", "w")
    before = KnowledgeBase(kb_url).transactions()
    for args in (("argument", "b"), ("attack", "a", "a"), ("support", "a", "a")):
        result = kb_cmd(kb_url, "add", *args, "-F", "w", "--weight", weight)
        assert "weight must be finite" in _one_line_error(result)
    assert KnowledgeBase(kb_url).transactions() == before


def test_a_refused_first_argument_makes_no_kb(tmp_path):
    """kb add argument makes the KB, but not for an argument it refuses anyway."""
    url = f"sqlite:///{tmp_path / 'new.db'}"
    for args in (("a", "--weight", "nan"), ("x", "-F", ""), ("y", "-F", "a,b"), (" ",)):
        result = kb_cmd(url, "add", "argument", *args)
        assert result.exit_code == 2 and "error:" in _one_line_error(result)
        assert not (tmp_path / "new.db").exists()


def test_history_shows_each_change_source_and_note(kb_url, tmp_path):
    src = tmp_path / "fig21.apx"
    src.write_text(FIG21)
    assert kb_cmd(kb_url, "import", str(src), "-F", "f", "--note", "thesis").exit_code == 0
    kb_cmd(kb_url, "add", "argument", "x", "-F", "f", "--note", "a doubt")
    history = json.loads(kb_cmd(kb_url, "history", "-F", "f", "--json").stdout)
    assert [(h["op"], h["source"], h["note"]) for h in history][-2:] == [
        ("import", "import", f"import {src}: thesis"),
        ("add_argument", "expert", "a doubt"),
    ]
    table = runner.invoke(app, ["kb", "history", "--kb", kb_url], env={"COLUMNS": "250"})
    assert "source" in table.stdout and "note" in table.stdout
    assert "a doubt" in table.stdout and "expert" in table.stdout


def test_export_takes_the_format_from_the_output_suffix(kb_url, tmp_path):
    src = tmp_path / "fig21.apx"
    src.write_text(FIG21)
    kb_cmd(kb_url, "import", str(src), "-F", "f")
    for name in ("out.graphml", "out.tgf", "out.aif.json"):
        assert kb_cmd(kb_url, "export", "-F", "f", "-o", str(tmp_path / name)).exit_code == 0
        assert formats.read_framework(tmp_path / name) == formats.read_framework(src)
    assert (tmp_path / "out.graphml").read_text().startswith("<?xml")
    unknown = tmp_path / "out.txt"
    message = _one_line_error(kb_cmd(kb_url, "export", "-F", "f", "-o", str(unknown)))
    assert "cannot tell the format" in message and "graphml, dot" in message
    assert not unknown.exists()
    assert kb_cmd(kb_url, "export", "-F", "f", "-o", str(unknown), "-f", "apx").exit_code == 0
    assert formats.read_framework(unknown, "apx") == formats.read_framework(src)
    assert json.loads(kb_cmd(kb_url, "export", "-F", "f").stdout)["format"] == "seewhy"


def test_import_errors_name_the_file_and_create_no_kb(tmp_path):
    url = f"sqlite:///{tmp_path / 'typo.db'}"
    folder = tmp_path / "adir.apx"
    folder.mkdir()
    bad = tmp_path / "bad.apx"
    bad.write_text("arg(a).\natt(a,b).\n")
    guess = tmp_path / "x.foo"
    guess.write_text("a\n")
    expected = {
        tmp_path / "x.apx": f"{tmp_path / 'x.apx'}: no such file",
        folder: f"{folder}: is a directory",
        bad: f"{bad}:2: attack names unknown argument 'b'",
        guess: "choose one of i23, apx, tgf, json, aif, graphml",
    }
    for path, fragment in expected.items():
        message = _one_line_error(kb_cmd(url, "import", str(path)))
        assert fragment in message and "Errno" not in message
        assert message.endswith(fragment) or path == bad
    assert not (tmp_path / "typo.db").exists()


def test_import_into_an_empty_framework_name_is_refused(kb_url, tmp_path):
    src = tmp_path / "fig21.apx"
    src.write_text(FIG21)
    message = _one_line_error(kb_cmd(kb_url, "import", str(src), "-F", ""))
    assert message == "error: framework name must be a non-empty string"
    assert not Path(kb_url.removeprefix("sqlite:///")).exists()


def test_export_at_a_revision_before_the_framework_existed_is_refused(kb_url):
    kb_cmd(kb_url, "add", "argument", "a", "-F", "f")
    kb_cmd(kb_url, "add", "argument", "x", "-F", "g")  # revision 2
    message = _one_line_error(kb_cmd(kb_url, "export", "-F", "g", "--revision", "1"))
    assert (
        message == "error: framework 'g' did not exist at revision 1 (it was created at revision 2)"
    )
    assert "arg(x)." in kb_cmd(kb_url, "export", "-F", "g", "--revision", "2", "-f", "apx").stdout


def test_an_expected_revision_ahead_of_the_framework_says_so(kb_url):
    kb_cmd(kb_url, "add", "argument", "a", "-F", "f")
    args = ("add", "argument", "b", "-F", "f", "--expected-revision")
    message = _one_line_error(kb_cmd(kb_url, *args, "99"))
    assert message == "error: revision 99 is ahead of framework 'f' (at revision 1)"
    assert "0 or more" in _one_line_error(kb_cmd(kb_url, *args, "-1"))
