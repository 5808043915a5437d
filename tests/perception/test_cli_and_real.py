"""The CLI commands on tiny inputs, and the real-data recognition smoke test."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from kb.store import KnowledgeBase
from perception.agent import PerceptionAgent
from perception.io import read_cloud, write_pcd
from perception.real_views import rotated_crops
from ui.cli import app

runner = CliRunner()


def test_data_synth_writes_labelled_clouds(tmp_path):
    res = runner.invoke(
        app,
        [
            "data",
            "synth",
            "--out",
            str(tmp_path),
            "--per-category",
            "1",
            "--views",
            "1",
            "--seed",
            "3",
        ],
    )
    assert res.exit_code == 0, res.output
    parts = json.loads((tmp_path / "parts.json").read_text())
    cloud = read_cloud(tmp_path / "mug" / "000_00.pcd")
    assert parts["mug"] == ["body", "handle"]
    assert set(np.unique(cloud.labels)) <= {0, 1} and len(cloud) > 500


def test_data_synth_complete_writes_whole_models(tmp_path):
    args = ["data", "synth", "--out", str(tmp_path), "--per-category", "1", "--views", "1"]
    res = runner.invoke(app, [*args, "--complete", "--seed", "3"])
    assert res.exit_code == 0, res.output
    assert "complete samples" in res.output
    cloud = read_cloud(tmp_path / "mug" / "000_00.pcd")
    # a whole model: both parts present, centred on the origin (no camera frame)
    assert set(np.unique(cloud.labels)) == {0, 1}
    assert np.allclose(cloud.points.mean(axis=0), 0.0, atol=1e-4)
    # with the surfaces' unit normals, which the descriptors then use
    assert cloud.normals is not None
    np.testing.assert_allclose(np.linalg.norm(cloud.normals, axis=1), 1.0, atol=1e-6)


def _flat(output: str) -> str:
    """CLI output with rich's box and line breaks taken out."""
    return " ".join(output.replace("│", " ").split())


def test_data_synth_refuses_to_mix_a_new_set_with_an_old_one(tmp_path):
    out = tmp_path / "s"
    args = ["data", "synth", "--out", str(out), "--views", "1", "--per-category"]
    assert runner.invoke(app, [*args, "2"]).exit_code == 0
    again = runner.invoke(app, [*args, "1", "--seed", "5"])
    assert again.exit_code == 2 and "not empty" in _flat(again.output)
    assert sorted(p.name for p in (out / "mug").iterdir()) == ["000_00.pcd", "001_00.pcd"]
    replaced = runner.invoke(app, [*args, "1", "--seed", "5", "--replace", "--format", "ply"])
    assert replaced.exit_code == 0, replaced.output
    assert [p.name for p in (out / "mug").iterdir()] == ["000_00.ply"]  # the old set is gone
    (out / "notes.txt").write_text("mine\n")
    kept = runner.invoke(app, [*args, "1", "--replace"])
    assert kept.exit_code == 2 and "notes.txt" in _flat(kept.output)
    assert (out / "mug" / "000_00.ply").is_file() and (out / "notes.txt").is_file()


@pytest.mark.parametrize(
    ("command", "option"),
    [
        (["data", "synth", "--per-category", "1"], "--out"),
        (["perceive", "eval", "--folds", "2"], "--plots"),
        (["see-train", "--categories", "mug", "--per-category", "1"], "--model"),
        (["demo", "--quick"], "--out"),
        (["perceive", "teach", "mug", "nosuch.pcd"], "--model"),
    ],
)
def test_a_folder_option_naming_a_file_is_refused_before_any_work(tmp_path, command, option):
    """Before any work, so that no long run is lost at its end; the file is kept."""
    target = tmp_path / "taken"
    target.write_text("keep me\n")
    uses_kb = command[0] in ("see-train", "demo") or command[:2] == ["perceive", "teach"]
    kb = ["--kb", f"sqlite:///{tmp_path / 'kb.db'}"] if uses_kb else []
    res = runner.invoke(app, [*command, option, str(target), *kb])
    text = " ".join(res.output.replace("│", " ").split())
    assert res.exit_code == 2, text
    assert "is a file, not a directory" in text and "Traceback" not in text
    assert target.read_text() == "keep me\n"
    assert not (tmp_path / "kb.db").exists()


