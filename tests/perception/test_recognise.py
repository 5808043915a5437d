"""Parts → KB facts → AABL → explanation, and the occlusion cut (thesis §6.5.3)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from kb.store import KnowledgeBase
from perception.features import read_view
from perception.io import write_pcd, write_ply
from perception.parts import PartConfig, Segmentation
from perception.recognise import (
    FRAMEWORK,
    Recogniser,
    add_expert_argument,
    category_scores,
    cleanup,
    features,
    occlude,
    occlusion_cut,
    part_facts,
    restrict,
    taught_features,
)
from perception.synthetic import generate_complete, generate_dataset
from ui.cli import app


def _segmentation(keypoint_labels: list[int], loglik: np.ndarray) -> Segmentation:
    labels = [("mug", "body"), ("mug", "handle"), ("cup", "body")]
    k = np.array(keypoint_labels)
    return Segmentation(labels, k, np.arange(len(k)), k, loglik)


def test_occlusion_cuts_between_a_quarter_and_three_quarters() -> None:
    rng = np.random.default_rng(0)
    pts = rng.uniform(-1, 1, (4000, 3))
    for _ in range(20):
        kept = occlude(pts, rng)
        assert 0.1 * len(pts) < len(kept) < 0.9 * len(pts)
        # a rigid motion: distances from the origin are unchanged, so kept ⊂ rotated cloud
        assert np.linalg.norm(kept, axis=1).max() <= np.linalg.norm(pts, axis=1).max() + 1e-9


def test_occlusion_is_a_rotation_then_a_cut_left_of_a_yz_plane() -> None:
    pts = np.random.default_rng(1).normal(size=(500, 3))
    for seed in range(10):
        kept = occlude(pts, np.random.default_rng(seed))
        q, r = np.linalg.qr(np.random.default_rng(seed).standard_normal((3, 3)))
        rotation = q * np.sign(np.diag(r))
        rotated = pts @ (rotation * [1, 1, np.linalg.det(rotation)])
        x = rotated[:, 0]
        lo, hi = x.min(), x.max()
        cut = kept[:, 0].min()
        assert cut >= lo + (hi - lo) / 4 - 1e-9  # at least the left quarter is cut
        assert np.sum(x >= hi - (hi - lo) / 4) <= len(kept)  # the right quarter is kept
        np.testing.assert_allclose(kept, rotated[x >= cut])  # everything right of the plane
        d = np.linalg.norm(kept[:, None] - kept[None], axis=2)
        assert d.max() <= np.linalg.norm(pts[:, None] - pts[None], axis=2).max() + 1e-9


def test_part_facts_vote_per_part_and_drop_tiny_parts() -> None:
    seg = _segmentation([0] * 10 + [2] * 6 + [1] * 4 + [1], np.zeros((21, 3)))
    facts = part_facts(seg, min_share=0.1)
    assert [(f.part, f.like) for f in facts] == [("body", "mug"), ("handle", "mug")]
    assert facts[0].confidence == pytest.approx(10 / 16)
    assert features(facts, "mug") == {
        "has_body": "like_mug",
        "has_handle": "like_mug",
        "like": "mug",
    }
    assert part_facts(seg, min_share=0.3) == facts[:1]
    assert taught_features(["body", "handle", "body"], "mug") == features(facts, "mug")


def test_one_object_interpretation_takes_the_best_explaining_category() -> None:
    # two keypoints prefer the cup's body, three prefer a mug part by less each
    ll = np.array(
        [[-1.0, -9.0, -0.5], [-1.0, -9.0, -0.5], [-9.0, -1.0, -2.0], [-9.0, -1.0, -2.0]]
        + [[-1.0, -9.0, -1.2]]
    )
    seg = _segmentation(list(ll.argmax(axis=1)), ll)
    scores = category_scores(seg)
    assert list(scores) == ["mug", "cup"]
    assert scores["mug"] == pytest.approx(-1.0)
    pts = np.stack([np.arange(5.0), np.zeros(5), np.zeros(5)], axis=1)
    own = restrict(pts, seg, "mug")
    assert own.labels == [("mug", "body"), ("mug", "handle")]
    assert list(own.keypoint_labels) == [0, 0, 1, 1, 0]
    facts = part_facts(own, 0.1, full=seg)
    assert [(f.part, f.like) for f in facts] == [("body", "mug"), ("handle", "mug")]
    assert facts[0].confidence == pytest.approx(1 / 3)  # 1 of its 3 keypoints is best as mug body


def test_potts_cleanup_relabels_an_isolated_point() -> None:
    pts = np.stack([np.linspace(0, 1, 30), np.zeros(30), np.zeros(30)], axis=1)
    ll = np.zeros((30, 3))
    ll[:, 0] = 5.0
    ll[15] = [0.0, 1.0, 0.0]  # one point slightly prefers the handle
    seg = _segmentation(list(ll.argmax(axis=1)), ll)
    assert seg.keypoint_labels[15] == 1
    cleaned = cleanup(pts, seg, k=4, weight=2.0)
    assert (cleaned.keypoint_labels == 0).all()
    alone = _segmentation([1], ll[15:16])  # one keypoint: no neighbour, nothing to clean
    assert cleanup(pts[:1], alone) is alone


@pytest.fixture(scope="module")
def recogniser() -> Recogniser:
    rec = Recogniser()
    for v in generate_dataset(["mug", "cup", "bottle"], per_category=2, views=1, seed=0):
        rec.teach_view(v)
    return rec


def test_held_out_complete_and_occluded_views_are_recognised(recogniser: Recogniser) -> None:
    """Trained on complete views only (§6.5.3.1); held-out instances, one cut."""
    held_out = generate_dataset(["mug", "bottle"], per_category=1, views=1, seed=3)
    for view in held_out:
        seen = recogniser.see(view.points)
        assert seen.category == view.category, seen.text
        assert seen.features["like"] == view.category
    bottle = held_out[1]
    cut = occlude(bottle.points, np.random.default_rng(0))
    assert len(cut) < 0.9 * len(bottle.points)
    seen = recogniser.see(cut)
    assert seen.category == "bottle", seen.text
    assert "like a bottle" in seen.text


def test_see_writes_facts_and_explains(recogniser: Recogniser, tmp_path) -> None:
    view = generate_dataset(["bottle"], per_category=1, views=1, seed=0)[0]  # taught view
    with KnowledgeBase(f"sqlite:///{tmp_path / 'kb.db'}") as kb:
        seen = recogniser.see(view.points, kb, "o1")
        facts = kb.facts("o1")
    assert seen.category == "bottle"
    assert seen.text.startswith("bottle: it has a ")
    assert "like a bottle" in seen.text
    recorded = {(f["predicate"], f["object"]) for f in facts}
    assert ("recognised_as", "bottle") in recorded and (
        "looks_like",
        seen.features["like"],
    ) in recorded
    assert {("has_part", f.part) for f in seen.facts} <= recorded
    with KnowledgeBase(f"sqlite:///{tmp_path / 'kb.db'}") as kb:
        written_in = {e.txid for e in kb.history() if e.op == "add_fact"}
    assert len(written_in) == 1  # one recognition, one transaction


def test_cli_train_then_see(tmp_path) -> None:
    runner = CliRunner()
    kb, model = f"sqlite:///{tmp_path / 'kb.db'}", str(tmp_path / "model")
    res = runner.invoke(
        app,
        ["see-train", "--model", model, "--kb", kb, "--categories", "mug,bottle"]
        + ["--per-category", "2", "--views", "1"],
    )
    assert res.exit_code == 0, res.output
    view = generate_dataset(["mug"], per_category=1, views=1, seed=0)[0]
    write_pcd(tmp_path / "mug.pcd", view.points)
    png = tmp_path / "mug.png"
    args = ["see", str(tmp_path / "mug.pcd"), "--model", model, "--kb", kb, "--png", str(png)]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    assert res.output.startswith("mug: it has a ")
    assert png.read_bytes().startswith(b"\x89PNG") and png.stat().st_size > 5000
    assert "surface normals: estimated" in res.output
    whole = generate_complete(["mug"], per_category=1, samples=1, seed=0)[0]
    write_ply(tmp_path / "whole.ply", whole.points, normals=whole.normals)
    answer = tmp_path / "whole.json"
    res = runner.invoke(app, ["see", str(tmp_path / "whole.ply"), "--model", model, "--kb", kb,
                              "--json", str(answer)])  # fmt: skip
    assert res.exit_code == 0, res.output
    assert "surface normals: the file's own" in res.output
    doc = json.loads(answer.read_text())
    assert doc["object"] == "whole" and res.output.startswith(doc["text"][:40])
    with KnowledgeBase(kb) as store:
        recorded = {(f["predicate"], f["object"]) for f in store.facts("whole")}
    assert ("recognised_as", doc["category"]) in recorded
    assert {("has_part", p["part"]) for p in doc["parts"]} <= recorded
    assert doc["instance"]["like"] == doc["explanation"]["instance"]["like"]
    res = runner.invoke(app, [*args[:-1], str(tmp_path / "drawn")])  # no suffix: a PNG
    assert res.exit_code == 0 and "drawn.png" in res.output  # where it went, as written
    assert (tmp_path / "drawn.png").read_bytes().startswith(b"\x89PNG")
    # Bad input: a clear one-line error, exit 2, and nothing written to the KB.
    with KnowledgeBase(kb) as store:
        before = len(store.transactions())
    res = runner.invoke(app, [*args[:-1], str(tmp_path / "parts.txt")])
    assert res.exit_code == 2 and "no image format '.txt'" in " ".join(res.output.split())
    res = runner.invoke(app, [*args[:-2], "--json", str(tmp_path / ("x" * 300 + ".json"))])
    assert res.exit_code == 2 and "File name too" in " ".join(res.output.split())
    second = tmp_path / "second-model"  # a KB holds one part recogniser (its see:aabl)
    res = runner.invoke(
        app,
        ["see-train", "--model", str(second), "--kb", kb]
        + ["--categories", "can", "--per-category", "1", "--views", "1"],
    )
    text = " ".join(res.output.split())
    assert res.exit_code == 2 and f"already holds the part recogniser saved in {model}" in text
    assert not second.exists()
    broken = tmp_path / "broken.ply"
    header, end, _ = (tmp_path / "whole.ply").read_bytes().partition(b"end_header\n")
    broken.write_bytes(header + end)  # the vertices are cut off
    res = runner.invoke(app, ["see", str(broken), "--model", model, "--kb", kb])
    assert res.exit_code == 2
    problem = f"the binary data ends after 0 of the {len(whole.points)} vertices"
    assert f"{broken}: {problem}" in res.output
    few = tmp_path / "few.xyz"
    few.write_text("".join(f"{i} {i % 3} 0\n" for i in range(12)))
    res = runner.invoke(app, ["see", str(few), "--model", model, "--kb", kb])
    assert res.exit_code == 2 and "12 points; a view needs at least 13" in res.output
    mug = str(tmp_path / "mug.pcd")
    res = runner.invoke(app, ["see", mug, "--model", str(tmp_path), "--kb", kb])
    assert res.exit_code == 2 and "holds other files, not a part segmenter" in res.output
    assert "see-train --model" not in res.output  # which would refuse that folder
    local_hdp = tmp_path / "perceive-model"
    local_hdp.mkdir()
    (local_hdp / "descriptor.json").write_text("{}")
    for where, problem in (
        (local_hdp, "holds a Local-HDP model (`seewhy perceive`)"),
        (local_hdp / "descriptor.json", "is a file, not a part recogniser's"),
        (tmp_path / "new", "holds no part segmenter; teach one with"),
    ):
        res = runner.invoke(app, ["see", mug, "--model", str(where), "--kb", kb])
        assert res.exit_code == 2 and problem in " ".join(res.output.split()), res.output
    broken_model = tmp_path / "broken-model"
    shutil.copytree(model, broken_model)
    (broken_model / "parts.json").write_text('{"config": {}}')  # the other entries are missing
    res = runner.invoke(app, ["see", mug, "--model", str(broken_model), "--kb", kb])
    text = " ".join(res.output.split())
    assert res.exit_code == 2 and "broken-model: cannot read the saved model: a file lacks" in text
    other = f"sqlite:///{tmp_path / 'other.db'}"
    res = runner.invoke(app, ["see", mug, "--model", model, "--kb", other])
    assert res.exit_code == 2 and f"no knowledge base at {other}" in res.output
    assert not (tmp_path / "other.db").exists()
    KnowledgeBase(other).close()
    res = runner.invoke(app, ["see", mug, "--model", model, "--kb", other])
    assert res.exit_code == 2 and "no framework 'see:aabl'" in res.output
    assert "seewhy see-train" in res.output and "Traceback" not in res.output
    with KnowledgeBase(kb) as store:
        assert len(store.transactions()) == before
    # a file that cannot be written once the answer is recorded: said so in one line
    res = runner.invoke(app, ["see", mug, "--model", model, "--kb", kb, "--png", "/proc/x.png"])
    assert res.exit_code == 2 and "error: cannot write /proc/x.png" in res.output
    assert "Traceback" not in res.output


def test_see_train_refuses_unknown_categories_and_an_unopenable_kb(tmp_path) -> None:
    runner = CliRunner()
    kb, model = f"sqlite:///{tmp_path / 'kb.db'}", str(tmp_path / "model")
    res = runner.invoke(app, ["see-train", "--model", model, "--kb", kb, "--categories", "mug,ufo"])
    assert res.exit_code == 2 and "no category ufo; known: mug" in " ".join(res.output.split())
    res = runner.invoke(app, ["see-train", "--model", model, "--kb", kb, "--categories", " , "])
    assert res.exit_code == 2 and "no category given" in res.output
    res = runner.invoke(app, ["see-train", "--model", model, "--kb", "bogus://x"])
    assert res.exit_code == 2 and "cannot open the KB bogus://x" in res.output
    assert not (tmp_path / "model").exists()


def test_expert_argument_recognises_a_mug_without_handle_and_retracts(tmp_path) -> None:
    """§6.1: an expert's "some mugs have no handle" fixes a body-only mug; the
    explanation cites it and its author; retracting it restores the old answer."""
    rec = Recogniser()
    for v in generate_dataset(["mug", "cup"], per_category=2, views=1, seed=0):
        rec.teach_view(v)
    mug = generate_dataset(["mug"], per_category=1, views=1, seed=4)[0]
    body = mug.points[np.asarray(mug.part_names)[mug.parts] == "body"]
    with KnowledgeBase(f"sqlite:///{tmp_path / 'kb.db'}") as kb:
        rec.save(tmp_path / "model", kb)
        loaded = Recogniser.load(tmp_path / "model", kb)
        before = loaded.see(body, kb, "o2")
        assert before.category == "cup"  # its body looks like a cup's, and no handle shows
        premises = sorted(f"{k}={v}" for k, v in before.features.items())
        assert premises == ["has_body=like_cup", "like=cup"]
        add_expert_argument(
            kb, "mugs_without_handle", premises, "mug",
            label="some mugs have no handle", actor="alice",
        )  # fmt: skip
        attacked = {r.dst for r in kb.relations(FRAMEWORK) if r.src == "mugs_without_handle"}
        assert attacked == set(premises)  # the learned supporters it overrules
        # Asked again from the KB alone (the cloud is not seen again): the stored parts
        # rebuild the same instance, and the arguments now make it a mug.
        url = f"sqlite:///{tmp_path / 'kb.db'}"
        res = CliRunner().invoke(app, ["why", "o2", "--object", "--kb", url, "--json"])
        assert res.exit_code == 0, res.output
        recalled = json.loads(res.output)
        assert recalled["instance"] == before.features
        assert (recalled["recorded"], recalled["now"]) == ("cup", "mug")
        assert "expert argument 'some mugs have no handle' by alice" in recalled["text"]
        assert "recorded as cup; the KB's arguments have changed since" in recalled["text"]
        after = loaded.see(body, kb, "o2")
        assert after.category == "mug"
        assert "expert argument 'some mugs have no handle' by alice" in after.text
        kb.retract_argument(FRAMEWORK, "mugs_without_handle")
        again = loaded.see(body, kb, "o2")
    assert again.category == "cup"
    assert "expert argument" not in again.text
    res = CliRunner().invoke(app, ["why", "o2", "--object", "--kb", url])
    text = " ".join(res.output.replace("│", " ").split())
    assert res.exit_code == 0 and "why o2 is a cup (parts + AABL" in text, text
    assert "changed since" not in text and "parts recorded: body like a cup" in text


@pytest.mark.parametrize(
    ("extra", "methods"),
    [
        ("", {"parts_aabl", "parts_aabl_local", "local_hdp", "good_nn"}),
        ("--no-extension --voxel 0.05", {"parts_aabl", "local_hdp", "good_nn"}),
    ],
)
def test_occlusion_bench_with_the_model_scale_writes_every_method(
    tmp_path, extra: str, methods: set[str]
) -> None:
    """``bench/occlusion.py --scale model`` end to end on a tiny set: the issue's
    JSON keys (without the extension when it is skipped), accuracies in [0, 1],
    every held-out cloud counted once per test set, and the protocol recorded;
    the error counts, the split by visible parts and the confusion PNG agree
    with the per-cloud predictions."""
    out = tmp_path / "occ.json"
    bench = Path(__file__).resolve().parents[2] / "bench" / "occlusion.py"
    args = f"--folds 2 --per-category 2 --views 1 --categories mug,cup --clouds complete {extra}"
    cmd = [sys.executable, str(bench), "--json", str(out), *args.split(), "--scale", "model"]
    subprocess.run([*cmd, "--plots", str(tmp_path / "png")], check=True, capture_output=True)
    result = json.loads(out.read_text())
    for key in ("complete", "occluded"):
        assert set(result[key]) == methods
        assert all(0.0 <= a <= 1.0 for a in result[key].values())
        assert sum(f[key]["n"] for f in result["per_fold"]) == 4
        clouds = [c for f in result["per_fold"] for c in f[key]["clouds"]]
        for m in methods:
            misses = sum(c["predicted"][m] != c["category"] for c in clouds)
            assert sum(result["confusions"][key][m].values()) == misses
            assert all(" → " in pair for pair in result["confusions"][key][m])
    cut = [c for f in result["per_fold"] for c in f["occluded"]["clouds"]]
    assert all(set(c["part_shares"]) <= {"body", "handle"} for c in cut)
    assert all(0.0 <= s <= 1.0 for c in cut for s in c["part_shares"].values())
    assert sum(g["n"] for g in result["by_visibility"].values()) == 4
    assert (tmp_path / "png" / "occlusion_confusion.png").stat().st_size > 10_000
    assert result["protocol"]["scale"] == "model"
    assert result["protocol"]["voxel"] == (0.05 if extra else PartConfig.voxel)


def test_occlusion_cut_is_a_proper_rotation_and_the_mask_occlude_keeps() -> None:
    """The normals of a whole model can follow its points through the cut."""
    box = generate_complete(["box"], per_category=1, samples=1, seed=4)[0]
    for seed in range(5):
        rotation, keep = occlusion_cut(box.points, np.random.default_rng(seed))
        np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
        assert np.isclose(np.linalg.det(rotation), 1.0)  # a rotation, not a mirror
        kept = occlude(box.points, np.random.default_rng(seed))
        np.testing.assert_array_equal(kept, (box.points @ rotation)[keep])
        normals = (box.normals @ rotation)[keep]
        # still the outward normals of the (rotated) convex box
        centre = box.points.mean(axis=0) @ rotation
        assert np.mean(np.einsum("ij,ij->i", normals, kept - centre) > 0) > 0.99


def _recognised_scores(model: Path, kb: str, cloud: Path) -> dict[str, float]:
    with KnowledgeBase(kb) as store:
        return Recogniser.load(model, store).see(read_view(cloud).points).scores


def test_see_teach_learns_labelled_files_category_by_category(tmp_path) -> None:
    """§6.4 open-ended through the CLI: ``data synth`` files taught one category per
    command (the layout gives the category and its parts; a PLY with explicit
    options) make the same recogniser as teaching the same clouds in one process."""
    runner = CliRunner()
    syn, model, kb = tmp_path / "syn", tmp_path / "model", f"sqlite:///{tmp_path / 'kb.db'}"
    res = runner.invoke(app, ["data", "synth", "--out", str(syn), "--per-category", "3"]
                        + ["--views", "1"])  # fmt: skip
    assert res.exit_code == 0, res.output
    names = json.loads((syn / "parts.json").read_text())
    mugs = [syn / "mug" / f"00{i}_00.pcd" for i in range(2)]
    res = runner.invoke(app, ["see-teach", str(mugs[0]), "--model", str(syn), "--kb", kb])
    assert res.exit_code == 2, res.output  # data synth's parts.json is not a saved segmenter
    assert "holds other files, not a part segmenter" in " ".join(res.output.split())
    res = runner.invoke(app, ["see-teach", *map(str, mugs), "--model", str(model), "--kb", kb])
    assert res.exit_code == 0, res.output
    said = " ".join(res.output.split())  # the console wraps long paths
    assert "taught mug from 2 clouds" in said and "mug (body, handle)" in said
    held_out = syn / "bottle" / "002_00.pcd"
    mug_only = _recognised_scores(model, kb, held_out)
    bottles = []
    for i in range(2):
        c = read_view(syn / "bottle" / f"00{i}_00.pcd")
        bottles.append(tmp_path / f"bottle{i}.ply")
        write_ply(bottles[-1], c.points, c.labels)
    args = ["see-teach", *map(str, bottles), "--category", "bottle", "--parts"]
    res = runner.invoke(app, [*args, ",".join(names["bottle"]), "--model", str(model), "--kb", kb])
    assert res.exit_code == 0, res.output
    bottle_out = res.output
    knows = " ".join(res.output.split()).split("now knows ")[1].split(" `seewhy kb undo")[0]
    taught_parts = knows.split("bottle (")[-1].rstrip(")").split(", ")
    assert sorted(taught_parts) == sorted(names["bottle"])

    one_process = Recogniser()
    for category, paths in (("mug", mugs), ("bottle", bottles)):
        for path in paths:
            c = read_view(path)
            one_process.teach(c.points, [names[category][i] for i in c.labels], category)
    both = _recognised_scores(model, kb, held_out)
    assert both == one_process.see(read_view(held_out).points).scores
    with KnowledgeBase(kb) as store:
        assert Recogniser.load(model, store).learner.predict_one(
            taught_features(names["mug"], "mug")
        ) == one_process.learner.predict_one(taught_features(names["mug"], "mug"))
        bottle_tx = store.transactions()[-1].txid
    assert f"`seewhy kb undo {bottle_tx}` takes this teach back (segmenter and AABL)" in bottle_out
    # kb undo of the bottle teach takes the segmenter and AABL back to mug alone
    res = runner.invoke(app, ["kb", "undo", str(bottle_tx), "--kb", kb])
    assert res.exit_code == 0, res.output
    assert _recognised_scores(model, kb, held_out) == mug_only
    with KnowledgeBase(kb) as store:
        assert list(Recogniser.load(model, store).known()) == ["mug"]
        again = store.transactions()[-1].txid
    res = runner.invoke(app, ["kb", "undo", str(again), "--kb", kb])
    assert res.exit_code == 0 and _recognised_scores(model, kb, held_out) == both


def test_see_teach_refuses_bad_labels_and_mismatched_models_changing_nothing(tmp_path) -> None:
    runner = CliRunner()
    model, kb = tmp_path / "model", f"sqlite:///{tmp_path / 'kb.db'}"
    view = generate_dataset(["mug"], per_category=1, views=1, seed=0)[0]
    write_pcd(tmp_path / "mug.pcd", view.points, view.parts)
    teach = ["see-teach", str(tmp_path / "mug.pcd"), "--category", "mug"]
    res = runner.invoke(app, [*teach, "--parts", "body,handle", "--model", str(model), "--kb", kb])
    assert res.exit_code == 0, res.output
    saved = {p.name: p.read_bytes() for p in model.iterdir()}
    with KnowledgeBase(kb) as store:
        before = len(store.transactions())
    handle = int(np.flatnonzero(view.parts == 1)[0])
    res = runner.invoke(app, [*teach, "--parts", "body", "--model", str(model), "--kb", kb])
    problem = f"mug.pcd: point {handle} has label 1, which names no part (labels 0–0: body)"
    assert res.exit_code == 2 and problem in " ".join(res.output.split())
    (tmp_path / "plain.xyz").write_text("".join(f"{i} {i % 3} {i % 5}\n" for i in range(40)))
    res = runner.invoke(app, ["see-teach", str(tmp_path / "plain.xyz"), "--category", "mug"]
                        + ["--parts", "body", "--model", str(model), "--kb", kb])  # fmt: skip
    assert res.exit_code == 2 and "no per-point 'label' field" in res.output
    res = runner.invoke(app, ["see-teach", str(tmp_path / "mug.pcd"), "--parts", "body"]
                        + ["--model", str(model), "--kb", kb])  # fmt: skip
    assert res.exit_code == 2 and "give the clouds' category" in " ".join(res.output.split())
    res = runner.invoke(app, [*teach, "--model", str(model), "--kb", kb])  # no --parts
    text = " ".join(res.output.replace("│", " ").split())
    assert res.exit_code == 2 and "Invalid value for --parts: give the part names" in text, text
    (tmp_path / "syn" / "mug").mkdir(parents=True)
    write_pcd(tmp_path / "syn" / "mug" / "a.pcd", view.points, view.parts)
    for listing, problem in (("[1, 2]", "is not a parts listing"), ('{"cup": ["body"]}',
                             "lists no parts of 'mug'")):  # fmt: skip
        (tmp_path / "syn" / "parts.json").write_text(listing)
        res = runner.invoke(app, ["see-teach", str(tmp_path / "syn" / "mug" / "a.pcd")]
                            + ["--model", str(model), "--kb", kb])  # fmt: skip
        text = " ".join(res.output.replace("│", " ").split())
        assert res.exit_code == 2 and problem in text, text
    fresh = tmp_path / "fresh"
    res = runner.invoke(app, [*teach, "--parts", "body,handle", "--model", str(fresh), "--kb", kb])
    text = " ".join(res.output.split())
    assert res.exit_code == 2 and "the KB already holds a part recogniser's AABL" in text
    other = f"sqlite:///{tmp_path / 'other.db'}"
    to_other = [*teach, "--parts", "body,handle", "--model", str(model), "--kb", other]
    res = runner.invoke(app, to_other)  # a mistyped KB of a taught model: none is made
    assert res.exit_code == 2 and "no knowledge base at" in " ".join(res.output.split())
    assert not (tmp_path / "other.db").exists()
    KnowledgeBase(other).close()
    res = runner.invoke(app, to_other)
    assert res.exit_code == 2 and "the KB has no see:aabl" in " ".join(res.output.split())
    res = runner.invoke(app, [*teach, "--parts", "body,body", "--model", str(model), "--kb", kb])
    text = " ".join(res.output.replace("│", " ").split())
    assert res.exit_code == 2 and "body named twice in 'body,body'" in text, text
    assert not fresh.exists()
    assert {p.name: p.read_bytes() for p in model.iterdir()} == saved
    with KnowledgeBase(kb) as store:
        assert len(store.transactions()) == before


def test_see_with_a_segmenter_that_knows_no_category_says_so(tmp_path) -> None:
    """A segmenter whose teaches were all undone, beside an AABL the KB still has."""
    kb = f"sqlite:///{tmp_path / 'kb.db'}"
    with KnowledgeBase(kb) as store:
        Recogniser().save(tmp_path / "model", store)
    view = generate_dataset(["mug"], per_category=1, views=1, seed=0)[0]
    write_pcd(tmp_path / "mug.pcd", view.points)
    res = CliRunner().invoke(
        app, ["see", str(tmp_path / "mug.pcd"), "--model", str(tmp_path / "model"), "--kb", kb]
    )
    text = " ".join(res.output.replace("│", " ").split())
    assert res.exit_code == 2 and "knows no category; teach one with" in text, text
    assert "Traceback" not in res.output
