"""Spin images (Johnson & Hebert 1999) as PCL's ``SpinImageEstimation`` defines them.

For an oriented point (p, n) and a neighbour q within the support length,
β = n·(q − p) (signed elevation) and α = √(‖q − p‖² − β²) (radial distance).
With image width w the bin size is ``support_length / w``; the image has
(w + 1) × (2w + 1) bins (α rows, β columns offset by w) and each neighbour
spreads bilinear weights over the four bins around (α, β). Neighbours whose
normal makes an angle with n whose cosine is below ``support_angle_cos`` are
skipped. Each image is normalised by its number of contributing neighbours.

The local-to-global variant of thesis §6.4.1 uses a support length large
enough to cover every point of the object (:func:`local_to_global_spin_images`).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from perception.keypoints import length_unit


def _accumulate(
    rows: np.ndarray,
    alpha: np.ndarray,
    beta: np.ndarray,
    n_rows: int,
    support_length: float,
    width: int,
) -> np.ndarray:
    bin_size = support_length / width
    a_f = alpha / bin_size
    b_f = beta / bin_size + width
    a_bin = np.minimum(np.floor(a_f), width - 1)
    b_bin = np.clip(np.floor(b_f), 0, 2 * width - 1)
    a = np.clip(a_f - a_bin, 0.0, 1.0)
    b = np.clip(b_f - b_bin, 0.0, 1.0)
    a_bin, b_bin = a_bin.astype(np.int64), b_bin.astype(np.int64)
    ncol = 2 * width + 1
    size = (width + 1) * ncol
    base = rows * size + a_bin * ncol + b_bin
    flat = np.zeros(n_rows * size)
    for off, wgt in (
        (0, (1 - a) * (1 - b)),
        (ncol, a * (1 - b)),
        (ncol + 1, a * b),
        (1, (1 - a) * b),
    ):
        flat += np.bincount(base + off, weights=wgt, minlength=n_rows * size)
    images = flat.reshape(n_rows, size)
    counts = np.bincount(rows, minlength=n_rows).astype(float)
    return images / np.maximum(counts, 1.0)[:, None]


def spin_images(
    points: np.ndarray,
    normals: np.ndarray,
    keypoints: np.ndarray,
    support_length: float,
    image_width: int = 8,
    support_angle_cos: float = 0.0,
    tree: cKDTree | None = None,
) -> np.ndarray:
    """Spin images ``(len(keypoints), (w+1)(2w+1))`` of the points within
    ``support_length`` of each keypoint (indices into ``points``)."""
    tree = tree if tree is not None else cKDTree(points)
    pairs = cKDTree(points[keypoints]).sparse_distance_matrix(
        tree, support_length, output_type="ndarray"
    )
    rows, cols = pairs["i"].astype(np.int64), pairs["j"].astype(np.int64)
    return _pairs_to_images(
        points, normals, keypoints, rows, cols, support_length, image_width, support_angle_cos
    )


def _pairs_to_images(
    points: np.ndarray,
    normals: np.ndarray,
    keypoints: np.ndarray,
    rows: np.ndarray,
    cols: np.ndarray,
    support_length: float,
    image_width: int,
    support_angle_cos: float,
) -> np.ndarray:
    n_key = normals[keypoints][rows]
    keep = np.einsum("ij,ij->i", n_key, normals[cols]) >= support_angle_cos
    rows, cols, n_key = rows[keep], cols[keep], n_key[keep]
    d = points[cols] - points[keypoints][rows]
    beta = np.einsum("ij,ij->i", d, n_key)
    alpha = np.sqrt(np.maximum(np.einsum("ij,ij->i", d, d) - beta**2, 0.0))
    inside = (alpha <= support_length) & (np.abs(beta) <= support_length)
    return _accumulate(
        rows[inside], alpha[inside], beta[inside], len(keypoints), support_length, image_width
    )


def local_to_global_spin_images(
    points: np.ndarray,
    normals: np.ndarray,
    keypoints: np.ndarray,
    image_width: int = 8,
    support_angle_cos: float = -1.0,
    support: float | None = None,
) -> np.ndarray:
    """Thesis §6.4.1: spin images whose support covers the whole object — by
    default twice the largest distance from the centroid (≥ any pairwise
    distance, and unchanged by rigid motions), so every point falls in every
    keypoint's image; or ``support``, the complete object's extent when it is
    known (a cut object then keeps its bins). All normals are kept by default."""
    support = length_unit(points, support)
    m, n = len(keypoints), len(points)
    rows = np.repeat(np.arange(m), n)
    cols = np.tile(np.arange(n), m)
    return _pairs_to_images(
        points, normals, keypoints, rows, cols, support, image_width, support_angle_cos
    )
