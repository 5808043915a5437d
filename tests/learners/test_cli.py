"""``seewhy learn`` and ``seewhy learner train|why``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ui.cli import app

runner = CliRunner()


def test_learn_writes_json_and_plot(tmp_path):
    out = tmp_path / "r.json"
    png = tmp_path / "r.png"
    res = runner.invoke(
        app,
        ["learn", "--scenario", "1", "--methods", "abl,aabl,nb,bandit", "--runs", "2",
         "--attempts", "40", "--json", str(out), "--plot", str(png)],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    for m in ("abl", "aabl", "nb", "bandit"):
        r = data["methods"][m]
        assert len(r["accuracy_curve"]) == 40
        assert {"acc_at_30", "acc_final", "std_final", "seconds_per_run", "peak_rss_mb"} <= set(r)
    assert data["methods"]["aabl"]["arguments_stored"] > 0
    assert (
        data["ceilings"]["ceiling"]["acc_final"] <= data["ceilings"]["ceiling_guess"]["acc_final"]
    )
    assert png.stat().st_size > 0


def test_learn_skips_abl_on_spect(tmp_path):
    out = tmp_path / "s.json"
    res = runner.invoke(
        app, ["learn", "--scenario", "spect", "--methods", "abl,aabl", "--runs", "2",
              "--json", str(out)]
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    assert "skipped" in data["methods"]["abl"]
    assert len(data["methods"]["aabl"]["accuracy_curve"]) == 40


def test_learner_train_and_why(kb_url):
    for method in ("abl", "aabl"):
        fw = f"robot-{method}"
        res = runner.invoke(
            app, ["learner", "train", "-F", fw, "--method", method, "--attempts", "60",
                  "--kb", kb_url]
        )  # fmt: skip
        assert res.exit_code == 0, res.output
        instance = "loc1=none,loc2=none,loc3=none,loc4=none,loc5=red-ball,loc6=none"
        res = runner.invoke(
            app, ["learner", "why", "-F", fw, "--instance", instance, "--kb", kb_url, "--json"]
        )
        assert res.exit_code == 0, res.output
        data = json.loads(res.output)
        assert data["learner"] == method.upper() and data["prediction"]
        text = runner.invoke(app, ["learner", "why", "-F", fw, "--instance", instance,
                                   "--kb", kb_url])  # fmt: skip
        assert f"predicts {data['prediction']}" in text.output


def test_learn_refuses_an_output_in_a_missing_directory_before_running(tmp_path):
    res = CliRunner().invoke(
        app, ["learn", "--runs", "1", "--plot", str(tmp_path / "no" / "s1.png")]
    )
    assert res.exit_code == 2
    assert "no directory" in res.output and "Traceback" not in res.output


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--methods", "aabl,foo"], "unknown methods ['foo']; known: abl, aabl"),
        (["--methods", ","], "unknown methods"),
        (["--scenario", "locations:x"], "locations:N needs a whole number N, not 'x'"),
        (["--scenario", "9"], "known: 1 2 3 locations:N; data sets: spect mushroom"),
    ],
)
def test_learn_names_a_bad_method_or_scenario_in_one_line(args, message):
    res = CliRunner().invoke(app, ["learn", "--runs", "1", *args])
    assert res.exit_code == 2
    assert message in res.output and "Traceback" not in res.output


def test_learner_train_names_an_unknown_scenario(kb_url):
    res = CliRunner().invoke(
        app, ["learner", "train", "-F", "l", "--scenario", "9", "--kb", kb_url]
    )
    assert res.exit_code == 2
    assert "unknown scenario '9'" in res.output and "Traceback" not in res.output
    res = CliRunner().invoke(app, ["learner", "train", "-F", "l", "--method", "ht", "--kb", kb_url])
    assert res.exit_code == 2
    message = "--method must be one of abl, aabl, abl-eps (or abl_eps), not 'ht'"
    assert message in " ".join(res.output.split())


def test_learn_refuses_a_directory_as_its_json_file_before_running(tmp_path):
    res = CliRunner().invoke(app, ["learn", "--runs", "1", "--json", str(tmp_path)])
    text = " ".join(res.output.replace("│", " ").split())
    assert res.exit_code == 2
    assert "is a directory, not a file" in text and "Traceback" not in text


def test_learner_train_refuses_a_framework_without_a_saved_learner(kb_url, tmp_path):
    apx = tmp_path / "f.apx"
    apx.write_text("arg(a).\narg(b).\natt(a,b).\n")
    res = runner.invoke(app, ["kb", "import", str(apx), "-F", "expert", "--kb", kb_url])
    assert res.exit_code == 0, res.output
    res = runner.invoke(
        app, ["learner", "train", "-F", "expert", "--attempts", "10", "--kb", kb_url]
    )
    assert res.exit_code == 2
    assert "framework 'expert' holds no saved learner" in " ".join(res.output.split())
    listed = runner.invoke(app, ["kb", "list", "-F", "expert", "--kb", kb_url, "--json"])
    assert listed.exit_code == 0
    assert len(json.loads(listed.output)["arguments"]) == 2  # nothing written
    for _ in range(2):  # a framework that holds a learner may be trained again
        res = runner.invoke(
            app, ["learner", "train", "-F", "robot", "--attempts", "10", "--kb", kb_url]
        )
        assert res.exit_code == 0, res.output


def test_abl_eps_is_spelt_either_way_and_named_in_its_explanation(kb_url):
    res = runner.invoke(
        app, ["learner", "train", "-F", "eps", "--method", "abl_eps", "--attempts", "20",
              "--kb", kb_url]
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    instance = "loc1=none,loc2=none,loc3=none,loc4=none,loc5=red-ball,loc6=none"
    res = runner.invoke(
        app, ["learner", "why", "-F", "eps", "--instance", instance, "--kb", kb_url, "--json"]
    )
    assert res.exit_code == 0, res.output
    assert json.loads(res.output)["learner"] == "ABL-eps"
    res = runner.invoke(
        app, ["learn", "--methods", "abl-eps,aabl", "--runs", "1", "--attempts", "5"]
    )
    assert res.exit_code == 0, res.output
    assert "abl_eps" in res.output


def test_learner_why_refuses_a_key_given_twice(kb_url):
    res = runner.invoke(
        app, ["learner", "why", "-F", "s1", "--instance", "loc5=green-person,loc5=none",
              "--kb", kb_url]
    )  # fmt: skip
    assert res.exit_code == 2
    assert "loc5 given twice" in res.output and "Traceback" not in res.output


def test_learn_labels_a_short_run_by_its_attempts():
    res = runner.invoke(app, ["learn", "--methods", "aabl", "--runs", "1", "--attempts", "5"])
    assert res.exit_code == 0, res.output
    assert "acc@5" in res.output and "acc@30" not in res.output
    assert "1–5" in res.output and "31–" not in res.output and "1–30" not in res.output
    res = runner.invoke(app, ["learn", "--methods", "aabl", "--runs", "1", "--attempts", "40"])
    assert "acc@30" in res.output and "1–30" in res.output and "31–40" in res.output


@pytest.mark.parametrize("option", ["--json", "--plot"])
def test_learn_reports_an_output_it_cannot_write(tmp_path, option):
    suffix = ".json" if option == "--json" else ".png"
    for path in (tmp_path / ("x" * 300 + suffix), Path("/proc") / f"r{suffix}"):
        res = runner.invoke(
            app, ["learn", "--methods", "aabl", "--runs", "1", "--attempts", "5", option, str(path)]
        )
        text = " ".join(res.output.replace("│", " ").split())
        assert res.exit_code == 2, text
        # a name too long is refused with the options, /proc once there is a result to write
        assert "cannot write" in text and "Traceback" not in text
        assert "File name too long" in text or f"error: cannot write {path}:" in text
