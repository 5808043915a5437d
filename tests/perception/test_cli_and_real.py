"""The CLI commands on tiny inputs, and the real-data recognition smoke test."""

import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from typer.testing import CliRunner

from perception.agent import PerceptionAgent
from perception.bow import build_dictionary
from perception.features import view_spin_images
from perception.io import read_cloud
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


@pytest.mark.parametrize(
    ("command", "option"),
    [
        (["data", "synth", "--per-category", "1"], "--out"),
        (["perceive", "eval", "--folds", "2"], "--plots"),
        (["see-train", "--categories", "mug", "--per-category", "1"], "--model"),
        (["demo", "--quick"], "--out"),
    ],
)
def test_a_folder_option_naming_a_file_is_refused_before_any_work(tmp_path, command, option):
    """Before any work, so that no long run is lost at its end; the file is kept."""
    target = tmp_path / "taken"
    target.write_text("keep me\n")
    kb = ["--kb", f"sqlite:///{tmp_path / 'kb.db'}"] if command[0] in ("see-train", "demo") else []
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


def _views_of(points, rng, n):
    """Rotated copies of a real object cloud, each cropped by a random half-space
    that removes up to a fifth of it (a different partial view)."""
    out = []
    for _ in range(n):
        p = points @ Rotation.random(random_state=rng).as_matrix().T
        d = rng.normal(size=3)
        proj = p @ (d / np.linalg.norm(d))
        out.append(p[proj <= np.quantile(proj, rng.uniform(0.8, 1.0))])
    return out


def test_recognition_demo_on_real_good_clouds(good_dir):
    rng = np.random.default_rng(0)
    names = ["bottle", "bowl", "plate", "vase"]
    clouds = {n: read_cloud(good_dir / f"{n}.pcd").points for n in names}
    taught = {n: _views_of(p, rng, 3) for n, p in clouds.items()}
    dic = build_dictionary(
        [view_spin_images(v) for vs in taught.values() for v in vs], 40, fraction=1.0
    )
    agent = PerceptionAgent.new(dic)
    for n, vs in taught.items():
        for v in vs:
            agent.teach(v, n)
    asked = [(n, agent.ask(v)[0]) for n, p in clouds.items() for v in _views_of(p, rng, 3)]
    accuracy = np.mean([a == b for a, b in asked])
    assert accuracy >= 0.75, asked
