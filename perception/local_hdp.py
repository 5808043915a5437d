"""Local-HDP: one online HDP per category (thesis §4.3.2–4.3.5, Algorithm 4.1).

``teach`` updates only the taught category's local model with the view
(chunk size 1, |c| = views of that category so far, as in §4.4.2); ``ask``
runs the document step of every local model on the view at once (one batched
:func:`perception.hdp.doc_e_step`, the batch axis running over categories) and
returns the category whose model gives the highest variational bound, i.e.
the highest log-likelihood "computed in the same way as in [169]" (§4.3.5).
Scores are per-word bounds; the bound used is the document part of Eq. 4.3
(the 1/|c| corpus terms are the same for every view of a category and are not
part of Wang et al.'s per-document likelihood). ``correct`` is a teach
(§4.3.5: corrective feedback updates the category model). The number of
topics of each category is whatever its sticks settle on (``n_topics``).

A category's corpus grows one view at a time, so the models use
:class:`perception.hdp.OnlineHDP`'s ``corpus_average`` step (κ = 1 with t0
counted in views, inside the thesis's κ ∈ (0.5, 1]): every taught view counts
once in λ, where ρ = (τ0 + t)^−0.6 would let the latest views outweigh the
first ones. On a validation split (synthetic seed 11, 6 instances × 3 views,
3-fold; never an evaluation seed) accuracy went from 0.893 to 0.915. The
shared-HDP peer uses the same step (0.611 → 0.628 there); the Local-LDA peer
keeps ρ = (τ0 + t)^−κ, which suits it better (0.795 against 0.688 with the
averaging step), so each peer runs in its better form.
"""

from __future__ import annotations

import json
import zlib
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from perception.features import Features
from perception.hdp import Documents, OnlineHDP, doc_e_step, to_doc
from perception.model_files import blob_name


@dataclass(frozen=True)
class HDPConfig:
    """Hyper-parameters shared by all local models (thesis §4.4.2; see OnlineHDP).

    η = 0.5 instead of Wang et al.'s 0.01: with a handful of views per category
    η = 0.01 makes every visual word a category has not yet seen nearly
    impossible under its model. Chosen on a validation split of synthetic seed 1
    (accuracy 0.90 at 0.01, 0.96 at 0.1, 0.97 at 0.5), never on evaluation seeds.

    K = 50 rather than the thesis's 100: the local models use 1–3 topics each,
    so the truncation never binds, and asking every category costs about half."""

    K: int = 50
    T: int = 10
    alpha: float = 1.0
    gamma: float = 1.0
    eta: float = 0.5
    kappa: float = 0.6
    tau0: float = 1.0
    max_iter: int = 100
    var_converge: float = 1e-4


