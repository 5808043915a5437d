"""The Local-LDA part peer (thesis Table 6.3a): same documents, fixed-topic LDA models."""

from __future__ import annotations

import numpy as np

from perception.lda import OnlineLDA
from perception.part_peers import LocalLDAParts
from perception.parts import PartSegmenter, mean_iou, point_documents, view_miou
from perception.synthetic import generate_dataset

CATS = ["mug", "knife"]


def test_local_lda_parts_learns_one_fixed_topic_model_per_part() -> None:
    taught = generate_dataset(CATS, per_category=3, views=1, seed=0)
    peer = LocalLDAParts(topics=4)
    for v in taught:
        peer.teach_view(v)
    assert set(peer.labels) == {
        ("mug", "body"),
        ("mug", "handle"),
        ("knife", "blade"),
        ("knife", "handle"),
    }
    assert all(isinstance(m, OnlineLDA) and m.K == 4 for m in peer.models.values())
    # every taught keypoint is one document of its part's model
    keypoints = sum(len(point_documents(v.points, peer.config).keypoints) for v in taught)
    assert sum(peer.documents.values()) == keypoints

    test = generate_dataset(CATS, per_category=2, views=1, seed=1)
    scores = [view_miou(peer, v) for v in test]
    # labelling every point with the view's largest part: the trivial baseline
    trivial = []
    for v in test:
        truth = [v.part_names[i] for i in v.parts]
        biggest = max(set(truth), key=truth.count)
        trivial.append(mean_iou(truth, [biggest] * len(truth), v.part_names))
    assert np.mean(scores) > np.mean(trivial) + 0.1


def test_local_lda_parts_scores_differ_from_the_hdp_segmenter() -> None:
    taught = generate_dataset(["mug"], per_category=2, views=1, seed=0)
    lda, hdp = LocalLDAParts(), PartSegmenter()
    for v in taught:
        lda.teach_view(v)
        hdp.teach_view(v)
    view = generate_dataset(["mug"], per_category=1, views=1, seed=4)[0]
    a, b = lda.segment(view.points, "mug"), hdp.segment(view.points, "mug")
    assert a.loglik.shape == b.loglik.shape == (len(a.keypoints), 2)
    assert not np.allclose(a.loglik, b.loglik)