def test_perceive_eval_json_tiny(tmp_path, monkeypatch):
    import perception.evaluate as ev

    # latency is measured by the bench; keep this run small
    monkeypatch.setattr(ev, "latency", lambda dic, seed=0: {"teach": 1.0, "ask": 1.0, "points": 1})
    out = tmp_path / "r.json"
    res = runner.invoke(
        app,
        [
            "perceive",
            "eval",
            "--json",
            str(out),
            "--folds",
            "2",
            "--experiments",
            "1",
            "--per-category",
            "2",
            "--views",
            "3",
            "--offline-per-category",
            "2",
            "--dictionary-size",
            "20",
            "--permutations",
            "2",
            "--plots",
            str(tmp_path),
        ],
    )
    assert res.exit_code == 0, res.output
    doc = json.loads(out.read_text())
    methods = {"local_hdp", "bow_nn", "good_nn", "shared_hdp", "local_lda"}
    assert set(doc["offline"]) == methods == set(doc["open_ended"])
    assert len(doc["offline"]["local_hdp"]["per_permutation"]) == 2
    assert {"lc", "categories", "gca", "aic", "qci"} <= set(doc["open_ended"]["local_hdp"])
    assert (tmp_path / "open_ended.png").stat().st_size > 0
    assert (tmp_path / "confusion_local_hdp.png").stat().st_size > 0


def test_recognition_demo_on_real_good_clouds(good_dir, tmp_path):
    """The real-data smoke test, through the command line: each category taught in
    its own ``perceive teach`` (the first creates the model), then ``perceive ask``
    on other views; the KB gets one answer per cloud and one live fact per
    (category, predicate)."""
    rng = np.random.default_rng(0)
    names = ["bottle", "bowl", "plate", "vase"]
    clouds = {n: read_cloud(good_dir / f"{n}.pcd").points for n in names}
    kb_url = f"sqlite:///{tmp_path / 'kb.db'}"
    common = ["--model", str(tmp_path / "model"), "--kb", kb_url]
    files = {}
    for stage in ("taught", "asked"):
        for n, p in clouds.items():
            for i, view in enumerate(rotated_crops(p, rng, 3)):
                files[stage, n, i] = tmp_path / f"{stage}_{n}_{i}.pcd"
                write_pcd(files[stage, n, i], view)
    for n in names:
        taught = [str(files["taught", n, i]) for i in range(3)]
        res = runner.invoke(
            app, ["perceive", "teach", n, *taught, *common, "--dictionary-size", "40"]
        )
        assert res.exit_code == 0, res.output
    asked = [str(files["asked", n, i]) for n in names for i in range(3)]
    out = ["--json", str(tmp_path / "a.json"), "--png", str(tmp_path / "a.png")]
    res = runner.invoke(app, ["perceive", "ask", *asked, *common, *out])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "a.png").read_bytes()[:4] == b"\x89PNG"
    answers = json.loads((tmp_path / "a.json").read_text())
    truth = [n for n in names for _ in range(3)]
    accuracy = np.mean([a["label"] == t for a, t in zip(answers, truth, strict=True)])
    assert accuracy >= 0.75, [(a["object"], a["label"]) for a in answers]
    for a in answers:
        best = max(a["scores"], key=a["scores"].get)
        assert a["label"] == best and 0 < a["confidence"] <= 1 and a["margin"] >= 0
        assert f"{a['object']}.pcd: {a['label']} (confidence" in " ".join(res.output.split())
        ev = a["evidence"]  # where on the cloud: the answer against the runner-up
        assert (ev["best"], ev["second"]) == tuple(a["scores"])[:2]
        assert ev["for_best"] + ev["for_second"] <= ev["keypoints"]
        assert f"of its {ev['keypoints']} keypoints, {ev['for_best']} have" in " ".join(
            res.output.split()
        )
    with KnowledgeBase(kb_url) as kb:
        facts = kb.facts()
        asked_in = {e.txid for e in kb.history() if e.op == "add_fact"
                    and e.after["predicate"] == "like_category"}  # fmt: skip
    assert len(asked_in) == 1  # one ask, one transaction
    recorded = {f["subject"]: (f["object"], f["confidence"]) for f in facts
                if f["predicate"] == "like_category"}  # fmt: skip
    assert recorded == {a["object"]: (a["label"], pytest.approx(a["confidence"])) for a in answers}
    model_facts = [
        (f["subject"], f["predicate"]) for f in facts if f["subject"].startswith("category:")
    ]
    assert sorted(model_facts) == sorted(
        (f"category:{n}", p) for n in names for p in ("local_hdp_model", "taught_views")
    )
    views = {f["subject"]: f["object"] for f in facts if f["predicate"] == "taught_views"}
    assert views == {f"category:{n}": "3" for n in names}
    first = answers[0]
    res = runner.invoke(app, ["why", first["object"], "--object", "--kb", kb_url, "--json"])
    recalled = json.loads(res.output)
    assert (recalled["recorded"], recalled["method"]) == (first["label"], "Local-HDP")
    assert recalled["scores"] == first["scores"]  # the ranking, recorded with the answer
    assert f"(confidence {first['confidence']:.2f})" in recalled["text"]
    assert f"{first['margin']:.3f} above" in recalled["text"]
    ev = first["evidence"]  # and where on the cloud, as ask said it
    assert f"; of its {ev['keypoints']} keypoints, {ev['for_best']} have" in recalled["text"]
    res = runner.invoke(app, ["why", "nosuch", "--object", "--kb", kb_url])
    assert res.exit_code == 2 and "no recognition of 'nosuch' in the KB; recognised: " in res.output
    res = runner.invoke(app, ["why", first["object"], "--object", "-F", "x", "--kb", kb_url])
    assert res.exit_code == 2 and "takes no -f or -F" in res.output


