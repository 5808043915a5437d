"""``seewhy why``: the explanation of the API, rendered for people or as JSON."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from kb.formats import parse, read_framework
from reasoning.explanation import explain, verify
from ui.cli import app

runner = CliRunner()

FIG21 = """% thesis Fig. 2.1
arg(a). arg(b). arg(c). arg(d). arg(e).
att(a,b). att(b,a). att(c,d). att(c,e).
"""


@pytest.fixture
def fig21(tmp_path):
    path = tmp_path / "fig21.apx"
    path.write_text(FIG21)
    return path


@pytest.mark.parametrize(
    ("arg", "sem", "mode"),
    [
        ("c", "GR", "credulous"),
        ("d", "GR", "credulous"),
        ("a", "PR", "credulous"),
        ("a", "PR", "skeptical"),
        ("e", "ST", "credulous"),
        ("c", "CO", "skeptical"),
    ],
)
def test_json_is_the_api_explanation_and_verifies(fig21, arg, sem, mode):
    result = runner.invoke(
        app, ["why", arg, "--semantics", sem, "--mode", mode, "-f", str(fig21), "--json"]
    )
    assert result.exit_code == 0, result.output
    fw = read_framework(fig21)
    expected = explain(fw, arg, sem, mode)
    verify(fw, expected)
    assert json.loads(result.stdout) == json.loads(expected.to_json())


def test_text_shows_the_certificate(fig21):
    result = runner.invoke(app, ["why", "c", "-f", str(fig21)])
    assert result.exit_code == 0
    text = explain(read_framework(fig21), "c").to_text()
    for line in text.splitlines():
        assert line.strip() in result.stdout


def test_explains_a_kb_framework_at_a_revision(kb, kb_url):
    kb.import_document(parse(FIG21, "apx"), "fig")
    before = kb.revision("fig")
    kb.add_attack("fig", "e", "c")
    args = ["why", "c", "--framework", "fig", "--kb", kb_url, "--json"]
    now = json.loads(runner.invoke(app, args).stdout)
    then = json.loads(runner.invoke(app, [*args, "--revision", str(before)]).stdout)
    assert then["accepted"] is True
    assert now["accepted"] is False


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["why", "z", "-f", "{f}"], "not in the framework"),
        (["why", "a", "--semantics", "SST", "-f", "{f}"], "SST"),
        (["why", "a", "--mode", "sometimes", "-f", "{f}"], "sometimes"),
        (["why", "a", "-f", "{f}", "--framework", "x"], "either -f FILE or --framework"),
        (["why", "a", "-f", "{missing}"], "missing"),
        (["why", "a", "-f", "{f}", "--revision", "3"], "--revision goes with a KB framework"),
    ],
)
def test_bad_input_exits_2(fig21, tmp_path, args, message):
    args = [a.format(f=fig21, missing=tmp_path / "missing.apx") for a in args]
    result = runner.invoke(app, args)
    assert result.exit_code == 2
    assert message in result.stderr


def test_unknown_kb_framework_exits_2_naming_those_there(kb, kb_url):
    kb.import_document(parse(FIG21, "apx"), "fig")
    result = runner.invoke(app, ["why", "a", "--framework", "nope", "--kb", kb_url])
    assert result.exit_code == 2
    assert "no framework named 'nope'; name one with -F (the KB's frameworks: fig)" in " ".join(
        result.stderr.split()
    )
    result = runner.invoke(app, ["why", "a", "--kb", kb_url])  # default: where kb add puts them
    assert result.exit_code == 2
    assert "no framework named 'default'; name one with -F (the KB's frameworks: fig)" in " ".join(
        result.stderr.split()
    )


def test_without_a_framework_why_explains_the_kbs_default_one(kb_url):
    for args in (["argument", "a"], ["argument", "b"], ["attack", "b", "a"]):
        assert runner.invoke(app, ["kb", "add", *args, "--kb", kb_url]).exit_code == 0
    result = runner.invoke(app, ["why", "a", "--kb", kb_url, "--json"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["accepted"] is False
    named = runner.invoke(app, ["why", "a", "-F", "default", "--kb", kb_url, "--json"])
    assert named.stdout == result.stdout


def test_skeptical_acceptance_without_a_stable_extension_is_explained(tmp_path):
    path = tmp_path / "odd.af"
    path.write_text("p af 4\n1 2\n2 3\n3 1\n3 4\n4 4\n")
    result = runner.invoke(app, ["why", "4", "-f", str(path), "-s", "ST", "--mode", "skeptical"])
    assert result.exit_code == 0, result.output
    text = " ".join(result.stdout.replace("│", " ").split())
    assert "4 is accepted (skeptical, ST)" in text
    assert "there is no stable extension, so 4 is accepted skeptically, vacuously" in text
