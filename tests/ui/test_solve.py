"""``seewhy solve`` / ``seewhy-iccma``: ICCMA'23 output checked against the reasoning API."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from kb.formats import parse, read_framework, write
from reasoning import SEMANTICS, extensions
from reasoning.bipolar import BIPOLAR_SEMANTICS
from ui.cli import app as seewhy
from ui.iccma import app as iccma
from ui.iccma import problems

runner = CliRunner()

FRAMEWORKS = {
    # thesis Fig. 2.1 with A..E as 1..5: A <-> B, C -> D, C -> E
    "fig21.af": "p af 5\n1 2\n2 1\n3 4\n3 5\n",
    # an odd cycle (no stable extension) with a self-attacker and an isolated argument
    "odd.af": "p af 5\n# 1 -> 2 -> 3 -> 1\n1 2\n2 3\n3 1\n4 4\n4 1\n",
    "empty.af": "p af 0\n",
}


@pytest.fixture(params=sorted(FRAMEWORKS))
def af_file(request, tmp_path) -> Path:
    path = tmp_path / request.param
    path.write_text(FRAMEWORKS[request.param])
    return path


def solve(*args: str, app=iccma) -> tuple[int, list[str], str]:
    result = runner.invoke(app, list(args))
    return result.exit_code, result.stdout.splitlines(), result.stderr


def witness_set(line: str) -> frozenset[str]:
    assert line == "w" or line.startswith("w "), line
    return frozenset(line.split()[1:])


@pytest.mark.parametrize("sem", list(SEMANTICS))
def test_ee_ce_se_match_the_api(af_file, sem):
    fw = read_framework(af_file)
    oracle = extensions(fw, sem)
    code, lines, _ = solve("-p", f"EE-{sem}", "-f", str(af_file))
    assert code == 0
    assert sorted(map(witness_set, lines), key=sorted) == sorted(oracle, key=sorted)
    assert len(lines) == len(oracle)  # each extension exactly once
    assert solve("-p", f"CE-{sem}", "-f", str(af_file))[1] == [str(len(oracle))]
    code, lines, _ = solve("-p", f"SE-{sem}", "-f", str(af_file))
    assert code == 0 and len(lines) == 1
    if oracle:
        assert witness_set(lines[0]) in oracle
    else:
        assert lines == ["NO"]


@pytest.mark.parametrize("sem", ["CO", "GR", "PR", "ST", "SST", "STG", "ID"])
def test_dc_ds_answers_and_witnesses(af_file, sem):
    fw = read_framework(af_file)
    oracle = extensions(fw, sem)
    for arg in fw.names:
        code, lines, _ = solve("-p", f"DC-{sem}", "-f", str(af_file), "-a", arg)
        assert code == 0
        if any(arg in e for e in oracle):
            assert lines[0] == "YES" and len(lines) == 2
            w = witness_set(lines[1])
            assert arg in w and w in oracle
        else:
            assert lines == ["NO"]
        code, lines, _ = solve("-p", f"DS-{sem}", "-f", str(af_file), "-a", arg)
        assert code == 0
        if all(arg in e for e in oracle):
            assert lines == ["YES"]
        else:
            assert lines[0] == "NO" and len(lines) == 2
            w = witness_set(lines[1])
            assert arg not in w and w in oracle


def test_witness_lists_arguments_in_framework_order(tmp_path):
    path = tmp_path / "x.af"
    path.write_text("p af 12\n12 1\n")
    assert solve("-p", "SE-GR", "-f", str(path))[1] == ["w 2 3 4 5 6 7 8 9 10 11 12"]


def test_seewhy_solve_is_the_same_command(tmp_path):
    path = tmp_path / "fig21.af"
    path.write_text(FRAMEWORKS["fig21.af"])
    direct = solve("-p", "EE-PR", "-f", str(path), "--engine", "both")
    via_seewhy = solve("solve", "-p", "EE-PR", "-f", str(path), app=seewhy)
    assert direct[0] == via_seewhy[0] == 0
    assert direct[1] == via_seewhy[1] == ["w 1 3", "w 2 3"]


def test_apx_tgf_and_bipolar_input(tmp_path):
    apx = tmp_path / "baf.apx"
    apx.write_text("arg(a). arg(b). arg(c).\natt(c,a).\nsupport(a,b).\n")
    fw = read_framework(apx)
    for sem in sorted(BIPOLAR_SEMANTICS):
        lines = solve("-p", f"EE-{sem}", "-f", str(apx), "-fo", "apx")[1]
        assert sorted(map(witness_set, lines), key=sorted) == sorted(
            extensions(fw, sem), key=sorted
        )
    assert solve("-p", "DC-CPR", "-f", str(apx), "-a", "b")[1] == ["YES", "w b c"]
    assert solve("-p", "DC-DPR", "-f", str(apx), "-a", "b")[1] == ["NO"]
    tgf = tmp_path / "fig.tgf"
    tgf.write_text("A\nB\nC\n#\nA B\nB A\n")
    assert solve("-p", "EE-PR", "-f", str(tgf), "-fo", "tgf")[1] == ["w A C", "w B C"]


NAMED = 'p af 3\n#name 1 "a"\n#name 2 "b"\n#name 3 "c"\n# a comment\n1 2\n2 3\n'


def test_name_comments_are_comments_to_the_solver(tmp_path):
    path = tmp_path / "named.af"
    path.write_text(NAMED)
    assert solve("-p", "SE-PR", "-f", str(path)) == (0, ["w 1 3"], "")
    assert solve("-p", "DC-PR", "-f", str(path), "-a", "1")[:2] == (0, ["YES", "w 1 3"])
    assert solve("-p", "DS-PR", "-f", str(path), "-a", "2")[:2] == (0, ["NO", "w 1 3"])
    assert solve("-p", "DC-PR", "-f", str(path), "-a", "a")[0] == 2
    malformed = tmp_path / "malformed.af"
    malformed.write_text("p af 2\n#name 1 plain\n1 2\n")  # a comment to ICCMA'23
    assert solve("-p", "EE-GR", "-f", str(malformed))[:2] == (0, ["w 1"])


def test_kb_import_keeps_the_names_of_name_comments(tmp_path):
    path = tmp_path / "named.af"
    path.write_text(NAMED)
    url = f"sqlite:///{tmp_path / 'k.db'}"
    result = runner.invoke(seewhy, ["kb", "import", str(path), "-F", "n", "--kb", url])
    assert result.exit_code == 0, result.output
    code, lines, _ = solve("why", "c", "-F", "n", "--kb", url, "--json", app=seewhy)
    assert code == 0 and '"accepted": true' in "\n".join(lines)


def test_every_readable_format_is_a_solver_format(tmp_path):
    path = tmp_path / "fig.json"
    path.write_text(write(parse("arg(A). arg(B). att(A,B).", "apx"), "json"))
    assert solve("-p", "EE-GR", "-f", str(path), "-fo", "json")[:2] == (0, ["w A"])
    assert solve("-p", "EE-GR", "-f", str(path))[:2] == (0, ["w A"])


def test_problems_formats_and_banner():
    code, lines, _ = solve("--problems")
    assert code == 0 and len(lines) == 1
    listed = lines[0].strip("[]").split(",")
    assert listed == problems()
    assert {"DC-CO", "DS-PR", "SE-ST", "EE-PR", "CE-ID", "EE-CPR"} <= set(listed)
    assert len(listed) == 5 * (len(SEMANTICS) + len(BIPOLAR_SEMANTICS))
    assert solve("--formats")[1] == ["[i23,apx,tgf,json,aif,graphml]"]
    code, lines, _ = solve()
    assert code == 0 and lines[0].startswith("seewhy")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["-p", "XX-PR"], "unknown task"),
        (["-p", "EE-FOO"], "unknown semantics"),
        (["-p", "EEPR"], "unknown task"),
        (["-p", "DC-PR"], "needs the query argument"),
        (["-p", "DS-GR"], "needs the query argument"),
        (["-p", "DC-PR", "-a", "9"], "not in the framework"),
        (["-p", "DS-ST", "-a", "A"], "not in the framework"),
        (["-p", "EE-PR", "-fo", "xml"], "xml"),
        (["-p", "EE-PR", "--engine", "fast"], "fast"),
        (["-p", "SE-PR", "--timeout", "-1"], "--timeout must be a positive number, not -1"),
        (["-p", "SE-PR", "--memory-mb", "0"], "--memory-mb must be a positive number, not 0"),
        (["-p", "EE-PR", "--timeout", "inf"], "--timeout must be a positive number, not inf"),
        (["-p", "EE-PR", "--timeout", "1e10"], "--timeout must be at most"),
        (["-p", "EE-PR", "--memory-mb", "inf"], "--memory-mb must be a positive number, not inf"),
        (["-p", "EE-PR", "--memory-mb", "1e300"], "--memory-mb must be at most"),
    ],
)
def test_bad_calls_exit_2_with_a_message(tmp_path, args, message):
    path = tmp_path / "fig21.af"
    path.write_text(FRAMEWORKS["fig21.af"])
    code, lines, err = solve(*args, "-f", str(path))
    assert code == 2
    assert lines == []
    assert message in err


@pytest.mark.parametrize(
    ("text", "where"),
    [("p af 3\n1 2\n2 x\n", ":3:"), ("1 2\n", ":1:"), ("p af 2\n1 3\n", ":2:")],
)
def test_unparsable_file_exits_2_with_file_and_line(tmp_path, text, where):
    path = tmp_path / "bad.af"
    path.write_text(text)
    code, lines, err = solve("-p", "SE-PR", "-f", str(path))
    assert code == 2 and lines == []
    assert f"{path}{where}" in err


def test_missing_file_or_problem_exits_2(tmp_path):
    assert solve("-p", "SE-PR", "-f", str(tmp_path / "none.af"))[0] == 2
    assert solve("-f", str(tmp_path / "none.af"))[0] == 2


def test_seewhy_iccma_executable(tmp_path):
    exe = Path(sys.executable).with_name("seewhy-iccma")
    if not exe.exists():
        pytest.skip("seewhy-iccma not installed (pip install -e . --no-deps)")
    path = tmp_path / "fig21.af"
    path.write_text(FRAMEWORKS["fig21.af"])
    run = subprocess.run(
        [str(exe), "-p", "DS-PR", "-f", str(path), "-a", "1"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert run.returncode == 0
    assert run.stdout.splitlines()[0] == "NO"
    assert "1" not in witness_set(run.stdout.splitlines()[1])
    bad = subprocess.run(
        [str(exe), "-p", "DS-PR", "-f", str(path), "-a", "7"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert bad.returncode == 2 and bad.stdout == "" and "not in the framework" in bad.stderr
