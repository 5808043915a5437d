"""Table-top segmentation of a real scene: RANSAC plane removal, then DBSCAN
clustering of what lies above the plane (Open3D), and its evaluation against
mOSD's per-point object labels."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def segment_tabletop(
    points: np.ndarray,
    plane_distance: float = 0.01,
    cluster_eps: float = 0.01,
    min_points: int = 200,
    seed: int = 0,
) -> np.ndarray:
    """Per-point segment id: −1 for the table plane and noise, 0.. for objects.

    The dominant plane (RANSAC, inlier distance ``plane_distance``) is the
    table; the remaining points on the camera's side of it are clustered by
    DBSCAN (``cluster_eps``, 10 neighbours) and clusters under ``min_points``
    are dropped."""
    import open3d as o3d

    o3d.utility.random.seed(seed)
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    (a, b, c, d), inliers = pcd.segment_plane(plane_distance, 3, 500)
    seg = np.full(len(points), -1, dtype=np.int64)
    side = points @ np.array([a, b, c]) + d
    side *= np.sign(d) if d != 0 else 1.0  # positive on the camera's (origin's) side
    rest = np.setdiff1d(np.flatnonzero(side > plane_distance), inliers)
    if len(rest) == 0:
        return seg
    sub = pcd.select_by_index(rest)
    ids = np.asarray(sub.cluster_dbscan(cluster_eps, 10))
    sizes = np.bincount(ids[ids >= 0]) if (ids >= 0).any() else np.zeros(0, dtype=int)
    keep = np.flatnonzero(sizes >= min_points)
    remap = np.full(len(sizes) + 1, -1)
    remap[keep] = np.arange(len(keep))
    seg[rest] = np.where(ids >= 0, remap[ids], -1)
    return seg


def mosd_segments(labels: np.ndarray) -> np.ndarray:
    """mOSD labels → ground-truth segments for model-free segmentation: 0 (invalid)
    and 1–9 (table) → −1; every label ≥ 20 is its own segment (mOSD gives the
    geometrically disjoint parts of an occluded object different labels)."""
    return np.where(labels >= 20, labels, -1)


@dataclass(frozen=True)
class SegmentationScore:
    """Objects recovered with overlap (IoU) ≥ threshold: precision over predicted
    segments, recall over ground-truth objects."""

    precision: float
    recall: float
    matched: int
    predicted: int
    objects: int


def score_segmentation(pred: np.ndarray, truth: np.ndarray, iou: float = 0.5) -> SegmentationScore:
    """One-to-one matches (IoU ≥ ``iou`` makes a match unique) between segments and objects."""
    p_ids, t_ids = np.unique(pred[pred >= 0]), np.unique(truth[truth >= 0])
    matched = 0
    for t in t_ids:
        tm = truth == t
        best = (
            max(((pred == p) & tm).sum() / ((pred == p) | tm).sum() for p in p_ids)
            if len(p_ids)
            else 0.0
        )
        matched += best >= iou
    return SegmentationScore(
        matched / max(len(p_ids), 1),
        matched / max(len(t_ids), 1),
        int(matched),
        len(p_ids),
        len(t_ids),
    )


def evaluate_scenes(paths: list, iou: float = 0.5) -> dict[str, dict[str, float]]:
    """Precision / recall of :func:`segment_tabletop` on labelled mOSD scenes, per
    scene and pooled (``"all"``)."""
    from perception.io import read_cloud

    out: dict[str, dict[str, float]] = {}
    totals = np.zeros(3)
    for path in paths:
        cloud = read_cloud(path)
        s = score_segmentation(segment_tabletop(cloud.points), mosd_segments(cloud.labels), iou)
        out[str(getattr(path, "stem", path))] = {
            "precision": s.precision,
            "recall": s.recall,
            "objects": s.objects,
        }
        totals += (s.matched, s.predicted, s.objects)
    out["all"] = {
        "precision": totals[0] / max(totals[1], 1),
        "recall": totals[0] / max(totals[2], 1),
        "objects": int(totals[2]),
    }
    return out
