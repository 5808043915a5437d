import numpy as np
import open3d as o3d
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from perception.io import lzf_decompress, read_cloud, read_pcd_fields, write_pcd, write_ply
from perception.io_checks import CloudFormatError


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
        np.testing.assert_array_equal(cloud.labels, labels)


def test_ply_labels_read_from_ascii_big_endian_and_after_other_elements(tmp_path):
    """Open3D drops a PLY's ``label`` property; the reader takes it from the file itself,
    whatever the format and wherever the vertex element stands."""
    header = "ply\nformat {fmt} 1.0\n{before}element vertex 3\nproperty float x\n"
    header += "property float y\nproperty float z\nproperty uchar label\nend_header\n"
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=float)
    rows = zip(pts, (2, 0, 7), strict=True)
    ascii_body = "".join(f"{x} {y} {z} {lab}\n" for (x, y, z), lab in rows)
    (tmp_path / "a.ply").write_text(header.format(fmt="ascii", before="") + ascii_body)
    np.testing.assert_array_equal(read_cloud(tmp_path / "a.ply").labels, [2, 0, 7])
    rec = np.zeros(3, dtype=[("x", ">f4"), ("y", ">f4"), ("z", ">f4"), ("label", "u1")])
    for i, c in enumerate("xyz"):
        rec[c] = pts[:, i]
    rec["label"] = (5, 4, 3)
    before = "element camera 1\nproperty float fx\n"
    text = header.format(fmt="binary_big_endian", before=before).encode()
    (tmp_path / "b.ply").write_bytes(text + np.array([1.5], ">f4").tobytes() + rec.tobytes())
    cloud = read_cloud(tmp_path / "b.ply")
    np.testing.assert_allclose(cloud.points, pts)
    np.testing.assert_array_equal(cloud.labels, [5, 4, 3])
    write_ply(tmp_path / "c.ply", pts)
    assert read_cloud(tmp_path / "c.ply").labels is None


ASCII_PCD = (
    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n"
)
ASCII_PLY = (
    "ply\nformat ascii 1.0\nelement vertex 2\n"
    "property float x\nproperty float y\nproperty float z\nend_header\n"
)


@pytest.mark.parametrize(
    ("name", "text", "where", "problem"),
    [
        ("a.pcd", "garbage\n", ":1", "'garbage' is not a PCD header line"),
        ("a.pcd", "VERSION 0.7\nFIELDS x y z\n", "", "the header ends without a DATA line"),
        ("a.pcd", ASCII_PCD.replace("SIZE 4 4 4", "SIZE 4 4"), ":3", "3 FIELDS but 2 SIZE"),
        ("a.pcd", ASCII_PCD.replace("TYPE F F F", "TYPE F F Q"), ":4", "field 'z': TYPE Q"),
        ("a.pcd", ASCII_PCD.replace("WIDTH 2", "WIDTH two"), ":5", "WIDTH must be integers"),
        ("a.pcd", ASCII_PCD.replace("POINTS 2", "POINTS 3"), ":7", "not WIDTH × HEIGHT = 2"),
        (
            "a.pcd",
            ASCII_PCD.replace("WIDTH 2\nHEIGHT 1", "WIDTH -2\nHEIGHT -1"),
            ":5",
            "WIDTH must not be negative: -2",
        ),  # fmt: skip
        (
            "a.pcd",
            ASCII_PCD.replace("TYPE F F F", "TYPE F F F\nCOUNT 1 -1 1"),
            ":5",
            "COUNT must not be negative",
        ),  # fmt: skip
        ("a.pcd", ASCII_PCD.replace("DATA ascii", "DATA zipped"), ":8", "unknown PCD DATA kind"),
        ("a.pcd", ASCII_PCD + "1 2 3\n4 5\n", ":10", "expected 3 numbers, found 2"),
        ("a.pcd", ASCII_PCD + "1 2 3\n4 x 6\n", ":10", "'x' is not a number"),
        ("a.pcd", ASCII_PCD + "1 2 3\n", ":10", "the data ends after 1 of the 2 points"),
        ("a.pcd", ASCII_PCD.replace("x y z", "a b c") + "1 2 3\n4 5 6\n", "", "no x, y, z field"),
        ("a.pcd", ASCII_PCD + "nan nan nan\nnan 1 2\n", "", "no point has finite coordinates"),
        ("a.ply", "PLY\n", ":1", "not a PLY file"),
        ("a.ply", ASCII_PLY.replace("ascii", "ebcdic"), ":2", "unknown PLY format 'ebcdic 1.0'"),
        ("a.ply", ASCII_PLY.replace("vertex 2", "vertex two"), ":3", "'element NAME COUNT'"),
        ("a.ply", ASCII_PLY.replace("float z", "float w"), ":3", "the vertices lack z"),
        ("a.ply", ASCII_PLY.replace("end_header\n", ""), "", "no 'end_header' line"),
        ("a.ply", ASCII_PLY + "1 2 3\n4 5\n", ":9", "expected 3 numbers, found 2"),
        ("a.ply", ASCII_PLY + "1 2 3\n4 five 6\n", ":9", "'five' is not a number"),
        ("a.ply", ASCII_PLY + "1 2 3\n", ":9", "the data ends after 1 of the 2 vertices"),
        ("a.xyz", "1 2 3\n4 5\n", ":2", "expected at least 3 numbers, found 2"),
        ("a.xyz", "", "", "the file holds no points"),
        ("a.obj", "v 1 2 3\n", "", "unknown point-cloud suffix '.obj'"),
    ],
)
def test_malformed_clouds_are_refused_naming_file_and_line(tmp_path, name, text, where, problem):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(CloudFormatError) as caught:
        read_cloud(path)
    message = str(caught.value)
    assert message.startswith(f"{path}{where}: "), message
    assert problem in message


def test_a_valid_ascii_pcd_and_ply_read_as_written(tmp_path):
    (tmp_path / "a.pcd").write_text(ASCII_PCD + "1 2 3\n4 5 6\n")
    (tmp_path / "a.ply").write_text(ASCII_PLY + "1 2 3\n\n4 5 6\n")
    for name in ("a.pcd", "a.ply"):
        assert read_cloud(tmp_path / name).points.tolist() == [[1, 2, 3], [4, 5, 6]]


@settings(
    max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    n=st.integers(1, 40),
    cut=st.floats(0, 1, exclude_max=True),
    kind=st.sampled_from(["pcd", "ply"]),
    with_normals=st.booleans(),
)
def test_a_truncated_binary_cloud_is_refused_never_half_read(tmp_path, n, cut, kind, with_normals):
    """Cut a valid binary file anywhere: reading it raises, it never returns fewer points."""
    rng = np.random.default_rng(n)
    points = rng.random((n, 3))
    normals = rng.normal(size=(n, 3)) if with_normals else None
    path = tmp_path / f"c.{kind}"
    (write_pcd if kind == "pcd" else write_ply)(path, points, normals=normals)
    assert len(read_cloud(path)) == n
    raw = path.read_bytes()
    path.write_bytes(raw[: int(cut * len(raw))])
    with pytest.raises(CloudFormatError, match=str(path)):
        read_cloud(path)