def test_perceive_teach_again_rewrites_only_the_changed_facts(tmp_path, good_dir):
    kb_url = f"sqlite:///{tmp_path / 'kb.db'}"
    common = ["--model", str(tmp_path / "model"), "--kb", kb_url, "--dictionary-size", "20"]
    for label, cloud in (("bottle", "bottle.pcd"), ("bowl", "bowl.pcd"), ("bottle", "vase.pcd")):
        res = runner.invoke(app, ["perceive", "teach", label, str(good_dir / cloud), *common])
        assert res.exit_code == 0, res.output
    assert "knows bottle (2 views), bowl (1 view)" in " ".join(res.output.split())
    with KnowledgeBase(kb_url) as kb:
        live = {(f["subject"], f["predicate"]): (f["id"], f["object"]) for f in kb.facts()}
        retracted = [e for e in kb.history() if e.op == "retract_fact"]
    assert live["category:bottle", "taught_views"][1] == "2"
    assert live["category:bowl", "taught_views"][1] == "1"
    # bottle's old view count and old blob (named after its state); bowl's stay
    assert sorted(e.before["subject"] for e in retracted) == ["category:bottle"] * 2
    left = sorted(p.name for p in tmp_path.iterdir())
    assert left == [".model.lock", "kb.db", "model"]  # nothing staged left beside the lock
    assert PerceptionAgent.load(tmp_path / "model").learner.views == {"bottle": 2, "bowl": 1}
    (tmp_path / "model" / "local_hdp.json").write_text("{")
    for command in (["ask"], ["teach", "bowl"]):
        res = runner.invoke(app, ["perceive", *command, str(good_dir / "bowl.pcd"), *common[:4]])
        text = " ".join(res.output.split())
        assert res.exit_code == 2 and "model: cannot read the saved model: " in text, text
    res = runner.invoke(
        app, ["kb", "facts", "--kb", kb_url, "--subject", "category:bowl", "--json"]
    )
    listed = {(f["predicate"], f["object"]) for f in json.loads(res.output)}
    assert listed == {(p, o) for (s, p), (_, o) in live.items() if s == "category:bowl"}


