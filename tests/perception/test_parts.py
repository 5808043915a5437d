"""Part segmentation with one online HDP per (category, part), thesis §6.4."""

from __future__ import annotations

import numpy as np
import pytest

from perception.parts import (
    FRAMES,
    PartConfig,
    PartSegmenter,
    mean_iou,
    part_iou,
    point_documents,
    view_miou,
    vocab_size,
)
from perception.synthetic import generate_dataset

CATS = ["mug", "knife"]


@pytest.fixture(scope="module")
def taught() -> PartSegmenter:
    seg = PartSegmenter()
    for v in generate_dataset(CATS, per_category=3, views=1, seed=0):
        seg.teach_view(v)
    return seg


def test_iou_follows_the_shapenet_convention() -> None:
    truth = ["a", "a", "b", "b"]
    pred = ["a", "b", "b", "b"]
    iou = part_iou(truth, pred, ["a", "b", "c"])
    assert iou == pytest.approx({"a": 0.5, "b": 2 / 3, "c": 1.0})
    assert mean_iou(truth, pred, ["a", "b", "c"]) == pytest.approx((0.5 + 2 / 3 + 1) / 3)


def test_point_documents_are_integer_bags_of_every_bin() -> None:
    view = generate_dataset(["mug"], 1, 1, seed=3)[0]
    docs = point_documents(view.points)
    assert docs.counts.shape == (len(docs.keypoints), vocab_size(docs_config := PartConfig()))
    assert docs_config.pinpoint
    assert np.all(docs.counts == np.rint(docs.counts)) and docs.counts.min() >= 0
    spin = (docs_config.image_width + 1) * (2 * docs_config.image_width + 1)
    assert (docs.counts[:, :spin].sum(axis=1) > 0).all()
    assert (docs.counts[:, spin:].sum(axis=1) > 0).all()


def test_segments_unseen_objects_better_than_chance(taught: PartSegmenter) -> None:
    test = generate_dataset(CATS, per_category=2, views=1, seed=1)
    miou = np.mean([view_miou(taught, v) for v in test])
    # All points on the largest part scores about 0.4 on these two categories.
    assert miou > 0.55


def test_open_ended_teaching_leaves_known_parts_alone(taught: PartSegmenter) -> None:
    seg = PartSegmenter()
    for v in generate_dataset(CATS, per_category=1, views=1, seed=0):
        seg.teach_view(v)
    before = {lab: m.lam.copy() for lab, m in seg.models.items()}
    seg.teach_view(generate_dataset(["bottle"], 1, 1, seed=0)[0])
    assert set(seg.labels) - set(before) == {("bottle", p) for p in ("body", "neck", "cap")}
    assert all(np.array_equal(seg.models[lab].lam, lam) for lab, lam in before.items())
    assert sorted(seg.parts_of("bottle")) == ["body", "cap", "neck"]


def test_save_load_segments_identically(taught: PartSegmenter, tmp_path) -> None:
    taught.save(tmp_path)
    again = PartSegmenter.load(tmp_path)
    view = generate_dataset(["mug"], 1, 1, seed=5)[0]
    a, b = taught.segment(view.points), again.segment(view.points)
    assert a.labels == b.labels
    assert np.array_equal(a.point_labels, b.point_labels)


def test_frame_search_documents_cover_the_four_pca_frames() -> None:
    view = generate_dataset(["knife"], 1, 1, seed=2)[0]
    frames = point_documents(view.points, PartConfig(), FRAMES)
    assert len(frames) == 4
    assert np.array_equal(frames[0].counts, point_documents(view.points).counts)
    spin = (PartConfig().image_width + 1) * (2 * PartConfig().image_width + 1)
    for f in frames[1:]:
        assert np.array_equal(f.keypoints, frames[0].keypoints)
        assert np.array_equal(f.counts[:, :spin], frames[0].counts[:, :spin])
        assert not np.array_equal(f.counts[:, spin:], frames[0].counts[:, spin:])


def test_frame_search_recovers_a_knife_seen_in_flipped_frames() -> None:
    # The knife's blade and handle sit at opposite ends of the PCA x axis, whose
    # sign GOOD's rule picks differently between views; searching the frame
    # should segment these held-out views at least as well as the fixed frame.
    train = generate_dataset(["knife"], per_category=3, views=2, seed=1)
    test = generate_dataset(["knife"], per_category=2, views=2, seed=7)
    scores = {}
    for search in (False, True):
        seg = PartSegmenter(PartConfig(frame_search=search))
        for v in train:
            seg.teach_view(v)
        scores[search] = np.mean([view_miou(seg, v) for v in test])
    assert scores[True] >= scores[False] and scores[True] > 0.7


