"""The open-ended interaction of thesis §4.3.5 on raw views: ``teach(view, label)``,
``ask(view) -> (label, scores)``, ``correct(view, label)``, backed by Local-HDP.

A view (points, metres) goes through the feature layer
(:func:`perception.features.view_spin_images`) and the dictionary, then to
:class:`perception.local_hdp.LocalHDP`. :meth:`PerceptionAgent.save` writes
the model blobs (``.npz``) and the dictionary into a directory and, given a
KB, one fact per category pointing to its blob; :meth:`load` restores an agent
that answers exactly as before. Blobs are named after the state they hold and
kept while a KB fact names them, so ``kb undo`` of a teach or forget can bring
the model back with the facts (:mod:`perception.model_sync`).

The dictionary of a new agent (:func:`synthetic_dictionary`) is built once from
a pool of synthetic views of every generator category (§4.3.3 builds it from a
pool of objects before any teaching). It does not depend on what is taught
later, so the first category taught can be any one and new ones can follow at
any time; the spin images are scale-free (fractions of the view's extent), so
the same words describe real clouds.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from kb.errors import NotFoundError
from perception import model_files
from perception.bow import Dictionary, build_dictionary
from perception.features import (
    DescriptorConfig,
    Features,
    keypoint_spin_images,
    view_spin_images,
)
from perception.local_hdp import LocalHDP, saved_categories
from perception.model_facts import fact_changes, named_blobs
from perception.model_files import reading_model
from perception.word_evidence import WordEvidence, weigh

#: The KB predicates of a saved agent's categories (subject ``category:<label>``).
MODEL_FACTS = ("local_hdp_model", "taught_views")
#: The KB predicates of an answer: its category, every category's bound (JSON) and
#: the summary of its keypoint evidence (JSON, :meth:`WordEvidence.to_dict`).
LIKE_CATEGORY, LOCAL_HDP_BOUNDS = "like_category", "local_hdp_bounds"
LOCAL_HDP_EVIDENCE = "local_hdp_evidence"
#: In the directory of an agent saved with a KB: its categories' facts are in one.
KB_MARKER = "kb.json"


def _model_facts(
    directory: Path, blobs: dict[str, str], views: dict[str, int]
) -> dict[tuple[str, str], str]:
    """The ``MODEL_FACTS`` of a model in ``directory`` with these blobs and views."""
    return {
        (f"category:{label}", predicate): value
        for label, name in blobs.items()
        for predicate, value in zip(
            MODEL_FACTS, (str(directory / name), str(views[label])), strict=True
        )
    }


def _check_kb(kb, directory: Path) -> None:
    """Refuse to teach or forget through ``kb`` the agent saved in ``directory`` with
    a KB before (:data:`KB_MARKER`) when ``kb`` names none of its blobs, live or
    retracted, here or (a model moved here) by name elsewhere: its facts are in another
    KB, and changing it here would split them over two (:class:`kb.errors.NotFoundError`).
    An agent saved without a KB is taken into this one (:func:`_record_earlier`); a new
    agent saved over a directory (``seewhy demo``) replaces what was there."""
    if not (directory / KB_MARKER).is_file():
        return
    files = {path.name for path in directory.iterdir()}
    for fact in kb.facts(predicate=MODEL_FACTS[0], retracted=True):
        blob = Path(fact["object"])
        if blob.parent == directory or blob.name in files:
            return
    raise NotFoundError(
        f"the model in {directory} was saved with another KB: this one holds none of its "
        "facts; give the --kb it was saved with"
    )


def _record_earlier(kb, directory: Path, actor: str | None) -> None:
    """Record in ``kb`` the categories of the agent saved in ``directory`` that it has
    no fact of (the agent was saved before without this KB), in a transaction of
    their own: an undo of the save that follows then takes the model back to them,
    not to nothing. A category whose blob a retracted fact of ``kb`` names is left
    out: the KB dropped it (an undo of its first teach, which the save follows), so
    it was not saved without. Another model's facts of the same category do not
    count (:func:`perception.model_facts.owners`), but those of this model before
    it was moved here go (:func:`perception.model_facts.fact_changes`)."""
    if not PerceptionAgent.saved_in(directory):
        return
    facts = kb.facts(predicate=MODEL_FACTS[0], retracted=True)
    recorded = {f["subject"] for f in facts
                if f["retracted_tx"] is None and Path(f["object"]).parent == directory}  # fmt: skip
    named = {f["object"] for f in facts}
    blobs = {
        label: name
        for label, name in saved_categories(directory).items()
        if f"category:{label}" not in recorded and str(directory / name) not in named
    }
    if not blobs:
        return
    views = {}
    with reading_model(directory):
        for label, name in blobs.items():
            with np.load(directory / name) as blob:
                views[label] = int(blob["views"])
    earlier = _model_facts(directory, blobs, views)
    changes = fact_changes(kb, directory, earlier, MODEL_FACTS, complete=False)
    note = "perception model recorded as it was saved before, without this KB"
    if changes.moved_from:
        note = f"perception model moved here from {', '.join(map(str, changes.moved_from))}"
    with kb.transaction(actor, source="perception", note=note) as tx:
        changes.write(tx)


def synthetic_dictionary(
    size: int = 90, seed: int = 0, config: DescriptorConfig | None = None
) -> Dictionary:
    """A ``size``-word k-means dictionary (§4.3.3) of the spin images of two views of
    two instances of every synthetic category (seed ``seed``)."""
    from perception.synthetic import generate_dataset

    config = config or DescriptorConfig()
    pool = generate_dataset(per_category=2, views=2, seed=seed)
    return build_dictionary(
        [view_spin_images(v.points, config) for v in pool], size, seed, fraction=1.0
    )


@dataclass(frozen=True)
class Answer:
    """Local-HDP's answer for one view: the per-word variational bound of every
    known category, best first, and the category it picks (the highest bound).

    ``confidences`` is the softmax of the bounds (a uniform prior over the known
    categories), the confidence recorded in the KB."""

    scores: dict[str, float]

    @property
    def label(self) -> str | None:
        return next(iter(self.scores), None)

    @property
    def confidences(self) -> dict[str, float]:
        s = np.array(list(self.scores.values()))
        p = np.exp(s - s.max())
        return dict(zip(self.scores, (p / p.sum()).tolist(), strict=True))

    @property
    def margin(self) -> float | None:
        """How far the best bound is above the runner-up's (nats per word)."""
        s = list(self.scores.values())
        return s[0] - s[1] if len(s) > 1 else None

    def text(self, name: str, taught: dict[str, int] | None = None) -> str:
        """Why this category: whose model explains the view's words best, by how much
        (with ``taught``, how many views each category's model was taught)."""
        if self.label is None:
            return f"{name}: no category taught yet"
        best = self.scores[self.label]
        conf = self.confidences[self.label]
        n = taught[self.label] if taught is not None else None
        views = "" if n is None else f", taught {n} view{'' if n == 1 else 's'},"
        line = (
            f"{name}: {self.label} (confidence {conf:.2f}): the {self.label} model{views} "
            f"explains its visual words best, at {best:.3f} nats per word"
        )
        if self.margin is None:
            return line + "; it is the only category taught"
        second = list(self.scores)[1]
        return line + f", {self.margin:.3f} above {second} ({self.scores[second]:.3f})"


