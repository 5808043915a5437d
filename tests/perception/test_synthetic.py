import numpy as np

from perception.synthetic import CATEGORIES, generate_dataset


def test_categories_parts_and_determinism():
    assert len(CATEGORIES) >= 12
    a = generate_dataset(per_category=1, views=2, seed=4)
    b = generate_dataset(per_category=1, views=2, seed=4)
    assert len(a) == 2 * len(CATEGORIES)
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x.points, y.points) and np.array_equal(x.parts, y.parts)
    multi = {v.category for v in a if len(v.part_names) > 1}
    assert {"mug", "bottle", "table", "chair", "lamp", "knife", "hammer", "spoon"} <= multi
    for v in a:
        assert 500 < len(v.points) < 4000
        assert v.parts.min() >= 0 and v.parts.max() < len(v.part_names)
        assert v.points[:, 2].min() > 0.3  # in front of the camera, metric scale


def test_views_differ_and_seed_matters():
    a = generate_dataset(["mug"], per_category=1, views=2, seed=0)
    c = generate_dataset(["mug"], per_category=1, views=1, seed=1)
    assert len(a[0].points) != len(a[1].points) or not np.allclose(a[0].points, a[1].points)
    assert not np.array_equal(a[0].points[:10], c[0].points[:10])


def test_metric_sizes_by_category():
    views = generate_dataset(["table", "spoon"], per_category=2, views=1, seed=0)
    size = {v.category: np.ptp(v.points, axis=0).max() for v in views}
    assert size["table"] > 0.5 > 0.2 > size["spoon"]


def test_complete_clouds_cover_the_whole_surface_evenly():
    from scipy.spatial import cKDTree

    from perception.synthetic import build_object, generate_complete

    views = generate_complete(["mug", "table"], per_category=2, samples=2, seed=3)
    assert [(v.category, v.instance, v.view) for v in views][:3] == [
        ("mug", 0, 0),
        ("mug", 0, 1),
        ("mug", 1, 0),
    ]
    again = generate_complete(["mug", "table"], per_category=2, samples=2, seed=3)
    assert all(np.array_equal(a.points, b.points) for a, b in zip(views, again, strict=True))
    for v in views:
        assert 1500 < len(v.points) <= 2048
        assert np.allclose(v.points.mean(axis=0), 0.0, atol=1e-9)
        # every part of the model is present (a whole model, not a view)
        assert set(np.unique(v.parts)) == set(range(len(v.part_names)))
    mug = views[0]
    # the same instance as generate_dataset's: same part names and metric size
    pts, _, _, names = build_object(
        "mug", np.random.default_rng([3, int.from_bytes(b"mug".ljust(8, b"\0"), "little"), 0])
    )
    assert names == mug.part_names
    assert np.isclose(np.ptp(pts, axis=0).max(), np.ptp(mug.points, axis=0).max(), rtol=0.05)
    # even density: nearest-neighbour spacing varies little over the surface
    d, _ = cKDTree(mug.points).query(mug.points, k=2)
    spacing = d[:, 1]
    assert np.percentile(spacing, 90) < 3 * np.median(spacing)


def test_complete_clouds_carry_their_surfaces_outward_unit_normals():
    """Whole models keep the normals of the surfaces they are sampled from; on
    convex models (box, can) every normal points away from the centroid.
    Camera views, like a depth sensor's, carry none."""
    from perception.synthetic import generate_complete

    for v in generate_complete(["box", "can"], per_category=2, samples=1, seed=5):
        assert v.normals is not None and v.normals.shape == v.points.shape
        np.testing.assert_allclose(np.linalg.norm(v.normals, axis=1), 1.0, atol=1e-12)
        outward = np.einsum("ij,ij->i", v.normals, v.points - v.points.mean(axis=0))
        assert np.mean(outward > 0) > 0.99
    assert all(v.normals is None for v in generate_dataset(["box"], per_category=1, views=1))
