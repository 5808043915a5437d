import numpy as np
import open3d as o3d

from perception.io import lzf_decompress, read_cloud, read_pcd_fields, write_pcd, write_ply


def test_lzf_literal_and_overlapping_backref():
    # literal "ab" (ctrl 1), then back-reference len 5 (ctrl>>5 = 3 → 3+2), offset 2 → "ababa"
    stream = bytes([1, ord("a"), ord("b"), (3 << 5) | 0, 1])
    assert lzf_decompress(stream, 7) == b"abababa"


def test_lzf_long_backref():
    # literal "xyz", then len 7+3+2 = 12 at offset 3
    stream = bytes([2, *b"xyz", (7 << 5), 3, 2])
    assert lzf_decompress(stream, 15) == b"xyz" * 5


def test_mosd_binary_compressed_matches_open3d_and_keeps_labels(mosd_dir):
    path = mosd_dir / "learn3.pcd"
    cloud = read_cloud(path, drop_invalid=False)
    ref = np.asarray(o3d.io.read_point_cloud(str(path), remove_nan_points=False).points)
    assert cloud.points.shape == ref.shape == (307200, 3)
    assert np.allclose(cloud.points, ref, equal_nan=True)
    assert cloud.shape == (480, 640)
    labels = cloud.labels
    assert set(np.unique(labels)) >= {0, 1, 20, 30}
    # label 0 is exactly the invalid (NaN) points
    assert np.array_equal(labels == 0, ~np.isfinite(cloud.points).all(axis=1))


def test_good_pcd_and_ply_read(good_dir):
    for name in ("bottle.pcd", "coffee_cup.ply"):
        cloud = read_cloud(good_dir / name)
        ref = np.asarray(o3d.io.read_point_cloud(str(good_dir / name)).points)
        assert np.allclose(cloud.points, ref)


def test_write_roundtrip_readable_by_open3d(tmp_path):
    rng = np.random.default_rng(0)
    pts, lab = rng.normal(size=(50, 3)), rng.integers(0, 4, 50)
    for writer, name in ((write_pcd, "a.pcd"), (write_ply, "a.ply")):
        writer(tmp_path / name, pts, lab)
        ref = np.asarray(o3d.io.read_point_cloud(str(tmp_path / name)).points)
        assert np.allclose(ref, pts, atol=1e-6)
    fields, _ = read_pcd_fields(tmp_path / "a.pcd")
    assert np.array_equal(fields["label"], lab)
    assert np.array_equal(read_cloud(tmp_path / "a.pcd").labels, lab)
