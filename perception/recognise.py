"""Explain what you see: parts → KB facts → AABL category → explanation (thesis §6.5.3).

:class:`Recogniser` segments a cloud into parts (:mod:`perception.parts`, the
local-to-global spin-image descriptor only, §6.4.2), interprets the
segmentation as one object — the category whose part models together explain
the keypoints best (:func:`category_scores`), then the keypoints labelled
among that category's parts only (:func:`restrict`) and cleaned up with SDT-BP
(chapter 5) under a Potts cost on the k-NN graph of the keypoints — and turns
it into part features ``has_<part> = like_<category>`` (§6.5.3: "these
segmented parts labels are used as the features") plus the object-level
``like = <category>``. It writes one fact per part to the KB (``o has_part
handle``, ``o/handle like mug``; confidences = the part's keypoint share and
the fraction of its keypoints whose best label among all taught labels agrees)
and lets AABL (chapter 3, Algorithms 3.1–3.2) name the category. The
explanation is built from :func:`learners.explain.explain_prediction`: the
supporting nodes that fired for the answer, the rival categories that also had
support, the part combinations pruned for supporting more than one category,
the runner-up category of the interpretation, and — given the KB — the expert
arguments (§6.1) that concluded the answer, with their authors
(:func:`add_expert_argument` writes one). :func:`occlusion_cut` is the random
rotation and plane cut of §6.5.3.1, :func:`occlude` the points it leaves.
The design choices and the trials behind them are in :class:`Recogniser`'s
docstring and ``bench/RESULTS.md``.
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from kb.errors import NotFoundError
from learners.aabl import AABL
from learners.base import items_of
from learners.explain import PredictionExplanation, explain_prediction
from perception import model_files
from perception.model_facts import fact_changes, named_blobs
from perception.parts import PartConfig, PartSegmenter, Segmentation, propagate
from perception.sdtbp import belief_propagation, knn_graph
from perception.synthetic import View

FRAMEWORK = "see:aabl"
"""KB framework that holds the recogniser's AABL model."""
RECOGNISED = "recognised_as"
"""Predicate of a recognition's answer (``o recognised_as mug``)."""
LOOKS_LIKE = "looks_like"
"""Predicate of the object-level look AABL was given (``o looks_like mug``)."""
PART_MODEL = "part_model"
"""Predicate of a (category, part) label's segmenter blob (``part:mug/handle``)."""


def known_parts(labels: Iterable[tuple[str, str]]) -> dict[str, list[str]]:
    """Each category of the (category, part) ``labels``, in their order, with its parts."""
    known: dict[str, list[str]] = {}
    for category, part in labels:
        known.setdefault(category, []).append(part)
    return known


def known_text(known: dict[str, list[str]]) -> str:
    """``{mug: [body, handle], cup: [body]}`` in words: ``mug (body, handle); cup (body)``."""
    return "; ".join(f"{c} ({', '.join(parts)})" for c, parts in known.items())


def part_subject(category: str, part: str) -> str:
    """The KB subject of a (category, part) label's facts: ``part:mug/handle``."""
    return f"part:{category}/{part}"


def cleanup(points: np.ndarray, seg: Segmentation, k: int = 8, weight: float = 2.0) -> Segmentation:
    """SDT-BP (dynamic B_conf) with a Potts cost ``weight``·[f_p ≠ f_q] on the
    k-NN graph of the keypoints; data cost = best log-likelihood − log-likelihood.
    A single keypoint has no neighbour to agree with and is left as it is."""
    keys = points[seg.keypoints]
    if len(keys) < 2:
        return seg
    data = seg.loglik.max(axis=1, keepdims=True) - seg.loglik
    graph = knn_graph(keys, min(k, len(keys) - 1))
    labels = belief_propagation(data, graph, cost="potts", weight=weight, pruning="dynamic").labels
    return Segmentation(
        seg.labels, propagate(points, seg.keypoints, labels), seg.keypoints, labels, seg.loglik
    )


@dataclass(frozen=True)
class PartFact:
    """One segmented part: ``part`` looks like that part of ``like``; ``share`` is
    its fraction of the keypoints, ``confidence`` the fraction of them whose best
    label among *all* taught (category, part) labels is this one."""

    part: str
    like: str
    confidence: float
    share: float


