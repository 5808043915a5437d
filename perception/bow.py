"""Dictionary of visual words and bag-of-words encoding (thesis §4.3.1, §4.3.3).

The dictionary follows Local-LDA (Kasaei et al. 2016) as §4.3.3 describes:
k-means over the spin images of a random half of the training views, then the
spin image nearest to each cluster centre becomes that visual word.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.cluster.vq import kmeans2
from scipy.spatial import cKDTree


@dataclass
class Dictionary:
    """V visual words (V, D); :meth:`encode` maps descriptors to a count vector."""

    words: np.ndarray

    def __post_init__(self) -> None:
        self._tree = cKDTree(self.words)

    @property
    def size(self) -> int:
        return len(self.words)

    def assign(self, descriptors: np.ndarray) -> np.ndarray:
        """The visual word of each descriptor: the index of the nearest word."""
        if len(descriptors) == 0:
            return np.zeros(0, dtype=np.intp)
        return self._tree.query(descriptors)[1]

    def encode(self, descriptors: np.ndarray) -> np.ndarray:
        """Bag of words: how many descriptors fall nearest to each word."""
        return self.count(self.assign(descriptors))

    def count(self, words: np.ndarray) -> np.ndarray:
        """Bag of words of the word indices ``words`` (:meth:`assign`)."""
        return np.bincount(words, minlength=self.size).astype(float)


def build_dictionary(
    per_view: list[np.ndarray],
    size: int = 90,
    seed: int = 0,
    fraction: float = 0.5,
    max_descriptors: int = 20000,
) -> Dictionary:
    """k-means (``scipy.cluster.vq.kmeans2``, k-means++ start) of the descriptors of
    a random ``fraction`` of the views (at most ``max_descriptors`` of them); each
    word is the real descriptor nearest to a centre (§4.3.3)."""
    rng = np.random.default_rng(seed)
    chosen = rng.choice(len(per_view), max(1, int(round(fraction * len(per_view)))), replace=False)
    pool = np.concatenate([per_view[i] for i in chosen])
    if len(pool) > max_descriptors:
        pool = pool[rng.choice(len(pool), max_descriptors, replace=False)]
    centres, _ = kmeans2(pool, size, minit="++", seed=seed)
    _, nearest = cKDTree(pool).query(centres)
    return Dictionary(pool[np.unique(nearest)])
