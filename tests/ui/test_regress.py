"""``seewhy regress``: suites pass, fail (exit 1) or are refused as malformed (exit 2)."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import pytest
from typer.testing import CliRunner

from kb.formats import parse
from reasoning import AF, BAF, extensions
from ui.cli import app
from ui.regress import load_suite, parse_sets

runner = CliRunner()
EXAMPLE = Path(__file__).resolve().parents[1] / "regress" / "example.toml"

FIG21 = """
[[framework]]
name = "fig2.1"
arguments = ["A", "B", "C", "D", "E"]
attacks = [["A", "B"], ["B", "A"], ["C", "D"], ["C", "E"]]
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "suite.toml"
    path.write_text(textwrap.dedent(text))
    return path


def regress(*args: str):
    return runner.invoke(app, ["regress", *map(str, args)])


def test_example_suite_passes_with_both_engines(tmp_path):
    out = tmp_path / "results.json"
    result = regress(EXAMPLE, "--json", out)
    assert result.exit_code == 0, result.output
    report = json.loads(out.read_text())
    _, entries = load_suite(EXAMPLE)
    assert report["engine"] == "both"
    assert report["failed"] == 0
    assert report["passed"] == sum(len(e.facts) for e in entries) == len(report["outcomes"])
    assert {o["framework"] for o in report["outcomes"]} == {e.name for e in entries}


def test_example_suite_agrees_with_the_api():
    """The pinned facts of the example really are what the API computes."""
    fig21 = AF(["A", "B", "C", "D", "E"], [("A", "B"), ("B", "A"), ("C", "D"), ("C", "E")])
    assert set(extensions(fig21, "PR")) == {frozenset("AC"), frozenset("BC")}
    assert extensions(fig21, "GR") == [frozenset("C")]
    baf = BAF(["a", "b", "c"], [("c", "a")], [("a", "b")])
    assert extensions(baf, "DPR") == [frozenset("c")]
    assert extensions(baf, "CPR") == [frozenset("bc")]


def test_failures_exit_1_and_show_what_was_observed(tmp_path):
    suite = write(
        tmp_path,
        FIG21
        + """expect = [
            "grounded == [A]",
            "D accepted credulously under PR",
            "count under PR == 2",
            "Z accepted credulously under GR",
        ]
        """,
    )
    out = tmp_path / "r.json"
    result = regress(suite, "--json", out, "--engine", "asp")
    assert result.exit_code == 1
    outcomes = json.loads(out.read_text())["outcomes"]
    assert [o["passed"] for o in outcomes] == [False, False, True, False]
    assert outcomes[0]["observed"] == "{C}"
    assert "no argument 'Z'" in outcomes[3]["observed"]
    assert "FAIL" in result.stdout and "PASS" in result.stdout


def test_kb_framework_at_a_revision(tmp_path, kb, kb_url):
    kb.import_document(parse("arg(a). arg(b). att(a,b).", "apx"), "scene")
    first = kb.revision("scene")
    kb.add_attack("scene", "b", "a")
    suite = write(
        tmp_path,
        f"""
        [[framework]]
        name = "then"
        kb = "{kb_url}"
        framework = "scene"
        revision = {first}
        expect = ["grounded == [a]", "b rejected under PR"]

        [[framework]]
        name = "scene"
        kb = "{kb_url}"
        expect = ["grounded == []", "count under PR == 2", "b accepted credulously under ST"]
        """,
    )
    result = regress(suite)
    assert result.exit_code == 0, result.output


