"""The Local-LDA peer of the part segmentation experiments (thesis Table 6.3a).

:class:`LocalLDAParts` is :class:`perception.parts.PartSegmenter` with every
(category, part) model a fixed-topic online LDA (Hoffman, Blei & Bach 2010;
:class:`perception.lda.OnlineLDA`) instead of an HDP — Local-LDA (Kasaei et al.
2016) applied to parts, as the thesis compares it in §6.5.2. Everything else is
shared: the same keypoint documents (local-to-global spin image + pinpoint
bins, no dictionary), one model per label updated only with that label's
documents in chunks of ``chunk`` with D = the label's documents so far, and a
keypoint labelled by the model with the highest per-document variational bound.
The LDA hyper-parameters are those of the whole-object Local-LDA peer
(:class:`perception.peers.LocalLDA`): K = 5 topics, α = 0.2, η = 0.01, and its
schedule ρ = (τ0 + t)^−0.6 per chunk.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from perception.lda import OnlineLDA
from perception.parts import Label, PartSegmenter, _docs, vocab_size


@dataclass
class LocalLDAParts(PartSegmenter):
    """Part segmenter with one ``topics``-topic online LDA per (category, part)."""

    topics: int = 5

    def _new_model(self, seed: int) -> OnlineLDA:
        return OnlineLDA(vocab_size(self.config), K=self.topics, seed=seed)

    def _learn(self, label: Label, rows: np.ndarray) -> None:
        model = self._model(label)
        for start in range(0, len(rows), self.chunk):
            batch = rows[start : start + self.chunk]
            self.documents[label] += len(batch)
            model.update(_docs(batch), self.documents[label])

    def loglik(self, counts: np.ndarray, labels: Sequence[Label]) -> np.ndarray:
        """Per-document LDA bound of each document under each label ``(M, L)``."""
        docs = _docs(counts)
        return np.stack([self.models[lab].bound(docs) for lab in labels], axis=1)
