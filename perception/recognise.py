"""Explain what you see: parts → KB facts → AABL category → explanation (thesis §6.5.3).

:class:`Recogniser` segments a cloud into parts (:mod:`perception.parts`),
optionally cleans the keypoint labels up with SDT-BP (chapter 5) under a Potts
cost on the k-NN graph of the keypoints (data cost = −log likelihood, relative
to each keypoint's best label), turns the segmentation into part features
``has_<part> = like_<category>`` (§6.5.3: "these segmented parts labels are
used as the features") plus the object-level ``like = <category>`` (the
category most keypoints were labelled with), writes one fact per part to the KB (``o has_part
handle``, object ``like mug``, confidence = the share of that part's keypoints
that agree), and lets AABL (chapter 3) name the category. The explanation is
built from :func:`learners.explain.explain_prediction`: the supporting nodes
that fired for the answer, the rival categories that also had support, and the
part combinations pruned for supporting more than one category, and — given
the KB — the expert arguments (§6.1) that concluded the answer, with their
authors. :func:`occlude` is the random rotation and plane cut of §6.5.3.1.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from kb.errors import NotFoundError
from learners.aabl import AABL
from learners.base import items_of
from learners.explain import PredictionExplanation, explain_prediction
from perception.parts import PartSegmenter, Segmentation, propagate
from perception.sdtbp import belief_propagation, knn_graph
from perception.synthetic import View

FRAMEWORK = "see:aabl"
"""KB framework that holds the recogniser's AABL model."""


def cleanup(points: np.ndarray, seg: Segmentation, k: int = 8, weight: float = 2.0) -> Segmentation:
    """SDT-BP (dynamic B_conf) with a Potts cost ``weight``·[f_p ≠ f_q] on the
    k-NN graph of the keypoints; data cost = best log-likelihood − log-likelihood."""
    keys = points[seg.keypoints]
    data = seg.loglik.max(axis=1, keepdims=True) - seg.loglik
    graph = knn_graph(keys, min(k, len(keys) - 1))
    labels = belief_propagation(data, graph, cost="potts", weight=weight, pruning="dynamic").labels
    return Segmentation(
        seg.labels, propagate(points, seg.keypoints, labels), seg.keypoints, labels, seg.loglik
    )


@dataclass(frozen=True)
class PartFact:
    """One segmented part: ``part`` looks like that part of ``like``."""

    part: str
    like: str
    confidence: float
    share: float


def part_facts(seg: Segmentation, min_share: float = 0.05) -> list[PartFact]:
    """Parts holding at least ``min_share`` of the keypoints; each is ``like`` the
    category most of its keypoints came from (confidence = that fraction)."""
    by_part: dict[str, Counter[str]] = {}
    for i in seg.keypoint_labels:
        category, part = seg.labels[i]
        by_part.setdefault(part, Counter())[category] += 1
    total = len(seg.keypoint_labels)
    out = []
    for part, votes in by_part.items():
        n = sum(votes.values())
        if n / total >= min_share:
            like, top = votes.most_common(1)[0]
            out.append(PartFact(part, like, top / n, n / total))
    return sorted(out, key=lambda f: -f.share)


def features(seg: Segmentation, facts: list[PartFact]) -> dict[str, str]:
    """AABL instance: ``has_<part>`` → ``like_<category>`` for each part fact, and
    ``like`` → the category most keypoints were labelled with (the object-level
    "like category" fact)."""
    votes = Counter(seg.labels[i][0] for i in seg.keypoint_labels)
    x = {f"has_{f.part}": f"like_{f.like}" for f in facts}
    return x | {"like": votes.most_common(1)[0][0]}


def _phrase(item: str) -> str:
    """``has_handle=like_mug`` → ``a handle like a mug``."""
    name, _, value = item.partition("=")
    if name == "like":
        return f"the look of a {value} overall"
    return f"a {name.removeprefix('has_')} like a {value.removeprefix('like_')}"


def explanation_text(expl: PredictionExplanation) -> str:
    """Text like: mug: it has a handle like a mug; 'cup' lost (…); not evidence: …."""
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
    return text


def occlude(points: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """§6.5.3.1: rotate randomly in 3D, then drop the points left of a plane
    parallel to yz at a random x in [min + (max−min)/4, max − (max−min)/4]."""
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    rotated = points @ (q * np.sign(np.diag(r)))
    x = rotated[:, 0]
    lo, hi = x.min(), x.max()
    cut = rng.uniform(lo + (hi - lo) / 4, hi - (hi - lo) / 4)
    return rotated[x >= cut]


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


@dataclass(frozen=True)
class Seen:
    """The answer of :meth:`Recogniser.see`."""

    category: str | None
    facts: list[PartFact]
    explanation: PredictionExplanation
    text: str
    segmentation: Segmentation


@dataclass
class Recogniser:
    """Part segmenter + optional SDT-BP clean-up + AABL over part features."""

    segmenter: PartSegmenter = field(default_factory=PartSegmenter)
    learner: AABL = field(default_factory=lambda: AABL(max_size=2, seed=0))
    clean: bool = True

    def segment(self, points: np.ndarray) -> Segmentation:
        seg = self.segmenter.segment(points)
        return cleanup(points, seg) if self.clean else seg

    def teach(self, points: np.ndarray, parts: list[str], category: str) -> None:
        """Teach the parts of a labelled cloud, then AABL its category from the
        segmentation the updated segmenter gives it (open-ended: new categories
        and parts at any time)."""
        self.segmenter.teach(points, parts, category)
        seg = self.segment(points)
        self.learner.learn_one(features(seg, part_facts(seg)), category)

    def teach_view(self, view: View) -> None:
        self.teach(view.points, [view.part_names[i] for i in view.parts], view.category)

    def see(self, points: np.ndarray, kb=None, object_id: str = "o") -> Seen:
        """Segment, write part facts to ``kb`` (when given), predict and explain."""
        seg = self.segment(points)
        facts = part_facts(seg)
        x = features(seg, facts)
        expl = explain_prediction(self.learner, x)
        text = explanation_text(expl)
        if kb is not None:
            text += "".join(f"; {c}" for c in expert_citations(kb, x, expl.prediction))
            for f in facts:
                kb.add_fact(object_id, "has_part", f.part, confidence=f.share)
                kb.add_fact(f"{object_id}/{f.part}", "like", f.like, confidence=f.confidence)
            if expl.prediction is not None:
                kb.add_fact(object_id, "recognised_as", expl.prediction)
        return Seen(expl.prediction, facts, expl, text, seg)

    def save(self, directory: str | Path, kb) -> None:
        """Segmenter blobs into ``directory``; AABL into ``kb`` framework ``see:aabl``."""
        self.segmenter.save(directory)
        self.learner.save(kb, FRAMEWORK)

    @classmethod
    def load(cls, directory: str | Path, kb, clean: bool = True) -> Recogniser:
        return cls(PartSegmenter.load(directory), AABL.load(kb, FRAMEWORK), clean)
