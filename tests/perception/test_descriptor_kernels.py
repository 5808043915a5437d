"""The compiled spin-image and pinpoint kernels against their definitions,
written out per point pair in plain Python (the oracle), on random clouds."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from perception.good import _PLANES, _bins, _counts, _projection_order, pinpoint_descriptors
from perception.reference_frame import to_frame
from perception.spin_image import local_to_global_spin_images, spin_images


def _cloud(seed: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(n, 3)) * [0.3, 0.2, 0.1]
    normals = rng.normal(size=(n, 3))
    return points, normals / np.linalg.norm(normals, axis=1, keepdims=True)


def _spin_oracle(points, normals, keys, support, width, cos, ball):
    """PCL's spin image of each keypoint: α, β per neighbour, bilinear weights
    over the four bins around (α/bin, β/bin + w), divided by the neighbours used."""
    size = support / width
    out = np.zeros((len(keys), (width + 1) * (2 * width + 1)))
    for i, k in enumerate(keys):
        img, used = np.zeros((width + 1, 2 * width + 1)), 0
        for q in range(len(points)):
            d = points[q] - points[k]
            if ball and np.linalg.norm(d) > support:
                continue
            if float(normals[k] @ normals[q]) < cos:
                continue
            beta = float(d @ normals[k])
            alpha = float(np.sqrt(max(d @ d - beta * beta, 0.0)))
            if alpha > support or abs(beta) > support:
                continue
            a_f, b_f = alpha / size, beta / size + width
            row, col = (
                min(int(np.floor(a_f)), width - 1),
                min(max(int(np.floor(b_f)), 0), 2 * width - 1),
            )
            a, b = min(max(a_f - row, 0.0), 1.0), min(max(b_f - col, 0.0), 1.0)
            img[row, col] += (1 - a) * (1 - b)
            img[row + 1, col] += a * (1 - b)
            img[row + 1, col + 1] += a * b
            img[row, col + 1] += (1 - a) * b
            used += 1
        out[i] = img.ravel() / max(used, 1)
    return out


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    n=st.integers(2, 60),
    width=st.integers(2, 9),
    support=st.floats(0.05, 1.5),
    cos=st.sampled_from([-1.0, 0.0, 0.5]),
)
def test_spin_images_match_the_per_pair_definition(seed, n, width, support, cos):
    points, normals = _cloud(seed, n)
    keys = np.unique(np.random.default_rng(seed).integers(0, n, size=min(n, 7)))
    local = spin_images(points, normals, keys, support, width, cos)
    assert np.allclose(
        local, _spin_oracle(points, normals, keys, support, width, cos, True), atol=1e-12
    )
    whole = local_to_global_spin_images(points, normals, keys, width, cos, support)
    assert np.allclose(
        whole, _spin_oracle(points, normals, keys, support, width, cos, False), atol=1e-12
    )


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(4, 80), n_bins=st.integers(2, 7))
def test_pinpoint_descriptors_match_eq_6_4_per_point(seed, n, n_bins):
    points, _ = _cloud(seed, n)
    keys = np.unique(np.random.default_rng(seed + 1).integers(0, n, size=5))
    cell, length = _bins(to_frame(points), n_bins)
    order = _projection_order(_counts(cell, n_bins))
    expected = np.zeros((len(keys), 3, n_bins * n_bins))
    for i, k in enumerate(keys):
        for p in range(n):
            weight = max(0.0, 1.0 - float(np.linalg.norm(points[p] - points[k])) / length) ** 2
            for slot, plane in enumerate(order):
                a, b = _PLANES[plane]
                expected[i, slot, cell[p, a] * n_bins + cell[p, b]] += weight
    expected /= expected.sum(axis=2, keepdims=True)
    got = pinpoint_descriptors(points, keys, n_bins).reshape(len(keys), 3, -1)
    assert np.allclose(got, expected, atol=1e-12)
