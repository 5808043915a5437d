"""The global-to-local pinpoint descriptor, thesis Eq. 6.2–6.4, read as
w(p) = max(0, 1 − d/l)² (d normalised by the support length l)."""

from __future__ import annotations

import numpy as np

from perception.good import _PLANES, _bins, _counts, _projection_order, pinpoint_descriptors
from perception.reference_frame import to_frame

N_BINS = 6


def _box_cloud(seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(size=(4000, 3)) * [0.3, 0.18, 0.09]  # a 30 cm object, d ≪ 1 m


def _central_keypoints(points: np.ndarray, count: int) -> np.ndarray:
    """Points lying near the centre of their bin on all three axes."""
    local = to_frame(points)
    lo, hi = local.min(axis=0), local.max(axis=0)
    length = float((hi - lo).max())
    frac = ((local - (lo + hi) / 2 + length / 2) / (length / N_BINS)) % 1.0
    central = np.flatnonzero(np.all(np.abs(frac - 0.5) < 0.2, axis=1))
    return central[:: max(1, len(central) // count)][:count]


def test_keypoint_bin_gets_the_largest_weight_per_point() -> None:
    pts = _box_cloud()
    keys = _central_keypoints(pts, 30)
    cell, _ = _bins(to_frame(pts), N_BINS)
    counts = _counts(cell, N_BINS)
    order = _projection_order(counts)
    desc = pinpoint_descriptors(pts, keys, N_BINS).reshape(len(keys), 3, N_BINS * N_BINS)
    contrast = []
    for j, k in enumerate(keys):
        for slot, plane in enumerate(order):
            a, b = _PLANES[plane]
            occupied = counts[plane] > 0
            mean_w = np.where(occupied, desc[j, slot] / np.maximum(counts[plane], 1), -1.0)
            own = cell[k, a] * N_BINS + cell[k, b]
            assert mean_w.argmax() == own
            contrast.append(mean_w[own] / mean_w[occupied].min())
    # Weight 1 at the keypoint falling to 0 at distance l: a strong contrast
    # (≈ 6 here; Eq. 6.4 taken literally, ((1 − d)/l)² with d in metres, ≈ 1.4).
    assert np.median(contrast) > 4


def test_distant_keypoints_get_different_descriptors() -> None:
    pts = _box_cloud(1)
    keys = _central_keypoints(pts, 30)
    desc = pinpoint_descriptors(pts, keys, N_BINS)
    assert np.allclose(desc.reshape(len(keys), 3, -1).sum(axis=2), 1.0)
    far = np.argmax(np.linalg.norm(pts[keys] - pts[keys[0]], axis=1))
    # Each projection sums to 1, so the L1 distance is at most 6; the literal
    # reading of Eq. 6.4 gives ≈ 0.7 for such a pair.
    assert np.abs(desc[0] - desc[far]).sum() > 2.0


def test_weights_vanish_beyond_the_support_length() -> None:
    # Tight clusters at the corners of a 50 × 30 cm rectangle: the opposite
    # corner is farther from the keypoint than the support length l (the
    # largest edge of the bounding box), so its bins get no weight at all (the
    # clamp of max(0, 1 − d/l)²), and the keypoint's own bins most of it.
    rng = np.random.default_rng(2)
    blob = rng.normal(size=(300, 3)) * [0.01, 0.01, 0.004]
    corners = [[0, 0, 0], [0.5, 0, 0], [0, 0.3, 0], [0.5, 0.3, 0]]
    pts = np.concatenate([blob + c for c in corners])
    own, far = slice(0, 300), slice(900, 1200)
    cell, length = _bins(to_frame(pts), N_BINS)
    assert np.linalg.norm(pts[far].mean(axis=0) - pts[own].mean(axis=0)) > length
    counts = _counts(cell, N_BINS)
    order = _projection_order(counts)
    desc = pinpoint_descriptors(pts, np.array([0]), N_BINS).reshape(3, -1)
    checked = 0
    for slot, (a, b) in enumerate(_PLANES[p] for p in order):
        flat = cell[:, a] * N_BINS + cell[:, b]
        far_only = np.setdiff1d(flat[far], flat[:900])
        if far_only.size:
            assert np.all(desc[slot, far_only] == 0.0)
            checked += 1
        own_only = np.setdiff1d(flat[own], flat[300:])
        if own_only.size:
            assert desc[slot, own_only].sum() > 0.8
    assert checked >= 1
