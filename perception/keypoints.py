"""Voxel-grid keypoints (thesis §4.3.1, §6.4.1) and surface normals."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def view_extent(points: np.ndarray) -> float:
    """Twice the largest distance from the centroid: the view's size, unchanged by
    rigid motions (the unit of the relative voxel size and support length)."""
    return 2.0 * float(np.linalg.norm(points - points.mean(axis=0), axis=1).max()) or 1.0


def length_unit(points: np.ndarray, unit: float | None = None) -> float:
    """The length that relative sizes (voxel, support) are fractions of: ``unit``
    when the cloud's scale is known — e.g. a model normalised before it was cut
    (§6.5.3.1 cuts ShapeNet models, which are normalised as complete objects) —
    else the visible cloud's :func:`view_extent`, which a cut changes too."""
    return view_extent(points) if unit is None else float(unit)


def voxel_keypoints(points: np.ndarray, voxel_size: float) -> np.ndarray:
    """Indices of keypoints: for every occupied voxel of a grid of edge
    ``voxel_size`` (anchored at the cloud's minimum corner, as PCL's VoxelGrid),
    the point nearest to the voxel centre (§4.3.1: "the nearest point to each
    voxel center is selected as a key point"). Sorted by voxel."""
    origin = points.min(axis=0)
    cell = np.floor((points - origin) / voxel_size).astype(np.int64)
    centre = origin + (cell + 0.5) * voxel_size
    dist = np.einsum("ij,ij->i", points - centre, points - centre)
    dims = cell.max(axis=0) + 1
    key = np.ravel_multi_index(cell.T, dims)
    order = np.lexsort((dist, key))
    first = np.ones(len(order), dtype=bool)
    first[1:] = key[order][1:] != key[order][:-1]
    return order[first]


def estimate_normals(
    points: np.ndarray, k: int = 12, viewpoint: np.ndarray | None = None
) -> np.ndarray:
    """Unit normals by PCA of the ``k`` nearest neighbours (smallest-eigenvalue
    eigenvector of the neighbourhood covariance), flipped to face ``viewpoint``
    (the sensor origin by default, as PCL's ``flipNormalTowardsViewpoint``)."""
    k = min(k, len(points))
    _, nn = cKDTree(points).query(points, k=k)
    nbr = points[nn]
    nbr = nbr - nbr.mean(axis=1, keepdims=True)
    cov = np.einsum("nki,nkj->nij", nbr, nbr)
    _, vecs = np.linalg.eigh(cov)
    normals = vecs[:, :, 0]
    vp = np.zeros(3) if viewpoint is None else viewpoint
    flip = np.einsum("ij,ij->i", normals, vp - points) < 0
    normals[flip] *= -1
    return normals


def surface_normals(
    points: np.ndarray, normals: np.ndarray | None = None, k: int = 12
) -> np.ndarray:
    """The cloud's own unit normals when it has them, else :func:`estimate_normals`.

    A model sampled from a mesh carries the mesh's normals — the thesis samples
    its clouds from meshes (§4.4.2: ball-pivoting meshes of the Washington
    views; §6.5: ShapeNet models) — while a depth camera's view has none. On a
    whole model of 2,048 points the PCA estimate fails where a part is about
    as thin as the point spacing (a table top, a chair's back: both faces fall
    in one neighbourhood), so known normals are used as they are (outward, not
    re-flipped)."""
    if normals is None:
        return estimate_normals(points, k)
    normals = np.asarray(normals, dtype=float)
    if normals.shape != points.shape:
        raise ValueError(f"normals have shape {normals.shape}, the points {points.shape}")
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    if not np.all(length > 0):
        raise ValueError(f"{int(np.sum(length == 0))} normals have zero length")
    return normals / length
