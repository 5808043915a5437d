from perception.io import read_cloud
from perception.segmentation import mosd_segments, score_segmentation, segment_tabletop


def test_tabletop_segmentation_on_mosd(mosd_dir):
    matched = predicted = objects = 0
    for name in ("learn3", "test45", "test60"):
        cloud = read_cloud(mosd_dir / f"{name}.pcd")
        score = score_segmentation(segment_tabletop(cloud.points), mosd_segments(cloud.labels))
        matched, predicted, objects = (
            matched + score.matched,
            predicted + score.predicted,
            objects + score.objects,
        )
    precision, recall = matched / predicted, matched / objects
    assert precision >= 0.8, precision
    assert recall >= 0.5, recall


def test_score_counts_overlap():
    import numpy as np

    truth = np.array([0, 0, 0, 0, 1, 1, -1, -1])
    pred = np.array([5, 5, 5, -1, 6, 7, 7, -1])
    s = score_segmentation(pred, truth)
    assert (s.matched, s.predicted, s.objects) == (2, 3, 2)  # IoU 3/4 and exactly 1/2