def test_perceive_forget_drops_one_category_and_only_its_own_facts(tmp_path, good_dir):
    kb_url = f"sqlite:///{tmp_path / 'kb.db'}"
    mine, other = tmp_path / "model", tmp_path / "other"
    for model, label, cloud in ((mine, "bowl", "bowl"), (mine, "bwol", "plate"),
                                (mine, "vase", "vase"), (other, "bwol", "bowl")):  # fmt: skip
        options = ["--model", str(model), "--kb", kb_url, "--dictionary-size", "20"]
        cloud = str(good_dir / f"{cloud}.pcd")
        res = runner.invoke(app, ["perceive", "teach", label, cloud, *options])
        assert res.exit_code == 0, res.output
    # both models have a bwol, each with facts of its own
    asked = PerceptionAgent.load(mine).answer(read_cloud(good_dir / "vase.pcd").points)
    common = ["--model", str(mine), "--kb", kb_url, "--actor", "dr-typo"]
    with KnowledgeBase(kb_url) as kb:
        count = len(kb.transactions())
        theirs = [f for f in kb.facts() if f["subject"] == "category:bwol"][-2:]
    res = runner.invoke(app, ["perceive", "forget", "bwol", *common])
    text = " ".join(res.output.split())
    assert res.exit_code == 0 and "forgot bwol (1 view); the model in" in text, text
    assert text.endswith(f"knows bowl, vase `seewhy kb undo {count + 1}` brings bwol back"), text
    after = PerceptionAgent.load(mine).answer(read_cloud(good_dir / "vase.pcd").points)
    assert after.scores == {c: s for c, s in asked.scores.items() if c != "bwol"}
    with KnowledgeBase(kb_url) as kb:
        blobs = [(f["subject"], Path(f["object"]).parent) for f in kb.facts()
                 if f["predicate"] == "local_hdp_model"]  # fmt: skip
        assert sorted(blobs) == [
            ("category:bowl", mine.resolve()),
            ("category:bwol", other.resolve()),
            ("category:vase", mine.resolve()),
        ]
        # other's bwol facts stay as they were; bowl's and vase's blobs keep their names
        assert [f for f in kb.facts() if f["subject"] == "category:bwol"] == theirs
        assert len(kb.transactions()) == count + 1
    res = runner.invoke(app, ["perceive", "forget", "bwol", *common[:1], str(other), *common[2:]])
    assert res.exit_code == 0 and "knows no category" in " ".join(res.output.split())
    with KnowledgeBase(kb_url) as kb:
        assert not [f for f in kb.facts() if f["subject"] == "category:bwol"]
        assert kb.transactions()[-1].actor == "dr-typo"
    res = runner.invoke(app, ["perceive", "categories", "--model", str(mine), "--json"])
    assert [(r["category"], r["taught_views"]) for r in json.loads(res.stdout)] == [
        ("bowl", 1),
        ("vase", 1),
    ]
    res = runner.invoke(app, ["perceive", "categories", "--model", str(mine)])
    text = " ".join(res.stdout.split())
    assert "knows 2 categories category taught views topics bowl 1 " in text and " vase 1 " in text
    res = runner.invoke(app, ["perceive", "forget", "plate", *common])
    text = " ".join(res.output.split())
    assert res.exit_code == 2 and "no category 'plate' taught (known: bowl, vase)" in text, text
    nokb = f"sqlite:///{tmp_path / 'nokb.db'}"
    res = runner.invoke(app, ["perceive", "forget", "bowl", "--model", str(tmp_path / "none"),
                              "--kb", nokb])  # fmt: skip
    assert res.exit_code == 2 and "no perception model in" in res.output
    assert not (tmp_path / ".none.lock").exists() and not (tmp_path / "nokb.db").exists()
    res = runner.invoke(app, ["perceive", "categories", "--model", str(tmp_path / "none")])
    assert res.exit_code == 2 and "no perception model in" in res.output


