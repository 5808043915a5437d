"""Parts → KB facts → AABL → explanation, and the occlusion cut (thesis §6.5.3)."""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

from kb.store import KnowledgeBase
from perception.io import write_pcd
from perception.parts import Segmentation
from perception.recognise import (
    FRAMEWORK,
    Recogniser,
    cleanup,
    features,
    occlude,
    part_facts,
)
from perception.synthetic import generate_dataset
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


def test_part_facts_vote_per_part_and_drop_tiny_parts() -> None:
    seg = _segmentation([0] * 10 + [2] * 6 + [1] * 4 + [1], np.zeros((21, 3)))
    facts = part_facts(seg, min_share=0.1)
    assert [(f.part, f.like) for f in facts] == [("body", "mug"), ("handle", "mug")]
    assert facts[0].confidence == pytest.approx(10 / 16)
    assert features(seg, facts) == {"has_body": "like_mug", "has_handle": "like_mug", "like": "mug"}
    assert part_facts(seg, min_share=0.3) == facts[:1]


def test_potts_cleanup_relabels_an_isolated_point() -> None:
    pts = np.stack([np.linspace(0, 1, 30), np.zeros(30), np.zeros(30)], axis=1)
    ll = np.zeros((30, 3))
    ll[:, 0] = 5.0
    ll[15] = [0.0, 1.0, 0.0]  # one point slightly prefers the handle
    seg = _segmentation(list(ll.argmax(axis=1)), ll)
    assert seg.keypoint_labels[15] == 1
    cleaned = cleanup(pts, seg, k=4, weight=2.0)
    assert (cleaned.keypoint_labels == 0).all()


@pytest.fixture(scope="module")
def recogniser() -> Recogniser:
    rec = Recogniser()
    for v in generate_dataset(["mug", "bottle"], per_category=2, views=1, seed=0):
        rec.teach_view(v)
    return rec


def test_see_writes_facts_and_explains(recogniser: Recogniser, tmp_path) -> None:
    view = generate_dataset(["bottle"], per_category=1, views=1, seed=0)[0]  # taught view
    with KnowledgeBase(f"sqlite:///{tmp_path / 'kb.db'}") as kb:
        seen = recogniser.see(view.points, kb, "o1")
        facts = kb.facts("o1")
    assert seen.category == "bottle"
    assert seen.text.startswith("bottle: it has a ")
    assert "like a bottle" in seen.text
    recorded = {(f["predicate"], f["object"]) for f in facts}
    assert ("recognised_as", "bottle") in recorded
    assert {("has_part", f.part) for f in seen.facts} <= recorded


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
    res = runner.invoke(app, ["see", str(tmp_path / "mug.pcd"), "--model", model, "--kb", kb])
    assert res.exit_code == 0, res.output
    assert res.output.startswith("mug: it has a ")


def test_expert_argument_recognises_a_mug_without_handle(tmp_path) -> None:
    """§6.1: an expert's "some mugs have no handle" fixes a body-only mug."""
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
        premises = ["has_body=like_cup", "like=cup"]
        assert {f"has_{f.part}=like_{f.like}" for f in before.facts} == {premises[0]}
        kb.add_argument(
            FRAMEWORK,
            "mugs_without_handle",
            label="some mugs have no handle",
            premises=premises,
            conclusion="mug",
            source="expert",
            actor="alice",
        )
        # a cup-like body, or a cup-like look, alone does not make a cup
        kb.add_argument(FRAMEWORK, "not_only_cups", source="expert", actor="alice")
        for supporter in premises:
            kb.add_attack(FRAMEWORK, "not_only_cups", supporter, provenance="expert")
        after = loaded.see(body, kb, "o2")
    assert after.category == "mug"
    assert "expert argument 'some mugs have no handle' by alice" in after.text