@dataclass
class PerceptionAgent:
    dictionary: Dictionary
    learner: LocalHDP
    config: DescriptorConfig = DescriptorConfig()

    @classmethod
    def new(cls, dictionary: Dictionary, config: DescriptorConfig | None = None) -> PerceptionAgent:
        return cls(dictionary, LocalHDP(dictionary.size), config or DescriptorConfig())

    def _words(
        self, points: np.ndarray, normals: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """The view's keypoints (indices into ``points``) and the visual word of each."""
        keys, spins = keypoint_spin_images(points, self.config, normals)
        return keys, self.dictionary.assign(spins)

    def _bag(self, words: np.ndarray) -> Features:
        return Features(self.dictionary.count(words), np.zeros(0))

    def features(self, points: np.ndarray, normals: np.ndarray | None = None) -> Features:
        """The view's bag of words; ``normals``: the cloud's own, else estimated."""
        return self._bag(self._words(points, normals)[1])

    def teach(self, points: np.ndarray, label: str, normals: np.ndarray | None = None) -> None:
        """Teach: the view belongs to ``label`` (a new category is created when unknown)."""
        self.learner.teach(self.features(points, normals), label)

    def correct(self, points: np.ndarray, label: str, normals: np.ndarray | None = None) -> None:
        """Corrective feedback after a wrong answer: update ``label``'s model with the view."""
        self.learner.correct(self.features(points, normals), label)

    def ask(
        self, points: np.ndarray, normals: np.ndarray | None = None
    ) -> tuple[str | None, dict[str, float]]:
        """The most likely category and the per-word bound of every category."""
        return self.learner.ask(self.features(points, normals))

    def answer(self, points: np.ndarray, normals: np.ndarray | None = None) -> Answer:
        """:meth:`ask` as an :class:`Answer` (categories ranked, confidences, margin)."""
        return self.explained(points, normals)[0]

    def explained(
        self, points: np.ndarray, normals: np.ndarray | None = None
    ) -> tuple[Answer, WordEvidence | None]:
        """The :class:`Answer` and where on the view it comes from: each keypoint's
        evidence for the answer over the runner-up (:mod:`perception.word_evidence`;
        None when fewer than two categories are known)."""
        keys, words = self._words(points, normals)
        scores = self.learner.scores(self._bag(words))
        answer = Answer(dict(sorted(scores.items(), key=lambda kv: -kv[1])))
        return answer, weigh(self.learner, answer.scores, words, points[keys])

    def record(
        self, kb, object_id: str, answer: Answer, evidence: WordEvidence | None = None
    ) -> float | None:
        """Record ``(object_id, like_category, label)`` in ``kb`` (a KB or one of its
        transactions) with the answer's confidence, which it returns, after
        ``(object_id, local_hdp_bounds, {category: bound, …})`` and, given
        ``evidence``, ``(object_id, local_hdp_evidence, {keypoints, for_best, …})``,
        so that the answer can be explained again from the KB. Nothing is recorded
        (None) when no category is known."""
        if answer.label is None:
            return None
        conf = answer.confidences[answer.label]
        kb.add_fact(object_id, LOCAL_HDP_BOUNDS, json.dumps(answer.scores), provenance="perception")
        if evidence is not None:
            summary = json.dumps(evidence.to_dict())
            kb.add_fact(object_id, LOCAL_HDP_EVIDENCE, summary, provenance="perception")
        kb.add_fact(
            object_id, LIKE_CATEGORY, answer.label, confidence=conf, provenance="perception"
        )
        return conf

    def save(self, directory: str | Path, kb=None, actor: str | None = None) -> None:
        """Write the agent into ``directory`` and, given ``kb``, its categories' facts
        in one transaction (logged under ``actor``): a ``MODEL_FACTS`` fact whose
        value changed is retracted and the new one added.

        The directory is replaced whole: the agent is written into a fresh folder
        beside it, then swapped in, so a failed save leaves the old one. Given
        ``kb``, the blobs of earlier states that its facts (live or retracted)
        still name are kept in it, so that ``kb undo`` can go back to them
        (:func:`perception.model_sync.undo`).

        A directory that holds anything but a saved agent is refused
        (:class:`FileExistsError`), so that nothing else is ever replaced."""
        directory = Path(directory).resolve()
        self.check_target(directory)
        marked = (directory / KB_MARKER).is_file()
        if kb is not None:
            _record_earlier(kb, directory, actor)
        named = named_blobs(kb, directory, MODEL_FACTS[0]) if kb is not None else []
        with model_files.replaced(directory, keep=named) as staging:
            names = self.learner.save(staging)
            np.save(staging / "dictionary.npy", self.dictionary.words)
            (staging / "descriptor.json").write_text(json.dumps(asdict(self.config)))
            if kb is not None or marked:
                (staging / KB_MARKER).write_text('{"facts": "in the KB it was saved with"}\n')
        if kb is None:
            return
        blobs = {label: path.name for label, path in names.items()}
        current = _model_facts(directory, blobs, self.learner.views)
        changes = fact_changes(kb, directory, current, MODEL_FACTS)
        if changes:
            with kb.transaction(actor, source="perception", note="perception model saved") as tx:
                changes.write(tx)

    @classmethod
    def teach_saved(
        cls,
        directory: str | Path,
        label: str,
        views: Iterable[tuple[np.ndarray, np.ndarray | None]],
        kb=None,
        dictionary: Callable[[], Dictionary] = synthetic_dictionary,
        actor: str | None = None,
    ) -> PerceptionAgent:
        """Teach the agent saved in ``directory`` that each view (points, normals or
        None) is a ``label``, then save it and, given ``kb``, its facts; with no agent
        saved there yet, a new one with ``dictionary()`` is taught (§4.3.5: a new
        category at any time, and the correction after a wrong answer, are the same
        update); the KB's facts are logged under ``actor``. All of it runs under
        :meth:`updating`, so that two teachers of one model take turns.
        Returns the agent as saved."""
        label = label.strip()
        if not label:
            raise ValueError("the label must not be empty")
        cls.check_target(directory)
        with cls.updating(directory):
            if cls.saved_in(directory):
                if kb is not None:
                    _check_kb(kb, Path(directory).resolve())
                agent = cls.load(directory)
            else:
                agent = cls.new(dictionary())
            for points, normals in views:
                agent.teach(points, label, normals)
            agent.save(directory, kb, actor)
        return agent

    @classmethod
    def forget_saved(
        cls, directory: str | Path, label: str, kb=None, actor: str | None = None
    ) -> int:
        """Drop ``label`` from the agent saved in ``directory`` (a category taught by
        mistake) and save it, retracting the category's model facts in ``kb`` (logged
        under ``actor``), all under :meth:`updating`; returns the views it had been
        taught. The other categories answer exactly as before. An unknown ``label``
        is a :class:`KeyError` naming the known ones, and nothing changes."""
        if not cls.saved_in(directory):
            raise FileNotFoundError(f"no perception model in {directory}")
        with cls.updating(directory):
            if kb is not None:
                _check_kb(kb, Path(directory).resolve())
            agent = cls.load(directory)
            views = agent.learner.forget(label)
            agent.save(directory, kb, actor)
        return views

    #: Hold a model directory's update lock (:func:`perception.model_files.updating`).
    updating = staticmethod(model_files.updating)

    @staticmethod
    def saved_in(directory: str | Path) -> bool:
        """Whether ``directory`` holds a saved agent."""
        return (Path(directory) / "descriptor.json").is_file()

    @classmethod
    def check_target(cls, directory: str | Path) -> None:
        """Refuse a save target that exists and is neither empty nor a saved agent."""
        model_files.check_target(directory, cls.saved_in(directory), "perception model")

    @classmethod
    def load(cls, directory: str | Path, blobs: dict[str, str] | None = None) -> PerceptionAgent:
        """The agent saved in ``directory``; with ``blobs`` (label → blob file name),
        those categories' models instead of the ones it was saved with."""
        directory = Path(directory)
        with reading_model(directory):
            config = DescriptorConfig(**json.loads((directory / "descriptor.json").read_text()))
            dictionary = Dictionary(np.load(directory / "dictionary.npy"))
            return cls(dictionary, LocalHDP.load(directory, blobs), config)