def test_kb_undo_of_a_forget_brings_the_category_back(tmp_path, good_dir):
    kb_url = f"sqlite:///{tmp_path / 'kb.db'}"
    common = ["--model", str(tmp_path / "model"), "--kb", kb_url]
    for label in ("bowl", "plate"):
        cloud = str(good_dir / f"{label}.pcd")
        res = runner.invoke(
            app, ["perceive", "teach", label, cloud, *common, "--dictionary-size", "20"]
        )
        with KnowledgeBase(kb_url) as kb:
            taught = kb.transactions()[-1].txid
        assert res.exit_code == 0, res.output
        assert f"`seewhy kb undo {taught}` takes this teach back" in res.output
    asked = PerceptionAgent.load(tmp_path / "model").answer(
        read_cloud(good_dir / "vase.pcd").points
    )
    res = runner.invoke(app, ["perceive", "forget", "plate", *common])
    with KnowledgeBase(kb_url) as kb:
        forgot = kb.transactions()[-1].txid
    assert res.exit_code == 0 and f"`seewhy kb undo {forgot}` brings plate back" in res.output
    res = runner.invoke(app, ["kb", "undo", str(forgot), "--kb", kb_url, "--actor", "alice"])
    assert res.exit_code == 0 and f"undid transaction {forgot}" in res.output, res.output
    res = runner.invoke(
        app, ["perceive", "categories", "--model", str(tmp_path / "model"), "--json"]
    )
    assert [(r["category"], r["taught_views"]) for r in json.loads(res.stdout)] == [
        ("bowl", 1),
        ("plate", 1),
    ]
    again = PerceptionAgent.load(tmp_path / "model").answer(
        read_cloud(good_dir / "vase.pcd").points
    )
    res = runner.invoke(app, ["perceive", "changes", *common, "--json"])
    rows = json.loads(res.stdout)
    assert [r["change"] for r in rows[:2]] == [f"undid {forgot}: updated plate", "dropped plate"]
    res = runner.invoke(app, ["perceive", "changes", *common])  # the same rows as a table
    assert res.exit_code == 0 and res.stdout.split()[:6] == [
        "tx",
        "time",
        "(UTC)",
        "actor",
        "change",
        "note",
    ]
    lines = [line.split() for line in res.stdout.splitlines()[1:] if line[:4].strip()]
    assert [line[0] for line in lines] == [str(r["tx"]) for r in rows]
    assert [" ".join(line[1:3]) for line in lines] == [
        r["time"][:19].replace("T", " ") for r in rows
    ]
    assert again.scores == asked.scores
    with KnowledgeBase(kb_url) as kb:
        blob_fact = kb.facts(predicate="local_hdp_model")[0]["id"]
    res = runner.invoke(app, ["kb", "retract", "fact", str(blob_fact), "--kb", kb_url])
    text = " ".join(res.output.split())
    assert res.exit_code == 2 and "describes a saved model" in text, text
    for blob in (tmp_path / "model").glob("category_*.npz"):
        blob.unlink()
    res = runner.invoke(app, ["kb", "undo", str(forgot + 1), "--kb", kb_url])
    text = " ".join(res.output.split())
    assert res.exit_code == 2 and "but its model" in text and "is gone" in text, text


def test_perceive_ask_with_one_category_has_nothing_to_draw(tmp_path, good_dir):
    common = ["--model", str(tmp_path / "model"), "--kb", f"sqlite:///{tmp_path / 'kb.db'}"]
    bowl = str(good_dir / "bowl.pcd")
    teach = ["perceive", "teach", "bowl", bowl, *common, "--dictionary-size", "9"]
    res = runner.invoke(app, [*teach, "--actor", "dr-bowl"])
    assert res.exit_code == 0, res.output
    ask = ["perceive", "ask", bowl, *common, "--png", str(tmp_path / "w.png")]
    res = runner.invoke(app, [*ask, "--actor", "dr-ask"])
    text = " ".join(res.output.split())
    assert res.exit_code == 0 and "bowl.pcd: bowl (confidence 1.00)" in text, text
    assert "there is no runner-up to weigh" in text and not (tmp_path / "w.png").exists()
    with KnowledgeBase(common[-1]) as kb:  # who taught and who asked, as --actor says
        assert [t.actor for t in kb.transactions()] == ["dr-bowl", "dr-ask"]


