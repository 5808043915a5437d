"""Views of one real object cloud for the real-data recognition check (issue 5:
"taught with views of the same object rotated / cropped").

The GOOD clouds in ``data/pointclouds/good`` hold one scan of each object, so
the views taught and asked are made from it: a random rotation, then a random
half-space that removes some of the points, by default up to a fifth (a
different partial view).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from perception.features import read_view


def read_scans(folder: str | Path) -> dict[str, np.ndarray]:
    """The points of every PCD / PLY scan in ``folder``, by file stem (one category
    each), in name order."""
    return {
        p.stem: read_view(p).points
        for p in sorted(Path(folder).iterdir())
        if p.suffix in (".pcd", ".ply")
    }


def rotated_crops(
    points: np.ndarray, rng: np.random.Generator, n: int, keep: tuple[float, float] = (0.8, 1.0)
) -> list[np.ndarray]:
    """``n`` rotated copies of ``points``, each keeping the points below a random
    quantile in ``keep`` along a random direction."""
    views = []
    for _ in range(n):
        rotated = points @ Rotation.random(random_state=rng).as_matrix().T
        direction = rng.normal(size=3)
        height = rotated @ (direction / np.linalg.norm(direction))
        views.append(rotated[height <= np.quantile(height, rng.uniform(*keep))])
    return views