MIN_SHARE = 0.05
"""Smallest keypoint share of a part fact (a stray keypoint or two is no part)."""


def category_scores(seg: Segmentation) -> dict[str, float]:
    """Mean over keypoints of the best log-likelihood (§6.4.4 bound) among each
    category's parts: how well the category's parts, together, explain the view."""
    out: dict[str, float] = {}
    for category in dict.fromkeys(c for c, _ in seg.labels):
        cols = [j for j, (c, _) in enumerate(seg.labels) if c == category]
        out[category] = float(seg.loglik[:, cols].max(axis=1).mean())
    return dict(sorted(out.items(), key=lambda e: -e[1]))


def restrict(points: np.ndarray, seg: Segmentation, category: str) -> Segmentation:
    """The segmentation with only ``category``'s parts competing (argmax of the
    same log-likelihoods, no second descriptor pass)."""
    cols = [j for j, (c, _) in enumerate(seg.labels) if c == category]
    ll = seg.loglik[:, cols]
    keys = ll.argmax(axis=1)
    labels = [seg.labels[j] for j in cols]
    return Segmentation(labels, propagate(points, seg.keypoints, keys), seg.keypoints, keys, ll)


def part_facts(
    seg: Segmentation, min_share: float = MIN_SHARE, full: Segmentation | None = None
) -> list[PartFact]:
    """Parts holding at least ``min_share`` of the keypoints; each is ``like`` the
    category most of its keypoints came from. ``confidence`` is that fraction, or,
    given the unrestricted segmentation ``full`` of the same keypoints, the
    fraction whose best label there is (like, part)."""
    by_part: dict[str, Counter[str]] = {}
    rows: dict[str, list[int]] = {}
    for r, i in enumerate(seg.keypoint_labels):
        category, part = seg.labels[i]
        by_part.setdefault(part, Counter())[category] += 1
        rows.setdefault(part, []).append(r)
    total = len(seg.keypoint_labels)
    out = []
    for part, votes in by_part.items():
        n = sum(votes.values())
        if n / total >= min_share:
            like, top = votes.most_common(1)[0]
            conf = top / n
            if full is not None:
                best = [full.labels[full.keypoint_labels[r]] for r in rows[part]]
                conf = sum(b == (like, part) for b in best) / n
            out.append(PartFact(part, like, conf, n / total))
    return sorted(out, key=lambda f: -f.share)


def features(facts: list[PartFact], like: str | None = None) -> dict[str, str]:
    """AABL instance: ``has_<part>`` → ``like_<category>`` for each part fact, and
    ``like`` → the category whose parts explain the view best (the object-level
    "looks like a …" fact), when given."""
    x = {f"has_{f.part}": f"like_{f.like}" for f in facts}
    return x | ({"like": like} if like is not None else {})


def taught_features(parts: list[str], category: str) -> dict[str, str]:
    """The AABL instance of a taught view: its labelled parts, each like that part
    of its own category, and ``like`` = the category."""
    return {f"has_{p}": f"like_{category}" for p in dict.fromkeys(parts)} | {"like": category}


def _phrase(item: str) -> str:
    """``has_handle=like_mug`` → ``a handle like a mug``."""
    name, _, value = item.partition("=")
    if name == "like":
        return f"the look of a {value} overall"
    return f"a {name.removeprefix('has_')} like a {value.removeprefix('like_')}"


def explanation_text(expl: PredictionExplanation, scores: dict[str, float] | None = None) -> str:
    """Text like: mug: it has a handle like a mug; 'cup' lost (…); not evidence: …;
    with ``scores`` (:func:`category_scores`), the runner-up category's parts and
    how much worse they explain the view."""
    if expl.prediction is None:
        return "unknown: nothing learned yet"
    support: dict[str, list[str]] = {}
    for f in expl.fired:
        combo, _, behaviour = f["argument"].partition(" → ")
        items = " and ".join(_phrase(i) for i in combo.split(" ∧ "))
        support.setdefault(behaviour, []).append(items)
    own = support.pop(expl.prediction, [])
    text = f"{expl.prediction}: " + (
        "it has " + "; it has ".join(own) if own else f"a {expl.source} guess, no part supports it"
    )
    for rival, why in support.items():
        text += f"; '{rival}' lost ({len(why)} vs {len(own)} supporters: {'; '.join(why)})"
    pruned = [_phrase(d["argument"]) for d in expl.defeated if " ∧ " not in d["argument"]]
    if pruned:
        text += "; not evidence (seen with several categories): " + ", ".join(pruned)
    if scores and len(scores) > 1:
        (best, top), (second, runner) = list(scores.items())[:2]
        text += (
            f"; its keypoints fit the parts of a {best} best, then a {second}"
            f" (mean log-likelihood {top:.1f} vs {runner:.1f})"
        )
    return text