def test_every_taught_keypoint_counts_once_in_its_parts_model() -> None:
    """The default step (``corpus_average``) keeps all of a part's documents: λ − η
    holds exactly the word counts of every keypoint taught to that part, however
    the views split into chunks; the per-chunk schedule ρ = (τ0 + t0)^−κ does not."""
    views = generate_dataset(["table"], per_category=3, views=1, seed=0)
    for average in (True, False):
        seg = PartSegmenter(chunk=16, corpus_average=average)
        totals: dict[str, float] = {}
        for v in views:
            docs = point_documents(v.points, seg.config)
            names = np.array([v.part_names[v.parts[i]] for i in docs.keypoints])
            for part in set(names):
                totals[part] = totals.get(part, 0.0) + docs.counts[names == part].sum()
            seg.teach_view(v)
        for (_, part), model in seg.models.items():
            held = (model.lam - model.eta).sum()
            assert np.isclose(held, totals[part]) == average


def test_alternative_scores_rank_like_the_bound(taught: PartSegmenter) -> None:
    view = generate_dataset(["mug"], 1, 1, seed=5)[0]
    counts = point_documents(view.points, taught.config).counts[:8]
    labels = [lab for lab in taught.labels if lab[0] == "mug"]
    bound = taught.loglik(counts, labels)
    for score in ("predictive", "eq4.3"):
        other = PartSegmenter(taught.config, taught.hdp, score=score)
        other.models, other.documents = taught.models, taught.documents
        ll = other.loglik(counts, labels)
        assert ll.shape == bound.shape and np.all(np.isfinite(ll))
        assert np.mean(ll.argmax(axis=1) == bound.argmax(axis=1)) >= 0.5


def test_local_spin_support_changes_only_the_spin_block(tmp_path) -> None:
    from perception.keypoints import estimate_normals, view_extent
    from perception.spin_image import spin_images

    view = generate_dataset(["mug"], 1, 1, seed=3)[0]
    config = PartConfig(spin_support=0.25)
    whole, local = point_documents(view.points), point_documents(view.points, config)
    assert np.array_equal(whole.keypoints, local.keypoints)
    spin = (config.image_width + 1) * (2 * config.image_width + 1)
    assert np.array_equal(whole.counts[:, spin:], local.counts[:, spin:])
    assert not np.array_equal(whole.counts[:, :spin], local.counts[:, :spin])
    # the local block is the spin image of support 0.25 × the view's extent, all normals
    normals = estimate_normals(view.points, config.normal_k)
    support = 0.25 * view_extent(view.points)
    direct = spin_images(view.points, normals, local.keypoints, support, 8, -1.0)
    assert np.array_equal(local.counts[:, :spin], np.rint(direct * config.quantum))
    seg = PartSegmenter(config)
    seg.teach_view(view)
    seg.save(tmp_path)
    assert PartSegmenter.load(tmp_path).config == config


def test_a_known_unit_sizes_keypoints_and_support_and_scales_with_the_cloud() -> None:
    view = generate_dataset(["mug"], 1, 1, seed=3)[0]
    config = PartConfig(pinpoint=False, unit=0.5)
    base = point_documents(view.points, config)
    doubled = point_documents(2 * view.points, PartConfig(pinpoint=False, unit=1.0))
    assert np.array_equal(base.keypoints, doubled.keypoints)
    assert np.abs(base.counts - doubled.counts).max() <= 1  # rounding of equal images
    measured = point_documents(view.points, PartConfig(pinpoint=False))
    assert len(measured.keypoints) != len(base.keypoints)


def test_a_clouds_own_normals_make_its_spin_images_and_reach_the_models(tmp_path) -> None:
    """point_documents uses given normals instead of the PCA estimate; the
    segmenter's document cache tells the two apart, and teach_view passes a whole
    model's normals on."""
    from perception.spin_image import local_to_global_spin_images
    from perception.synthetic import generate_complete

    view = generate_complete(["mug"], per_category=1, samples=1, seed=2)[0]
    config = PartConfig(pinpoint=False)
    own = point_documents(view.points, config, normals=view.normals)
    estimated = point_documents(view.points, config)
    assert np.array_equal(own.keypoints, estimated.keypoints)
    assert not np.array_equal(own.counts, estimated.counts)
    direct = local_to_global_spin_images(view.points, view.normals, own.keypoints, 8)
    assert np.array_equal(own.counts, np.rint(direct * config.quantum))

    parts = [view.part_names[i] for i in view.parts]
    by_view, with_normals, without = (PartSegmenter(config) for _ in range(3))
    by_view.teach_view(view)
    with_normals.teach(view.points, parts, "mug", view.normals)
    without.teach(view.points, parts, "mug")
    lam = lambda seg: seg.models[("mug", "body")].lam  # noqa: E731
    assert np.array_equal(lam(by_view), lam(with_normals))
    assert not np.array_equal(lam(by_view), lam(without))
    a = by_view.segment(view.points, "mug", view.normals).loglik
    b = by_view.segment(view.points, "mug").loglik
    assert not np.allclose(a, b)
    assert np.array_equal(a, by_view.segment(view.points, "mug", view.normals).loglik)
