from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from perception.features import DescriptorConfig, view_spin_images
from perception.good import good_descriptor, pinpoint_descriptors
from perception.io import read_cloud
from perception.keypoints import (
    estimate_normals,
    length_unit,
    surface_normals,
    view_extent,
    voxel_keypoints,
)
from perception.reference_frame import pca_frame
from perception.spin_image import local_to_global_spin_images, spin_images

OBJECTS = ("bottle.pcd", "bowl.pcd", "plate.pcd", "vase.pcd")


def _rigid(points, seed):
    rot = Rotation.random(random_state=seed).as_matrix()
    return rot, np.array([0.3, -0.2, 0.5]), points @ rot.T + np.array([0.3, -0.2, 0.5])


def test_voxel_keypoints_nearest_to_centre():
    rng = np.random.default_rng(1)
    pts = rng.uniform(0, 1, (400, 3))
    vs = 0.25
    keys = voxel_keypoints(pts, vs)
    cells = np.floor((pts - pts.min(0)) / vs).astype(int)
    assert len(keys) == len({tuple(c) for c in cells})
    for k in keys:
        same = np.flatnonzero((cells == cells[k]).all(axis=1))
        centre = pts.min(0) + (cells[k] + 0.5) * vs
        dists = np.linalg.norm(pts[same] - centre, axis=1)
        assert np.linalg.norm(pts[k] - centre) <= dists.min() + 1e-12


def test_spin_image_shape_and_bilinear_mass():
    rng = np.random.default_rng(0)
    pts = rng.uniform(-0.05, 0.05, (300, 3))
    pts[:, 2] = 0.0
    normals = np.tile([0.0, 0.0, 1.0], (300, 1))
    img = spin_images(pts, normals, np.arange(5), 0.04, image_width=8)
    assert img.shape == (5, 9 * 17)
    assert np.allclose(img.sum(axis=1), 1.0)  # each neighbour spreads weight 1, normalised
    # a plane seen from its own normal: all mass at β = 0, i.e. columns 8 and 9 of 17
    cols = img.reshape(5, 9, 17).sum(axis=1)
    assert np.allclose(cols[:, [8, 9]].sum(axis=1), 1.0)


@pytest.mark.parametrize("name", OBJECTS)
def test_spin_images_rigid_invariance(good_dir, name):
    pts = read_cloud(good_dir / name).points
    rot, t, moved = _rigid(pts, 3)
    keys = voxel_keypoints(pts, 0.02)
    n1, n2 = estimate_normals(pts), estimate_normals(moved, viewpoint=t)
    # Kinect neighbourhoods along scan lines are nearly degenerate, so a few normals
    # move in the last bits; invariance is asked of almost every keypoint, exactly
    for a, b in (
        (spin_images(pts, n1, keys, 0.05), spin_images(moved, n2, keys, 0.05)),
        (local_to_global_spin_images(pts, n1, keys), local_to_global_spin_images(moved, n2, keys)),
    ):
        same = np.abs(a - b).max(axis=1) < 1e-6
        assert same.mean() >= 0.75
        assert np.abs(a - b).mean() < 1e-3


@pytest.mark.parametrize("name", OBJECTS)
def test_good_rigid_invariance(good_dir, name):
    pts = read_cloud(good_dir / name).points
    _, _, moved = _rigid(pts, 5)
    a, b = good_descriptor(pts), good_descriptor(moved)
    assert a.shape == (3 * 15 * 15,)
    assert np.allclose(a.sum(), 3.0)
    assert np.abs(a - b).sum() < 1e-6


def test_pca_frame_right_handed_and_sign_rule(good_dir):
    pts = read_cloud(good_dir / "vase.pcd").points
    origin, rot = pca_frame(pts)
    assert np.allclose(rot @ rot.T, np.eye(3), atol=1e-9)
    assert np.isclose(np.linalg.det(rot), 1.0)
    local = (pts - origin) @ rot.T
    for axis in (0, 1):  # GOOD: Σ sign(x) x² ≥ 0 after disambiguation
        assert np.sum(np.sign(local[:, axis]) * local[:, axis] ** 2) >= 0


