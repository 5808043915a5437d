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


def test_normals_are_read_from_pcd_and_ply_when_every_point_has_one(tmp_path):
    rng = np.random.default_rng(3)
    pts = rng.normal(size=(50, 3))
    nrm = rng.normal(size=(50, 3))
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))
    pcd.normals = o3d.utility.Vector3dVector(nrm)
    for suffix in (".pcd", ".ply"):
        path = tmp_path / f"with_normals{suffix}"
        assert o3d.io.write_point_cloud(str(path), pcd)
        cloud = read_cloud(path)
        np.testing.assert_allclose(cloud.points, pts, atol=1e-5)
        np.testing.assert_allclose(cloud.normals, nrm, atol=1e-5)
        assert cloud.subset(np.arange(10)).normals.shape == (10, 3)
    nrm[7] = np.nan
    pcd.normals = o3d.utility.Vector3dVector(nrm)
    path = tmp_path / "one_missing.pcd"
    assert o3d.io.write_point_cloud(str(path), pcd)
    assert read_cloud(path).normals is None
    plain = tmp_path / "plain.pcd"
    write_pcd(plain, pts)
    assert read_cloud(plain).normals is None


def test_written_normals_read_back_with_labels(tmp_path):
    rng = np.random.default_rng(4)
    pts = rng.normal(size=(30, 3))
    nrm = rng.normal(size=(30, 3))
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    labels = rng.integers(0, 3, 30)
    for write, suffix in ((write_pcd, ".pcd"), (write_ply, ".ply")):
        path = tmp_path / f"n{suffix}"
        write(path, pts, labels, nrm)
        cloud = read_cloud(path)
        np.testing.assert_allclose(cloud.normals, nrm, atol=1e-6)
        np.testing.assert_allclose(cloud.points, pts, atol=1e-6)
        if suffix == ".pcd":  # Open3D reads PLY and drops the label
            np.testing.assert_array_equal(cloud.labels, labels)
