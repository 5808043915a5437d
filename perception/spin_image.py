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
from numba import prange
from scipy.spatial import cKDTree

from perception.jit import njit
from perception.keypoints import length_unit


@njit(cache=True, parallel=True)
def _images(
    points: np.ndarray,
    normals: np.ndarray,
    keypoints: np.ndarray,
    starts: np.ndarray,
    ends: np.ndarray,
    cols: np.ndarray,
    support_length: float,
    width: int,
    support_angle_cos: float,
) -> np.ndarray:
    """Keypoint ``i``'s image from the candidate neighbours ``cols[starts[i]:ends[i]]``.

    Each of the four bilinear corners is summed in its own buffer, in the
    neighbours' order, and the four are added at the end; the 3-vector dot
    products are summed as ``(x + z) + y``, numpy's ``einsum`` order. The
    images are therefore bit for bit those of the vectorised numpy form (one
    ``bincount`` per corner) that this kernel replaced, and so are the results
    recorded in ``bench/RESULTS.md``.  Keypoints are independent and run on
    numba's threads; each sums its own neighbours in order, so the images do
    not depend on the number of threads."""
    bin_size = support_length / width
    ncol = 2 * width + 1
    size = (width + 1) * ncol
    out = np.zeros((len(keypoints), size))
    for i in prange(len(keypoints)):
        k = keypoints[i]
        px, py, pz = points[k, 0], points[k, 1], points[k, 2]
        nx, ny, nz = normals[k, 0], normals[k, 1], normals[k, 2]
        corners = np.zeros((4, size))
        count = 0
        for j in range(starts[i], ends[i]):
            c = cols[j]
            if (nx * normals[c, 0] + nz * normals[c, 2]) + ny * normals[c, 1] < support_angle_cos:
                continue
            dx, dy, dz = points[c, 0] - px, points[c, 1] - py, points[c, 2] - pz
            beta = (dx * nx + dz * nz) + dy * ny
            alpha = np.sqrt(max((dx * dx + dz * dz) + dy * dy - beta * beta, 0.0))
            if alpha > support_length or abs(beta) > support_length:
                continue
            a_f = alpha / bin_size
            b_f = beta / bin_size + width
            a_bin = min(np.floor(a_f), width - 1)
            b_bin = min(max(np.floor(b_f), 0), 2 * width - 1)
            a = min(max(a_f - a_bin, 0.0), 1.0)
            b = min(max(b_f - b_bin, 0.0), 1.0)
            base = int(a_bin) * ncol + int(b_bin)
            corners[0, base] += (1 - a) * (1 - b)
            corners[1, base + ncol] += a * (1 - b)
            corners[2, base + ncol + 1] += a * b
            corners[3, base + 1] += (1 - a) * b
            count += 1
        scale = max(count, 1)
        for s in range(size):
            out[i, s] = (((corners[0, s] + corners[1, s]) + corners[2, s]) + corners[3, s]) / scale
    return out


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
    order = np.argsort(pairs["i"], kind="stable")
    rows, cols = pairs["i"][order].astype(np.int64), pairs["j"][order].astype(np.int64)
    bounds = np.searchsorted(rows, np.arange(len(keypoints) + 1))
    return _images(
        *_float_arrays(points, normals),
        np.asarray(keypoints, dtype=np.int64),
        bounds[:-1],
        bounds[1:],
        cols,
        float(support_length),
        int(image_width),
        float(support_angle_cos),
    )


def _float_arrays(points: np.ndarray, normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return (
        np.ascontiguousarray(points, dtype=np.float64),
        np.ascontiguousarray(normals, dtype=np.float64),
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
    return _images(
        *_float_arrays(points, normals),
        np.asarray(keypoints, dtype=np.int64),
        np.zeros(m, dtype=np.int64),
        np.full(m, n, dtype=np.int64),
        np.arange(n, dtype=np.int64),
        float(support),
        int(image_width),
        float(support_angle_cos),
    )
