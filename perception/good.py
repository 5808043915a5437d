"""GOOD global orthographic object descriptor and the thesis's pinpoint variant.

Kasaei et al. (2016): the object is put in its PCA frame
(:mod:`perception.reference_frame`) and projected orthographically on the
three planes XoY, YoZ, XoZ; each projection is an n × n histogram over a
square of side l (the largest edge of the object's bounding box, centred on
it), binned by thesis Eq. 6.2–6.3 ``r = ⌊(α + l/2) / ((l + ε)/n)⌋``,
``c = ⌊(β + l/2) / ((l + ε)/n)⌋``, and normalised to sum 1. The three
histograms are concatenated in the order GOOD prescribes: the projection with
the largest entropy first, then the remaining two by decreasing variance.

The global-to-local "pinpoint" descriptor of thesis §6.4.2 keeps the same
frame and bins but gives every point p a weight that falls with its distance
``d = ‖p − p*‖`` to the keypoint p*, so the histograms locate p* on the
object. Eq. 6.4 is printed as ``bin = Σ ((1 − d)/l)²``; taken literally it
subtracts a length in metres from the pure number 1, and on table-top objects
(d ≪ 1 m) it gives almost the same weight to every point, so the descriptor
hardly depends on the keypoint at all. We read it as the only dimensionally
consistent form, the distance normalised by the support length l of
Eq. 6.2–6.3: ``w(p) = max(0, 1 − d/l)²`` — weight 1 at the keypoint, falling
to 0 at distance l (the clamp only matters for the few points farther than l
along a bounding-box diagonal, where the unclamped square would rise again).
The pinpoint projections keep the order chosen for the whole object, so all
keypoints of one object share it, and each projection is normalised to sum 1.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from perception.jit import njit
from perception.reference_frame import to_frame

EPS = 1e-6
_PLANES = ((0, 1), (1, 2), (0, 2))  # XoY, YoZ, XoZ


def _bins(local: np.ndarray, n_bins: int) -> tuple[np.ndarray, float]:
    lo, hi = local.min(axis=0), local.max(axis=0)
    centred = local - (lo + hi) / 2
    length = float((hi - lo).max()) or 1.0
    cell = np.floor((centred + length / 2) / ((length + EPS) / n_bins)).astype(np.int64)
    return np.clip(cell, 0, n_bins - 1), length


def _projection_order(hists: np.ndarray) -> np.ndarray:
    p = hists / np.maximum(hists.sum(axis=1, keepdims=True), 1e-300)
    entropy = -np.sum(np.where(p > 0, p * np.log2(np.where(p > 0, p, 1)), 0), axis=1)
    first = int(np.argmax(entropy))
    rest = [i for i in range(3) if i != first]
    variance = p.var(axis=1)
    rest.sort(key=lambda i: -variance[i])
    return np.array([first, *rest])


def _plane_cells(cell: np.ndarray, n_bins: int) -> np.ndarray:
    """(3, N): each point's flat bin index on each projection plane."""
    return np.stack([cell[:, a] * n_bins + cell[:, b] for a, b in _PLANES])


def _counts(cell: np.ndarray, n_bins: int) -> np.ndarray:
    """(3, n*n) point counts of the three projections."""
    return np.stack([np.bincount(f, minlength=n_bins * n_bins) for f in _plane_cells(cell, n_bins)])


@njit(cache=True, parallel=True)
def _pinpoint_histograms(
    points: np.ndarray, keypoints: np.ndarray, flat: np.ndarray, length: float, n_cells: int
) -> np.ndarray:
    """(K, 3, n*n) projection histograms with Eq. 6.4's weights ``max(0, 1 − d/l)²``
    of every point for each keypoint, summed in the points' order. The squared
    distance is summed as ``(x + y) + z``, numpy's order, so the result is bit
    for bit that of the vectorised form it replaced (a K × N × 3 array).
    Keypoints are independent and run on numba's threads, with the same result
    whatever their number."""
    out = np.zeros((len(keypoints), 3, n_cells))
    for i in prange(len(keypoints)):
        kx, ky, kz = points[keypoints[i], 0], points[keypoints[i], 1], points[keypoints[i], 2]
        for j in range(len(points)):
            dx, dy, dz = points[j, 0] - kx, points[j, 1] - ky, points[j, 2] - kz
            w = max(1.0 - np.sqrt((dx * dx + dy * dy) + dz * dz) / length, 0.0)
            w = w * w
            for plane in range(3):
                out[i, plane, flat[plane, j]] += w
    return out


def good_descriptor(points: np.ndarray, n_bins: int = 15) -> np.ndarray:
    """GOOD descriptor, length 3·n² (sums to 3)."""
    cell, _ = _bins(to_frame(points), n_bins)
    hists = _counts(cell, n_bins).astype(float)
    hists /= np.maximum(hists.sum(axis=1, keepdims=True), 1e-300)
    return hists[_projection_order(hists)].ravel()


def pinpoint_descriptors(
    points: np.ndarray,
    keypoints: np.ndarray,
    n_bins: int = 5,
    signs: tuple[float, float] = (1.0, 1.0),
) -> np.ndarray:
    """Thesis Eq. 6.2–6.4: one global-to-local descriptor (length 3·n²) per
    keypoint index, each projection normalised to sum 1; point weights
    ``max(0, 1 − d/l)²`` (Eq. 6.4 with d normalised by l, see the module notes).

    ``signs`` multiplies the frame's X and Y axes (Z = X × Y follows, so the
    frame stays right-handed): the four choices are the four frames PCA cannot
    tell apart, of which GOOD's sign rule picks (1, 1)."""
    local = to_frame(points)
    sx, sy = signs
    local = local * np.array([sx, sy, sx * sy])
    cell, length = _bins(local, n_bins)
    order = _projection_order(_counts(cell, n_bins))
    hists = _pinpoint_histograms(
        np.ascontiguousarray(points, dtype=np.float64),
        np.asarray(keypoints, dtype=np.int64),
        _plane_cells(cell, n_bins),
        length,
        n_bins * n_bins,
    )
    hists /= np.maximum(hists.sum(axis=2, keepdims=True), 1e-300)
    return hists[:, order].reshape(len(keypoints), -1)