@dataclass
class LocalHDP:
    """Open-ended category learner over bags of visual words of ``vocab_size`` words."""

    vocab_size: int
    config: HDPConfig = field(default_factory=HDPConfig)
    seed: int = 0
    corpus_average: bool = True
    models: dict[str, OnlineHDP] = field(default_factory=dict)
    views: dict[str, int] = field(default_factory=dict)
    _stack: tuple[list[str], np.ndarray, np.ndarray] | None = field(default=None, repr=False)

    def _model(self, label: str) -> OnlineHDP:
        if label not in self.models:
            seed = zlib.crc32(label.encode()) ^ self.seed
            config = asdict(self.config) | {"corpus_average": self.corpus_average}
            self.models[label] = OnlineHDP(self.vocab_size, seed=seed, **config)
            self.views[label] = 0
        return self.models[label]

    @property
    def categories(self) -> list[str]:
        return list(self.models)

    def teach(self, x: Features, label: str) -> None:
        """Update ``label``'s local model with one view (Eq. 4.5–4.10)."""
        model = self._model(label)
        self.views[label] += 1
        model.update([to_doc(x.bow)], self.views[label])
        self._stack = None

    correct = teach

    def forget(self, label: str) -> int:
        """Drop ``label``'s local model (an expert's mistaken category); returns how
        many views it had been taught. The other categories' models are independent
        of it (one HDP per category, §4.3.2), so their bounds do not change."""
        if label not in self.models:
            known = ", ".join(self.models) or "none"
            raise KeyError(f"no category {label!r} taught (known: {known})")
        del self.models[label]
        self._stack = None
        return self.views.pop(label)

    def _stacked(self) -> tuple[list[str], np.ndarray, np.ndarray]:
        if self._stack is None:
            labels = self.categories
            eb = np.stack([self.models[c].elog_beta() for c in labels])
            es = np.stack([self.models[c].elog_sticks() for c in labels])
            self._stack = (labels, eb, es)
        return self._stack

    def scores(self, x: Features) -> dict[str, float]:
        """Per-word variational bound of the view under every local model."""
        if not self.models:
            return {}
        labels, eb, es = self._stacked()
        doc = Documents.of([to_doc(x.bow)])
        c = self.config
        est = doc_e_step(eb, es, doc, c.alpha, c.T, c.max_iter, c.var_converge)
        per_word = est.bound / max(doc.counts.sum(), 1.0)
        return dict(zip(labels, per_word.tolist(), strict=True))

    def ask(self, x: Features) -> tuple[str | None, dict[str, float]]:
        """(best category or None when nothing is known, per-word bounds)."""
        s = self.scores(x)
        return (max(s, key=s.__getitem__) if s else None), s

    def n_topics(self) -> dict[str, int]:
        """Topics each category's model uses (99 % of its top-level stick mass)."""
        return {c: m.n_topics() for c, m in self.models.items()}

    # -- persistence: one .npz per category plus a JSON header -------------------------
    def save(self, directory: str | Path) -> dict[str, Path]:
        """Write ``local_hdp.json`` and one blob per category; returns label → blob.

        A blob is named after what it holds
        (:func:`perception.model_files.blob_name`), so a category
        whose model did not change keeps its file, and a state once saved keeps
        its name: the KB facts that point at it (:mod:`perception.agent`) stay
        true, and an undo can go back to it."""
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        paths = {}
        for label, model in self.models.items():
            state = {"views": np.array(self.views[label]), **model.state()}
            paths[label] = directory / blob_name("category", state, label)
            np.savez(paths[label], **state)
        header = {
            "vocab_size": self.vocab_size,
            "seed": self.seed,
            "config": asdict(self.config),
            "corpus_average": self.corpus_average,
            "categories": {c: p.name for c, p in paths.items()},
        }
        (directory / "local_hdp.json").write_text(json.dumps(header, indent=1))
        return paths

    @classmethod
    def load(cls, directory: str | Path, blobs: dict[str, str] | None = None) -> LocalHDP:
        """The learner saved in ``directory``; with ``blobs`` (label → blob file name
        in ``directory``), those categories' models instead of the header's."""
        directory = Path(directory)
        header = json.loads((directory / "local_hdp.json").read_text())
        learner = cls(
            header["vocab_size"],
            HDPConfig(**header["config"]),
            header["seed"],
            header.get("corpus_average", False),
        )
        for label, name in (header["categories"] if blobs is None else blobs).items():
            with np.load(directory / name) as blob:
                learner._model(label).load_state(dict(blob))
                learner.views[label] = int(blob["views"])
        return learner


def saved_categories(directory: str | Path) -> dict[str, str]:
    """Label → blob file name of the learner saved in ``directory``, in teaching order."""
    return json.loads((Path(directory) / "local_hdp.json").read_text())["categories"]


def known_categories(learner: LocalHDP) -> list[dict]:
    """One row per category ``learner`` knows, in teaching order: its name, the views
    taught and the topics its model uses."""
    topics = learner.n_topics()
    return [
        {"category": c, "taught_views": n, "topics": topics[c]} for c, n in learner.views.items()
    ]
