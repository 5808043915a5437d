"""The peers of thesis §4.4.1 with the same teach / ask / correct interface as Local-HDP.

* :class:`NearestNeighbour` — instance-based BoW (Kasaei et al. 2015) or GOOD
  (Kasaei et al. 2016) recognition: every taught view is stored, a query takes
  the label of the nearest stored view under the χ² distance of normalised
  histograms.
* :class:`SharedHDP` — one HDP whose topics are shared by all categories
  (Wang et al. 2011); views are represented by their topic mixture and
  classified by nearest stored view (χ²), as the shared-topic LDA of Local-LDA's
  comparison does.
* :class:`LocalLDA` — Local-LDA-style: one fixed-``K`` LDA per category (online
  variational form), predicted category = highest per-word bound.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field

import numpy as np

from perception.features import Features
from perception.hdp import OnlineHDP, to_doc
from perception.lda import OnlineLDA


def chi2_distances(query: np.ndarray, stored: np.ndarray) -> np.ndarray:
    """χ²(q, s) = ½ Σ (q − s)² / (q + s) between L1-normalised histograms."""
    q = query / max(query.sum(), 1e-300)
    s = stored / np.maximum(stored.sum(axis=1, keepdims=True), 1e-300)
    den = q + s
    return 0.5 * np.sum(np.where(den > 0, (q - s) ** 2 / np.where(den > 0, den, 1), 0), axis=1)


@dataclass
class _Memory:
    vectors: list[np.ndarray] = field(default_factory=list)
    labels: list[str] = field(default_factory=list)

    def nearest(self, query: np.ndarray, stored: np.ndarray) -> tuple[str | None, dict[str, float]]:
        if not self.labels:
            return None, {}
        d = chi2_distances(query, stored)
        scores: dict[str, float] = {}
        for lab, dist in zip(self.labels, d, strict=True):
            scores[lab] = max(scores.get(lab, -np.inf), -float(dist))
        return self.labels[int(np.argmin(d))], scores


@dataclass
class NearestNeighbour:
    """Instance-based peer over ``feature`` = "bow" or "good"."""

    feature: str = "bow"
    memory: _Memory = field(default_factory=_Memory)

    def teach(self, x: Features, label: str) -> None:
        self.memory.vectors.append(getattr(x, self.feature))
        self.memory.labels.append(label)

    correct = teach

    def ask(self, x: Features) -> tuple[str | None, dict[str, float]]:
        stored = np.array(self.memory.vectors) if self.memory.vectors else None
        return self.memory.nearest(getattr(x, self.feature), stored)


@dataclass
class SharedHDP:
    """One HDP over every category's views; nearest neighbour on topic mixtures."""

    vocab_size: int
    K: int = 100
    seed: int = 0
    model: OnlineHDP = field(init=False)
    memory: _Memory = field(default_factory=_Memory)
    _mixtures: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        self.model = OnlineHDP(
            self.vocab_size, K=self.K, eta=0.5, seed=self.seed, corpus_average=True
        )

    def teach(self, x: Features, label: str) -> None:
        self.memory.vectors.append(x.bow)
        self.memory.labels.append(label)
        self.model.update([to_doc(x.bow)], len(self.memory.labels))
        self._mixtures = None

    correct = teach

    def ask(self, x: Features) -> tuple[str | None, dict[str, float]]:
        """Stored views' mixtures are recomputed under the current model when it changed."""
        if not self.memory.labels:
            return None, {}
        if self._mixtures is None:
            self._mixtures = self.model.topic_proportions([to_doc(b) for b in self.memory.vectors])
        query = self.model.topic_proportions([to_doc(x.bow)])[0]
        return self.memory.nearest(query, self._mixtures)


@dataclass
class LocalLDA:
    """One fixed-topic online LDA per category; highest per-word bound wins."""

    vocab_size: int
    K: int = 5
    seed: int = 0
    models: dict[str, OnlineLDA] = field(default_factory=dict)
    views: dict[str, int] = field(default_factory=dict)

    def teach(self, x: Features, label: str) -> None:
        if label not in self.models:
            seed = zlib.crc32(label.encode()) ^ self.seed
            self.models[label] = OnlineLDA(self.vocab_size, K=self.K, seed=seed)
            self.views[label] = 0
        self.views[label] += 1
        self.models[label].update([to_doc(x.bow)], self.views[label])

    correct = teach

    def ask(self, x: Features) -> tuple[str | None, dict[str, float]]:
        if not self.models:
            return None, {}
        doc = to_doc(x.bow)
        n = max(doc[1].sum(), 1.0)
        s = {c: float(m.bound([doc])[0]) / n for c, m in self.models.items()}
        return max(s, key=s.__getitem__), s
