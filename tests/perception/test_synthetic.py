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