@pytest.mark.parametrize(
    ("body", "message", "line"),
    [
        ('[[framework]\nname = "x"\n', "", 1),
        (FIG21 + 'expect = ["A is great"]\n', "not a fact", 6),
        (FIG21 + 'expect = ["A accepted credulously under XX"]\n', "unknown semantics 'XX'", 6),
        (FIG21 + 'expect = ["extensions under PR == [[A, [B]]"]\n', "mixes names and sets", 6),
        (FIG21 + 'file = "x.apx"\n', "exactly one of", 3),
        (FIG21 + 'colour = "red"\n', "unknown key 'colour'", 6),
        (FIG21 + 'expect = "grounded == [C]"\n', "expect must be a list of strings", 6),
        (
            FIG21 + 'expect = ["extensions under PR == [[A, C], [B, C], [C, A]]"]\n',
            "extension [A, C] is listed twice",
            6,
        ),
        (
            '[[framework]]\nname = "t"\narguments = ["a","b"]\nattacks = [["a","b","c"]]\n'
            'expect = ["grounded == [a]"]\n',
            "t: attacks must be a list of [from, to] pairs",
            4,
        ),
        ('[[framework]]\nname = "t"\narguments = ["a", 1]\n', "arguments must be a list", 3),
        (
            FIG21 + '\n[[framework]]\nname = "g"\nkb = "sqlite://"\n\nrevision = "7"\n',
            "g: revision must be an integer",
            11,
        ),
        ('engine = "fast"\n' + FIG21, "engine must be one of", 1),
        (FIG21 + FIG21, "two frameworks are named 'fig2.1'", 3),
        ('[[framework]]\nname = "f"\nfile = "missing.apx"\n', "missing.apx", 2),
        ('[[framework]]\nname = "f"\nfile = "bad.af"\n', "bad.af:2:", 2),
        ('[[framework]]\narguments = ["a"]\n', "needs a name", None),
        (
            '[[framework]]\nname = "f"\narguments = ["a"]\nattacks = [\n  ["a", "b"],\n]\n',
            "unknown argument",
            2,
        ),
        ("title = 'no frameworks'\n", "unknown top-level key 'title'", 1),
    ],
)
def test_malformed_suites_exit_2_with_file_and_line(tmp_path, body, message, line):
    (tmp_path / "bad.af").write_text("p af 2\n1 x\n")
    suite = tmp_path / "suite.toml"
    suite.write_text(body)
    result = regress(suite)
    assert result.exit_code == 2, result.output
    assert message in result.stderr
    where = f"{suite}:{line}:" if line else str(suite)
    assert where in result.stderr


def test_missing_suite_exits_2(tmp_path):
    result = regress(tmp_path / "none.toml")
    assert result.exit_code == 2 and "none.toml" in result.stderr


def test_a_json_file_in_a_missing_directory_is_refused_before_the_suite_runs(tmp_path):
    result = regress(EXAMPLE, "--json", tmp_path / "no" / "r.json")
    text = " ".join(result.output.replace("│", " ").split())
    assert result.exit_code == 2 and "no directory" in text and "Traceback" not in text


def test_set_syntax():
    assert parse_sets("[]") == frozenset()
    assert parse_sets("[[]]") == [frozenset()]
    assert parse_sets("[[a, b], [c]]") == [frozenset("ab"), frozenset("c")]
    assert parse_sets("['left leg', b]") == frozenset({"left leg", "b"})
    for bad in ("[a, [b]]", "[a", "a]", "[a]]", "[a,,b]"):
        with pytest.raises(ValueError):
            parse_sets(bad)


def test_semantics_of_a_fact_are_case_insensitive(tmp_path):
    suite = write(
        tmp_path,
        FIG21
        + """expect = [
            "C accepted skeptically under pr",
            "A accepted credulously under Pr",
            "count under st == 2",
        ]
        """,
    )
    result = regress(suite)
    assert result.exit_code == 0, result.output


def test_a_json_file_that_cannot_be_written_exits_2_in_one_line(tmp_path):
    suite = write(tmp_path, FIG21 + 'expect = ["grounded == [C]"]\n')
    for path in (tmp_path / ("x" * 300 + ".json"), Path("/proc/r.json")):
        result = regress(suite, "--json", path)
        assert result.exit_code == 2, result.output
        text = " ".join(result.stderr.replace("│", " ").split())
        # a name too long is refused with the options, /proc once there is a report to write
        assert "File name too long" in text or f"error: cannot write {path}:" in text, text
        assert "Traceback" not in result.output
