"""Object reference frame by PCA with GOOD's sign disambiguation.

Kasaei et al., "GOOD: A global orthographic object descriptor for 3D object
recognition and manipulation" (2016), §III-A; thesis §4.5 and §6.4.2: the
eigenvectors of the covariance in descending eigenvalue order give X = v1,
Y = v2 and Z = v1 × v2; each of X, Y is flipped so that the sign
``s = sign(Σ_i sign(x_i) x_i²)`` of the projected points is positive.
"""

from __future__ import annotations

import numpy as np


def _disambiguate(coords: np.ndarray) -> float:
    s = float(np.sum(np.sign(coords) * coords**2))
    return -1.0 if s < 0 else 1.0


def pca_frame(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(origin, R)``: the centroid and a right-handed rotation whose rows are
    the X, Y, Z axes of the object frame; local coordinates are ``(p - origin) @ R.T``."""
    origin = points.mean(axis=0)
    centred = points - origin
    _, vecs = np.linalg.eigh(centred.T @ centred / max(len(points), 1))
    x, y = vecs[:, 2], vecs[:, 1]
    x = x * _disambiguate(centred @ x)
    y = y * _disambiguate(centred @ y)
    return origin, np.stack([x, y, np.cross(x, y)])


def to_frame(points: np.ndarray) -> np.ndarray:
    """The points in their own PCA frame (:func:`pca_frame`)."""
    origin, rot = pca_frame(points)
    return (points - origin) @ rot.T