def test_pinpoint_descriptors_locate_keypoints(good_dir):
    pts = read_cloud(good_dir / "bottle.pcd").points
    keys = voxel_keypoints(pts, 0.03)
    d = pinpoint_descriptors(pts, keys, n_bins=5)
    assert d.shape == (len(keys), 75)
    assert np.allclose(d.reshape(len(keys), 3, 25).sum(axis=2), 1.0)
    _, _, moved = _rigid(pts, 9)
    assert np.abs(d - pinpoint_descriptors(moved, keys, n_bins=5)).max() < 1e-6
    # far-apart keypoints get different descriptors
    far = np.argmax(np.linalg.norm(pts[keys] - pts[keys[0]], axis=1))
    assert np.abs(d[0] - d[far]).sum() > 0.05


def test_descriptors_stable_golden(good_dir):
    """Fixed input → fixed output: summary statistics of the plate's descriptors,
    recorded from this implementation (regression guard)."""
    pts = read_cloud(good_dir / "plate.pcd").points
    keys = voxel_keypoints(pts, 0.02)
    spins = spin_images(pts, estimate_normals(pts), keys, 0.05)
    good = good_descriptor(pts)
    got = np.array(
        [len(keys), spins.sum(), (spins**2).sum(), (good**2).sum(), good @ np.arange(675)]
    )
    golden = np.load(good_dir.parents[2] / "tests" / "perception" / "golden_plate.npy")
    assert np.allclose(got, golden, rtol=1e-9)


def test_length_unit_is_the_known_unit_or_the_visible_extent():
    pts = np.random.default_rng(4).normal(size=(200, 3))
    assert length_unit(pts) == view_extent(pts)
    assert length_unit(pts, 0.7) == 0.7
    cfg = DescriptorConfig()
    assert np.array_equal(
        view_spin_images(pts, cfg), view_spin_images(pts, replace(cfg, unit=view_extent(pts)))
    )
    assert not np.array_equal(
        view_spin_images(pts, cfg), view_spin_images(pts, replace(cfg, unit=1.0))
    )


def test_local_to_global_image_with_a_known_support_adds_up_over_its_points():
    """With the support fixed, a keypoint's image (× its point count) is the sum of
    its points' bilinear contributions, so a cut removes only the cut points'
    words; sized by the visible extent, the cut moves every bin as well."""
    rng = np.random.default_rng(5)
    pts = rng.normal(size=(300, 3)) * [0.3, 0.2, 0.1]
    normals = estimate_normals(pts)
    support = view_extent(pts)
    kept = np.flatnonzero(pts[:, 0] >= 0.0)
    cut = np.setdiff1d(np.arange(len(pts)), kept)
    key = kept[:5]

    def summed(idx, keys, s):
        local_keys = np.searchsorted(idx, keys)
        img = local_to_global_spin_images(pts[idx], normals[idx], local_keys, support=s)
        return img * len(idx)

    whole = summed(np.arange(len(pts)), key, support)
    visible = summed(kept, key, support)
    self_only = np.stack([summed(np.array([k]), np.array([k]), support)[0] for k in key])
    removed = np.stack([summed(np.sort(np.append(cut, k)), np.array([k]), support)[0] for k in key])
    assert np.allclose(visible + removed - self_only, whole)
    rescaled = summed(kept, key, None)
    assert not np.allclose(rescaled + removed - self_only, whole)


def test_surface_normals_are_the_clouds_own_else_estimated():
    pts = np.random.default_rng(6).normal(size=(300, 3))
    assert np.array_equal(surface_normals(pts), estimate_normals(pts))
    given = np.tile([0.0, 0.0, 2.0], (300, 1))
    np.testing.assert_allclose(surface_normals(pts, given), given / 2.0)
    with pytest.raises(ValueError, match="shape"):
        surface_normals(pts, given[:10])
    with pytest.raises(ValueError, match="zero length"):
        surface_normals(pts, np.zeros((300, 3)))


def test_pca_normals_fail_on_the_thin_top_of_a_whole_table():
    """Why whole models use their own normals: with 2,048 points a table top is
    about as thick as the point spacing, so PCA neighbourhoods hold both faces and
    many estimated normals lie far off the surface's (a mug's are mostly right)."""
    from perception.synthetic import generate_complete

    def wrong_share(category: str) -> float:
        v = generate_complete([category], per_category=1, samples=1, seed=1)[0]
        cos = np.abs(np.einsum("ij,ij->i", estimate_normals(v.points), v.normals))
        return float(np.mean(cos < np.cos(np.radians(30))))

    assert wrong_share("table") > 0.2 > 0.1 > wrong_share("mug")