def test_perceive_bad_input_is_refused_with_nothing_written(tmp_path, good_dir):
    kb_url = f"sqlite:///{tmp_path / 'kb.db'}"
    common = ["--model", str(tmp_path / "model"), "--kb", kb_url]
    bad = tmp_path / "bad.pcd"
    bad.write_text("VERSION .7\nFIELDS x y z\nPOINTS two\n")
    res = runner.invoke(
        app, ["perceive", "teach", "mug", str(good_dir / "bowl.pcd"), str(bad), *common]
    )
    text = " ".join(res.output.split())
    assert res.exit_code == 2 and "bad.pcd" in text and "Traceback" not in text, text
    assert not (tmp_path / "model").exists() and not (tmp_path / "kb.db").exists()
    tiny = tmp_path / "tiny.xyz"
    tiny.write_text("0 0 0\n1 0 0\n0 1 0\n")
    res = runner.invoke(app, ["perceive", "teach", "mug", str(tiny), *common])
    text = " ".join(res.output.split())
    assert res.exit_code == 2 and "tiny.xyz: 3 points; a view needs at least 13" in text, text
    assert not (tmp_path / "model").exists() and not (tmp_path / "kb.db").exists()
    dot = tmp_path / "dot.xyz"
    dot.write_text("0.5 0.5 0.5\n" * 40)  # no extent: every descriptor would be undefined
    for command in (
        ["perceive", "teach", "mug"],
        ["see"],
        ["see-teach", "--category", "mug", "--parts", "body"],
    ):
        res = runner.invoke(app, [*command, str(dot), *common])
        text = " ".join(res.output.split())
        assert res.exit_code == 2 and "dot.xyz: all 40 points are at one place" in text, text
    assert not (tmp_path / "model").exists() and not (tmp_path / "kb.db").exists()
    res = runner.invoke(app, ["perceive", "ask", str(good_dir / "bowl.pcd"), *common])
    text = " ".join(res.output.split())
    assert res.exit_code == 2 and "no perception model in" in text and "perceive teach" in text
    res = runner.invoke(app, ["perceive", "teach", " ", str(good_dir / "bowl.pcd"), *common])
    assert res.exit_code == 2 and "must not be empty" in res.output
    bowl, vase = (str(good_dir / f"{name}.pcd") for name in ("bowl", "vase"))
    res = runner.invoke(app, ["perceive", "teach", bowl, vase, *common])  # the label forgotten
    text = " ".join(res.output.replace("│", " ").split())  # out of its box
    assert res.exit_code == 2 and "names a point-cloud file, not a category" in text, text
    assert not (tmp_path / "model").exists() and not (tmp_path / "kb.db").exists()
    (tmp_path / "model").mkdir()
    (tmp_path / "model" / "notes.txt").write_text("mine\n")
    res = runner.invoke(app, ["perceive", "teach", "bowl", str(good_dir / "bowl.pcd"), *common])
    text = " ".join(res.output.split())
    assert res.exit_code == 2 and "holds other files, not a perception model" in text, text
    assert [p.name for p in (tmp_path / "model").iterdir()] == ["notes.txt"]


def test_real_good_bench_writes_every_method(tmp_path):
    """``bench/real_good.py`` end to end on one small draw: every method's accuracy
    agrees with the errors it lists (7 objects × 3 asked views)."""
    bench = Path(__file__).resolve().parents[2] / "bench" / "real_good.py"
    out = tmp_path / "r.json"
    args = ["--seeds", "0", "--taught", "1", "--dictionary-size", "20", "--json", str(out)]
    subprocess.run([sys.executable, str(bench), *args], check=True, capture_output=True)
    doc = json.loads(out.read_text())
    assert len(doc["objects"]) == 7 and doc["setup"]["taught"] == 1
    for method in ("local_hdp_synthetic", "local_hdp_taught", "bow_nn", "good_nn"):
        draw = doc["draws"]["0"][method]
        assert draw["accuracy"] == pytest.approx(1 - len(draw["errors"]) / 21)
        assert doc["summary"][method]["accuracy"] == draw["accuracy"]
        agrees = draw.get("evidence_agrees")  # a share of 21 answers, Local-HDP's only
        assert (agrees is None) == method.endswith("_nn")
        assert agrees is None or round(agrees * 21, 9) == round(agrees * 21)


