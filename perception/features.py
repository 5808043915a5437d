"""The feature layer of thesis §4.3.1: keypoints, normals and spin images of one view,
plus the GOOD global descriptor used by the GOOD peer.

The thesis's voxel size (VS = 0.01–0.04 m) and support length (SL =
0.03–0.15 m, Table 4.1) are for table-top objects 5–30 cm across; the synthetic
categories here span 0.1–1.2 m, so both are set per view as fractions of the
view's extent (:func:`view_extent`). The defaults equal VS = 0.01 m, SL = 0.05 m on
a 20 cm object. ``DescriptorConfig.unit`` replaces the measured extent by a known
length (:func:`perception.keypoints.length_unit`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from perception.good import good_descriptor
from perception.io import Cloud, read_cloud
from perception.io_checks import CloudFormatError
from perception.keypoints import length_unit, surface_normals, voxel_keypoints
from perception.spin_image import spin_images


@dataclass(frozen=True)
class DescriptorConfig:
    """Feature-layer parameters (relative sizes are fractions of the view extent,
    or of ``unit`` when the clouds' scale is known)."""

    voxel: float = 0.05
    support: float = 0.25
    image_width: int = 8
    support_angle_cos: float = 0.0
    normal_k: int = 12
    good_bins: int = 15
    unit: float | None = None


def read_view(path: str | Path, config: DescriptorConfig = DescriptorConfig()) -> Cloud:
    """:func:`perception.io.read_cloud`, refusing a cloud too small to describe: each
    point's normal is fitted to its ``config.normal_k`` nearest neighbours, so a
    view needs at least ``normal_k + 1`` points, and they must not all lie at one
    place, which has no extent to size the descriptors by (:class:`CloudFormatError`)."""
    cloud = read_cloud(path)
    if len(cloud) <= config.normal_k:
        need = config.normal_k + 1
        raise CloudFormatError(path, f"{len(cloud)} points; a view needs at least {need}")
    if not np.ptp(cloud.points, axis=0).any():
        raise CloudFormatError(path, f"all {len(cloud)} points are at one place")
    return cloud


def view_spin_images(
    points: np.ndarray,
    config: DescriptorConfig = DescriptorConfig(),
    normals: np.ndarray | None = None,
) -> np.ndarray:
    """Spin images at the voxel-grid keypoints of one view (§4.3.1), computed on
    the original cloud: array (n_keypoints, (w+1)(2w+1)). ``normals``: the
    cloud's own surface normals (a whole model's), else estimated."""
    return keypoint_spin_images(points, config, normals)[1]


def keypoint_spin_images(
    points: np.ndarray,
    config: DescriptorConfig = DescriptorConfig(),
    normals: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`view_spin_images` with the keypoints they describe: (indices into
    ``points``, spin images), one row each."""
    diag = length_unit(points, config.unit)
    normals = surface_normals(points, normals, config.normal_k)
    keys = voxel_keypoints(points, config.voxel * diag)
    spins = spin_images(
        points,
        normals,
        keys,
        config.support * diag,
        config.image_width,
        config.support_angle_cos,
        tree=cKDTree(points),
    )
    return keys, spins


@dataclass(frozen=True)
class Features:
    """What the learners see of one view: its bag of visual words and its GOOD vector."""

    bow: np.ndarray
    good: np.ndarray


def view_good(points: np.ndarray, config: DescriptorConfig = DescriptorConfig()) -> np.ndarray:
    return good_descriptor(points, config.good_bins)
