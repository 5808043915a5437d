"""The open-ended interaction of thesis §4.3.5 on raw views: ``teach(view, label)``,
``ask(view) -> (label, scores)``, ``correct(view, label)``, backed by Local-HDP.

A view (points, metres) goes through the feature layer
(:func:`perception.features.view_spin_images`) and the dictionary, then to
:class:`perception.local_hdp.LocalHDP`. :meth:`PerceptionAgent.save` writes
the model blobs (``.npz``) and the dictionary into a directory and, given a
KB, one fact per category pointing to its blob; :meth:`load` restores an agent
that answers exactly as before.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from perception.bow import Dictionary
from perception.features import DescriptorConfig, Features, view_spin_images
from perception.local_hdp import LocalHDP


@dataclass
class PerceptionAgent:
    dictionary: Dictionary
    learner: LocalHDP
    config: DescriptorConfig = DescriptorConfig()

    @classmethod
    def new(cls, dictionary: Dictionary, config: DescriptorConfig | None = None) -> PerceptionAgent:
        return cls(dictionary, LocalHDP(dictionary.size), config or DescriptorConfig())

    def features(self, points: np.ndarray) -> Features:
        bow = self.dictionary.encode(view_spin_images(points, self.config))
        return Features(bow, np.zeros(0))

    def teach(self, points: np.ndarray, label: str) -> None:
        """Teach: the view belongs to ``label`` (a new category is created when unknown)."""
        self.learner.teach(self.features(points), label)

    def correct(self, points: np.ndarray, label: str) -> None:
        """Corrective feedback after a wrong answer: update ``label``'s model with the view."""
        self.learner.correct(self.features(points), label)

    def ask(self, points: np.ndarray) -> tuple[str | None, dict[str, float]]:
        """The most likely category and the per-word bound of every category."""
        return self.learner.ask(self.features(points))

    def report(self, kb, object_id: str, points: np.ndarray) -> tuple[str | None, float]:
        """Ask, and record ``(object_id, like_category, label)`` in ``kb`` with confidence
        = softmax of the per-word bounds (uniform prior over known categories)."""
        label, scores = self.ask(points)
        if label is None:
            return None, 0.0
        s = np.array(list(scores.values()))
        conf = float(1.0 / np.exp(s - scores[label]).sum())
        kb.add_fact(object_id, "like_category", label, confidence=conf, provenance="perception")
        return label, conf

    def save(self, directory: str | Path, kb=None) -> None:
        directory = Path(directory)
        paths = self.learner.save(directory)
        np.save(directory / "dictionary.npy", self.dictionary.words)
        (directory / "descriptor.json").write_text(json.dumps(asdict(self.config)))
        if kb is not None:
            for label, path in paths.items():
                subject = f"category:{label}"
                kb.add_fact(subject, "local_hdp_model", str(path.resolve()))
                kb.add_fact(subject, "taught_views", str(self.learner.views[label]))

    @classmethod
    def load(cls, directory: str | Path) -> PerceptionAgent:
        directory = Path(directory)
        config = DescriptorConfig(**json.loads((directory / "descriptor.json").read_text()))
        return cls(
            Dictionary(np.load(directory / "dictionary.npy")), LocalHDP.load(directory), config
        )