def test_perceive_uses_a_files_own_normals(tmp_path):
    """Whole synthetic models written with their surface normals: ``ask`` scores
    them with those normals, as the API does given them, not with estimated ones."""
    from perception.synthetic import generate_complete

    common = ["--model", str(tmp_path / "model"), "--kb", f"sqlite:///{tmp_path / 'kb.db'}"]
    models = generate_complete(["mug", "bottle"], per_category=2, samples=1, seed=4)
    for i, m in enumerate(models):
        write_pcd(tmp_path / f"{i}.pcd", m.points, normals=m.normals)
    for i, m in enumerate(models[:-1]):
        res = runner.invoke(app, ["perceive", "teach", m.category, str(tmp_path / f"{i}.pcd"),
                                  *common, "--dictionary-size", "20"])  # fmt: skip
        assert res.exit_code == 0, res.output
    asked = tmp_path / f"{len(models) - 1}.pcd"
    json_out = ["--json", str(tmp_path / "a.json")]
    res = runner.invoke(app, ["perceive", "ask", str(asked), *common, *json_out, "--id", "mine"])
    assert res.exit_code == 0, res.output
    (answer,) = json.loads((tmp_path / "a.json").read_text())
    agent = PerceptionAgent.load(tmp_path / "model")
    last = models[-1]
    assert answer["scores"] == agent.answer(last.points, last.normals).scores
    assert answer["scores"] != agent.answer(last.points).scores
    with KnowledgeBase(common[3]) as kb:
        recorded = [(f["predicate"], f["object"]) for f in kb.facts("mine")]
    assert recorded == [
        ("local_hdp_bounds", json.dumps(answer["scores"])),
        ("local_hdp_evidence", json.dumps(answer["evidence"])),
        ("like_category", answer["label"]),
    ]
    res = runner.invoke(app, ["perceive", "ask", str(asked), str(asked), *common, "--id", "x"])
    assert res.exit_code == 2 and "names one object" in res.output


def test_two_teaches_of_one_model_at_once_both_count(tmp_path, good_dir):
    """Two processes teach the same model together: its update lock makes them take
    turns, so neither overwrites the other's teaching (and the KB agrees)."""
    kb_url = f"sqlite:///{tmp_path / 'kb.db'}"
    common = ["--model", str(tmp_path / "model"), "--kb", kb_url, "--dictionary-size", "20"]
    first = runner.invoke(app, ["perceive", "teach", "plate", str(good_dir / "plate.pcd"), *common])
    assert first.exit_code == 0, first.output
    teach = [sys.executable, "-m", "ui.cli", "perceive", "teach"]
    procs = [
        subprocess.Popen(
            [*teach, label, str(good_dir / f"{label}.pcd"), *common],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
        )  # fmt: skip
        for label in ("bottle", "bowl")
    ]
    for proc in procs:
        output = proc.communicate(timeout=300)[0].decode()
        assert proc.returncode == 0, output
    views = PerceptionAgent.load(tmp_path / "model").learner.views
    assert views == {"plate": 1, "bottle": 1, "bowl": 1}
    with KnowledgeBase(kb_url) as kb:
        counted = {
            f["subject"]: f["object"] for f in kb.facts() if f["predicate"] == "taught_views"
        }
    assert counted == {"category:plate": "1", "category:bottle": "1", "category:bowl": "1"}


