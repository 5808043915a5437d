"""``seewhy learn`` and ``seewhy learner train|why``."""

from __future__ import annotations

import json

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
    assert "--method must be one of abl, aabl, abl-eps, not 'ht'" in " ".join(res.output.split())


def test_learn_refuses_a_directory_as_its_json_file_before_running(tmp_path):
    res = CliRunner().invoke(app, ["learn", "--runs", "1", "--json", str(tmp_path)])
    text = " ".join(res.output.replace("│", " ").split())
    assert res.exit_code == 2
    assert "is a directory, not a file" in text and "Traceback" not in text
