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
frame and bins but gives every point p the weight of Eq. 6.4,
``((1 − d)/l)²`` with ``d = ‖p − p*‖`` the distance in metres to the keypoint
p*, so the histograms locate p* on the object. The equation is used as printed
(d in metres, not d/l); the per-projection normalisation cancels the 1/l².
The pinpoint projections keep the order chosen for the whole object, so all
keypoints of one object share it.
"""

from __future__ import annotations

import numpy as np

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


def _histograms(cell: np.ndarray, weights: np.ndarray, n_bins: int) -> np.ndarray:
    """(K, 3, n*n) weighted projection histograms for K weight vectors (K, N)."""
    out = np.empty((weights.shape[0], 3, n_bins * n_bins))
    for k, (a, b) in enumerate(_PLANES):
        flat = cell[:, a] * n_bins + cell[:, b]
        onehot = np.zeros((len(flat), n_bins * n_bins))
        onehot[np.arange(len(flat)), flat] = 1.0
        out[:, k] = weights @ onehot
    return out


def good_descriptor(points: np.ndarray, n_bins: int = 15) -> np.ndarray:
    """GOOD descriptor, length 3·n² (sums to 3)."""
    cell, _ = _bins(to_frame(points), n_bins)
    hists = _histograms(cell, np.ones((1, len(points))), n_bins)[0]
    hists /= np.maximum(hists.sum(axis=1, keepdims=True), 1e-300)
    return hists[_projection_order(hists)].ravel()


def pinpoint_descriptors(points: np.ndarray, keypoints: np.ndarray, n_bins: int = 5) -> np.ndarray:
    """Thesis Eq. 6.2–6.4: one global-to-local descriptor (length 3·n²) per
    keypoint index, each projection normalised to sum 1."""
    local = to_frame(points)
    cell, length = _bins(local, n_bins)
    order = _projection_order(_histograms(cell, np.ones((1, len(points))), n_bins)[0])
    d = np.linalg.norm(points[None, :, :] - points[keypoints][:, None, :], axis=2)
    weights = ((1.0 - d) / length) ** 2
    hists = _histograms(cell, weights, n_bins)
    hists /= np.maximum(hists.sum(axis=2, keepdims=True), 1e-300)
    return hists[:, order].reshape(len(keypoints), -1)