def test_a_taught_model_is_not_taught_asked_or_forgotten_through_a_kb_that_is_not_there(
    tmp_path, good_dir
):
    """A mistyped --kb would split the model's facts over two KBs (and name an undo
    in the wrong one): refused, and no KB file made; the model is unchanged."""
    kb_url, model = f"sqlite:///{tmp_path / 'kb.db'}", tmp_path / "model"
    options = ["--model", str(model), "--dictionary-size", "20"]
    for label in ("bowl", "vase"):
        cloud = str(good_dir / f"{label}.pcd")
        res = runner.invoke(app, ["perceive", "teach", label, cloud, *options, "--kb", kb_url])
        assert res.exit_code == 0, res.output
    saved = {p.name: p.read_bytes() for p in model.iterdir()}
    typo = f"sqlite:///{tmp_path / 'kbb.db'}"
    for command in (["teach", "plate", str(good_dir / "plate.pcd"), "--dictionary-size", "20"],
                    ["ask", str(good_dir / "vase.pcd")], ["forget", "bowl"]):  # fmt: skip
        res = runner.invoke(app, ["perceive", *command, "--model", str(model), "--kb", typo])
        text = " ".join(res.output.split())
        assert res.exit_code == 2 and f"no knowledge base at {typo}" in text, (command, text)
    assert not (tmp_path / "kbb.db").exists()
    assert {p.name: p.read_bytes() for p in model.iterdir()} == saved


def test_perceive_ask_keeps_clouds_of_one_name_apart_in_the_kb(tmp_path, good_dir):
    kb_url, model = f"sqlite:///{tmp_path / 'kb.db'}", tmp_path / "model"
    for label in ("bowl", "vase"):
        res = runner.invoke(
            app,
            ["perceive", "teach", label, str(good_dir / f"{label}.pcd")]
            + ["--model", str(model), "--kb", kb_url, "--dictionary-size", "20"],
        )
        assert res.exit_code == 0, res.output
        (tmp_path / label).mkdir()
        shutil.copy(good_dir / f"{label}.pcd", tmp_path / label / "view.pcd")
    clouds = [str(tmp_path / label / "view.pcd") for label in ("bowl", "vase")]
    answers = tmp_path / "answers.json"
    res = runner.invoke(app, ["perceive", "ask", *clouds, "--model", str(model), "--kb", kb_url]
                        + ["--json", str(answers)])  # fmt: skip
    assert res.exit_code == 0, res.output
    text = " ".join(res.output.split())
    assert "(in the KB: bowl/view)" in text and "(in the KB: vase/view)" in text
    assert [a["object"] for a in json.loads(answers.read_text())] == ["bowl/view", "vase/view"]
    with KnowledgeBase(kb_url) as kb:
        assert {f["subject"] for f in kb.facts(predicate="like_category")} == {
            "bowl/view",
            "vase/view",
        }
    twice = runner.invoke(app, ["perceive", "ask", clouds[0], clouds[0], "--model", str(model),
                                "--kb", kb_url])  # fmt: skip
    assert twice.exit_code == 0, twice.output  # one file twice: one object


def test_a_taught_model_is_not_changed_through_another_kb(tmp_path, good_dir):
    """Its facts are in the KB it was taught with: teaching or forgetting it through
    another KB would split them over two. Refused, and nothing changes; moved to
    another folder, it is still taught through its own KB."""
    kb_url, model = f"sqlite:///{tmp_path / 'kb.db'}", tmp_path / "model"
    options = ["--dictionary-size", "20"]
    for label in ("bowl", "vase"):
        res = runner.invoke(app, ["perceive", "teach", label, str(good_dir / f"{label}.pcd")]
                            + ["--model", str(model), "--kb", kb_url, *options])  # fmt: skip
        assert res.exit_code == 0, res.output
    other = f"sqlite:///{tmp_path / 'other.db'}"
    KnowledgeBase(other).close()
    saved = {p.name: p.read_bytes() for p in model.iterdir()}
    plate = str(good_dir / "plate.pcd")
    for command in (["teach", "plate", plate, *options], ["forget", "bowl"]):
        res = runner.invoke(app, ["perceive", *command, "--model", str(model), "--kb", other])
        text = " ".join(res.output.split())
        assert res.exit_code == 2 and "was saved with another KB" in text, (command, text)
    assert {p.name: p.read_bytes() for p in model.iterdir()} == saved
    with KnowledgeBase(other) as kb:
        assert kb.facts() == [] and kb.transactions() == []
    moved = tmp_path / "moved"
    model.rename(moved)
    res = runner.invoke(app, ["perceive", "teach", "plate", plate, "--model", str(moved)]
                        + ["--kb", kb_url, *options])  # fmt: skip
    assert res.exit_code == 0, res.output