def occlusion_cut(points: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """§6.5.3.1: a random 3-D rotation ``R`` (the cloud becomes ``points @ R``)
    and the mask of the points kept: those right of a plane parallel to yz at
    a random x in [min + (max−min)/4, max − (max−min)/4] of the rotated cloud.

    ``R`` is uniform over the rotations: the orthogonal factor Q of a Gaussian
    matrix, its columns' signs fixed by the triangular factor's diagonal, is
    uniform over O(3); multiplying it on the right by diag(1, 1, −1) when its
    determinant is −1 keeps the distribution uniform on the rotations. Before
    stop 16 those draws were used as they were: reflections, which mirror the object."""
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    rotation = q * np.sign(np.diag(r))
    rotation[:, 2] *= np.sign(np.linalg.det(rotation))
    x = (points @ rotation)[:, 0]
    lo, hi = x.min(), x.max()
    cut = rng.uniform(lo + (hi - lo) / 4, hi - (hi - lo) / 4)
    return rotation, x >= cut


def occlude(points: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The points an :func:`occlusion_cut` leaves, rotated."""
    rotation, keep = occlusion_cut(points, rng)
    return (points @ rotation)[keep]


def expert_citations(kb, x: dict[str, str], conclusion: str | None) -> list[str]:
    """The expert arguments (§6.1) of the ``see:aabl`` framework whose premises
    all hold in ``x`` and that conclude ``conclusion``, with their authors."""
    items = set(items_of(x))
    try:
        arguments = kb.arguments(FRAMEWORK)
    except NotFoundError:
        return []
    return [
        f"expert argument '{a.display}' by {a.actor or 'unknown'}: "
        f"{' and '.join(_phrase(p) for p in a.premises)} → {a.conclusion}"
        for a in arguments
        if a.source == "expert" and a.conclusion == conclusion and set(a.premises) <= items
    ]


def add_expert_argument(
    kb,
    name: str,
    premises: list[str],
    conclusion: str,
    *,
    label: str | None = None,
    actor: str = "expert",
    overrule: bool = True,
) -> int:
    """§6.1: an expert's argument ``premises → conclusion`` in the ``see:aabl``
    framework, read by :func:`learners.persistence.read_expert` into AABL as a
    supporting node that fires whenever its premises hold. With ``overrule`` it
    also attacks the learned supporting nodes named by its premises (those that
    exist), so that, in the grounded extension, they no longer fire for
    anything else. Retract it with ``kb.retract_argument(FRAMEWORK, name)``
    (its attacks go with it). Returns the transaction id."""
    learned = {a.name for a in kb.arguments(FRAMEWORK) if a.source == "learner"}
    with kb.transaction(actor=actor, source="expert", note=f"expert: {label or name}") as tx:
        tx.add_argument(
            FRAMEWORK, name, label=label, premises=premises, conclusion=conclusion, source="expert"
        )
        for p in premises if overrule else []:
            if p in learned:
                tx.add_relation(FRAMEWORK, "attack", name, p, provenance="expert")
        return tx.txid


@dataclass(frozen=True)
class Seen:
    """The answer of :meth:`Recogniser.see`: the category, the part facts and the
    AABL instance they make, the explanation (object and text), the segmentation
    the facts come from (the interpreted category's parts only) and every
    category's :func:`category_scores`."""

    category: str | None
    facts: list[PartFact]
    features: dict[str, str]
    explanation: PredictionExplanation
    text: str
    segmentation: Segmentation
    scores: dict[str, float]

    def to_dict(self) -> dict:
        """The answer as JSON-ready values: the category, the part facts, the AABL
        instance, its explanation, the text and every category's score."""
        return {
            "category": self.category,
            "parts": [asdict(f) for f in self.facts],
            "instance": self.features,
            "explanation": self.explanation.to_dict(),
            "text": self.text,
            "scores": self.scores,
        }


def parts_of_points(labels: np.ndarray, names: list[str]) -> list[str]:
    """Each point's part name: label i names ``names[i]`` (a labelled cloud, as
    ``seewhy data synth`` or an expert's annotation writes it). A label that names no
    part is a :class:`ValueError` saying which point and which labels are known."""
    bad = np.flatnonzero((labels < 0) | (labels >= len(names)))
    if len(bad):
        raise ValueError(
            f"point {bad[0]} has label {labels[bad[0]]}, which names no part "
            f"(labels 0–{len(names) - 1}: {', '.join(names)})"
        )
    return [names[i] for i in labels]


def _recogniser_folders(kb) -> set[Path]:
    """The folders of the segmenter blobs that the KB's live facts name."""
    return {Path(f["object"]).parent for f in kb.facts(predicate=PART_MODEL)}


def _holds_aabl(kb) -> bool:
    try:
        AABL.load(kb, FRAMEWORK)
    except NotFoundError:
        return False
    return True


def _segmenter() -> PartSegmenter:
    return PartSegmenter(config=PartConfig(pinpoint=False))


@dataclass
class Recogniser:
    """Part segmenter (local-to-global descriptor only) + AABL over part features.

    Reading of §6.5.3 (and why). Trials on a tuning set disjoint from the
    benchmark's (synthetic seed 1, 13 categories, 3 instances × 2 views taught,
    1 held out; the benchmark uses seed 0), more in ``bench/RESULTS.md``:

    * *Descriptor.* "Only the local-to-global descriptor is used for segmenting
      the occluded objects" (end of §6.4.2): the segmenter is built with
      ``PartConfig(pinpoint=False)``, since the pinpoint descriptor's PCA frame
      is not repeatable under a cut (tuning trials, same features: complete
      1.00 vs 0.85, occluded 0.65 vs 0.39 with the pinpoint bins added). The
      spin images' support is the visible view's extent, which a cut also
      changes (×0.35 … ×1.45, mean ×0.87, on the tuning views), so occlusion
      still distorts the descriptor. When the clouds' scale is known (models
      normalised as complete objects before the cut, as ShapeNet's are),
      ``PartConfig(unit=…)`` fixes the unit of the voxel size and the support
      (``bench/occlusion.py --scale model``).
    * *Features.* "A number of parts labels (s_1, …, s_n) are segmented for a 3D
      object view O. These segmented parts labels are used as the features":
      each part holding ≥ ``min_share`` of the keypoints gives
      ``has_<part> = like_<category>``, plus ``like = <category>``. The
      segmentation is interpreted as one object: the category is the one whose
      parts jointly explain the keypoints best (:func:`category_scores`, each
      keypoint by its best part of that category), and the part labels are then
      decided among that category's parts (:func:`restrict`, SDT-BP clean-up).
      Letting every (category, part) label compete per part gave noisy part
      categories whose AABL votes out-voted the object-level one (tuning trials:
      occluded 0.55 vs 0.65, complete 0.92 vs 1.00) — a visible handle alone
      still identifies a mug: its keypoints are best explained by the mug's
      handle model. So, without expert knowledge, every feature of a view
      names the same category and AABL answers it; AABL's part is the
      argument structure — the explanation and the place where experts' arguments
      (§6.1) overrule learned supporters.
    * *Training.* AABL learns each taught (complete, labelled) view from its
      labelled parts (:func:`taught_features`) — the segmentation a teacher
      gives, §6.5.3 "trained on the complete point-clouds". Learning from the
      segmentation of the training views instead (``teach_from_segmentation``)
      makes AABL prune every part value that the noisy segmentation ever showed
      with two categories (Algorithm 3.2) and was worse in the trials.
    * AABL is the thesis's Algorithm 3.1–3.2 with ``max_size`` = 2.
    """

    segmenter: PartSegmenter = field(default_factory=_segmenter)
    learner: AABL = field(default_factory=lambda: AABL(max_size=2, seed=0))
    clean: bool = True
    min_share: float = MIN_SHARE
    teach_from_segmentation: bool = False

    def segment(self, points: np.ndarray, normals: np.ndarray | None = None) -> Segmentation:
        """Every taught (category, part) label competing (no clean-up);
        ``normals``: the cloud's own surface normals, if it has them."""
        return self.segmenter.segment(points, normals=normals)

    def interpret(self, points: np.ndarray, seg: Segmentation) -> tuple[str, Segmentation]:
        """The best-explaining category and the segmentation into its parts."""
        category = next(iter(category_scores(seg)))
        own = restrict(points, seg, category)
        return category, cleanup(points, own) if self.clean and len(own.labels) > 1 else own

    def observe(
        self, points: np.ndarray, normals: np.ndarray | None = None
    ) -> tuple[dict[str, str], list[PartFact], tuple[Segmentation, dict[str, float]]]:
        """The AABL instance, the part facts, the interpreted segmentation and the
        category scores of a cloud."""
        seg = self.segment(points, normals)
        scores = category_scores(seg)
        category, own = self.interpret(points, seg)
        facts = part_facts(own, self.min_share, full=seg)
        return features(facts, category), facts, (own, scores)

    def teach(
        self,
        points: np.ndarray,
        parts: list[str],
        category: str,
        normals: np.ndarray | None = None,
    ) -> None:
        """Teach the parts of a labelled cloud, then AABL its category from its
        labelled parts (or, with ``teach_from_segmentation``, from what the
        updated segmenter makes of it); open-ended: new categories and parts at
        any time."""
        self.segmenter.teach(points, parts, category, normals)
        if self.teach_from_segmentation:
            x = self.observe(points, normals)[0]
        else:
            x = taught_features(list(parts), category)
        self.learner.learn_one(x, category)

    def teach_view(self, view: View) -> None:
        parts = [view.part_names[i] for i in view.parts]
        self.teach(view.points, parts, view.category, view.normals)

    def see(
        self,
        points: np.ndarray,
        kb=None,
        object_id: str = "o",
        normals: np.ndarray | None = None,
    ) -> Seen:
        """Segment, write part facts to ``kb`` (when given, in one transaction:
        the parts, the object-level look and the answer), predict and explain;
        ``normals``: the cloud's own surface normals, if it has them."""
        x, facts, (own, scores) = self.observe(points, normals)
        expl = explain_prediction(self.learner, x)
        text = explanation_text(expl, scores)
        if kb is not None:
            text += "".join(f"; {c}" for c in expert_citations(kb, x, expl.prediction))
            with kb.transaction(source="perception", note=f"seen: {object_id}") as tx:
                for f in facts:
                    tx.add_fact(object_id, "has_part", f.part, confidence=f.share)
                    tx.add_fact(f"{object_id}/{f.part}", "like", f.like, confidence=f.confidence)
                if "like" in x:
                    tx.add_fact(object_id, LOOKS_LIKE, x["like"])
                if expl.prediction is not None:
                    tx.add_fact(object_id, RECOGNISED, expl.prediction)
        return Seen(expl.prediction, facts, x, expl, text, own, scores)

    def save(self, directory: str | Path, kb, actor: str | None = None) -> None:
        """Segmenter blobs into ``directory`` (replaced whole,
        :func:`perception.model_files.replaced`; a directory holding anything but a
        saved segmenter is refused); AABL into ``kb`` framework ``see:aabl``, logged
        under ``actor``, with one ``part_model`` fact per (category, part) label
        naming its blob in the same transaction (:mod:`perception.model_facts`), so
        that ``kb undo`` takes both back (:mod:`perception.model_sync`). The blobs the
        KB's facts name are kept in ``directory``."""
        directory = Path(directory).resolve()
        self.check_target(directory)
        self.check_kb(kb, directory)
        named = named_blobs(kb, directory, PART_MODEL)
        with model_files.replaced(directory, keep=named) as staging:
            blobs = self.segmenter.save(staging)
        current = {(part_subject(*label), PART_MODEL): str(directory / path.name)
                   for label, path in blobs.items()}  # fmt: skip
        changes = fact_changes(kb, directory, current, (PART_MODEL,))
        self.learner.save(kb, FRAMEWORK, actor, also=lambda tx: changes.write(tx, FRAMEWORK))

    def known(self) -> dict[str, list[str]]:
        """The categories taught, in teaching order, each with its parts."""
        return known_parts(self.segmenter.labels)

    def known_text(self) -> str:
        """:meth:`known` in words: ``mug (body, handle); cup (body)``."""
        return known_text(self.known())

    @classmethod
    def check_target(cls, directory: str | Path) -> None:
        """Refuse a save target that exists and is neither empty nor a saved segmenter."""
        model_files.check_target(directory, cls.saved_in(directory), "part segmenter")

    @classmethod
    def check_kb(cls, kb, directory: str | Path) -> None:
        """Refuse to save the recogniser of ``directory`` into a KB that holds
        another's (:class:`FileExistsError`): a KB holds one part recogniser, whose
        AABL is its ``see:aabl`` framework, the one an expert's arguments (§6.1)
        attack. The other is the one whose segmenter's blobs the KB's live facts
        name, in a folder that still holds it (one moved here holds none there)."""
        directory = Path(directory).resolve()
        others = sorted(d for d in _recogniser_folders(kb) if d != directory and cls.saved_in(d))
        if others:
            raise FileExistsError(
                f"the KB already holds the part recogniser saved in {others[0]} (its AABL is "
                f"the framework {FRAMEWORK}), and a KB holds one; give {directory} a KB of "
                f"its own, or teach the one in {others[0]}"
            )

    @staticmethod
    def saved_in(directory: str | Path) -> bool:
        """Whether ``directory`` holds a saved segmenter: a ``parts.json`` with the
        segmenter's configuration, not the part listing ``seewhy data synth`` writes
        under the same name."""
        header = Path(directory) / "parts.json"
        try:
            return "config" in json.loads(header.read_text())
        except (OSError, ValueError, TypeError):
            return False

    @classmethod
    def load(cls, directory: str | Path, kb, clean: bool = True) -> Recogniser:
        return cls(PartSegmenter.load(directory), AABL.load(kb, FRAMEWORK), clean)

    @classmethod
    def teach_saved(
        cls,
        directory: str | Path,
        kb,
        category: str,
        clouds: Iterable[tuple[np.ndarray, list[str], np.ndarray | None]],
        actor: str | None = None,
    ) -> Recogniser:
        """Teach the recogniser saved in ``directory`` (segmenter) and ``kb`` (AABL)
        that each cloud (points, each point's part, normals or None) is a
        ``category``, then save both (§6.4 open-ended: new categories and parts at
        any time). With no segmenter in ``directory`` yet, a new recogniser is
        taught, unless ``kb`` already holds one's AABL: that pair is refused
        (:class:`FileExistsError`) rather than the KB's AABL replaced by one that
        knows this category only. A segmenter that knows no label (its teaches
        were undone, which leaves no AABL either) is taught afresh, keeping its
        settings. All of it runs under
        :func:`perception.model_files.updating`. Returns the recogniser as saved."""
        category = category.strip()
        if not category:
            raise ValueError("the category must not be empty")
        cls.check_target(directory)
        with model_files.updating(directory):
            if cls.saved_in(directory):
                try:
                    recogniser = cls.load(directory, kb)
                except NotFoundError:
                    if not PartSegmenter.saved_labels(directory):  # every teach undone
                        recogniser = cls(PartSegmenter.load(directory))
                    else:
                        raise NotFoundError(
                            f"{directory} holds a part segmenter, but the KB has no "
                            f"{FRAMEWORK} (its AABL); teach with the KB it was saved with"
                        ) from None
            elif _holds_aabl(kb):
                saved = ", ".join(map(str, sorted(_recogniser_folders(kb)))) or "a folder"
                raise FileExistsError(
                    f"the KB already holds a part recogniser's AABL ({FRAMEWORK}), saved with "
                    f"the segmenter in {saved}, but {directory} holds no segmenter; give the "
                    "--model it was saved with"
                )
            else:
                recogniser = cls()
            for points, parts, normals in clouds:
                recogniser.teach(points, parts, category, normals)
            recogniser.save(directory, kb, actor)
        return recogniser
