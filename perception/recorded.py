"""What the KB remembers of each recognition, and why its answer holds now.

``seewhy see`` (:meth:`perception.recognise.Recogniser.see`) writes, in one
transaction, the part facts of a cloud (``o has_part handle``, ``o/handle like
mug``), the object-level look (``o looks_like mug``) and the answer (``o
recognised_as mug``); ``seewhy perceive ask`` writes ``o like_category bowl``.
:func:`recognitions` reads back each object's latest recognition from those
facts; :func:`explain_recorded` rebuilds its AABL instance (§6.5.3: the part
facts are AABL's features) and explains it with the arguments the KB holds
*now*, so an expert's argument added since (§6.1) shows in the answer without
the cloud being seen again. A Local-HDP answer is explained by what was
recorded with it: every category's per-word bound (``o local_hdp_bounds {…}``)
and the summary of its keypoint evidence (``o local_hdp_evidence {…}``).

The facts of a recognition are the object's facts after its previous
``recognised_as`` fact up to this one (ids grow with time).
"""

from __future__ import annotations

import json
from collections import defaultdict
from dataclasses import dataclass

from kb.errors import NotFoundError
from learners.aabl import AABL
from learners.explain import PredictionExplanation, explain_prediction
from perception.agent import LIKE_CATEGORY, LOCAL_HDP_BOUNDS, LOCAL_HDP_EVIDENCE, Answer
from perception.recognise import (
    FRAMEWORK,
    LOOKS_LIKE,
    RECOGNISED,
    PartFact,
    expert_citations,
    explanation_text,
    features,
)
from perception.word_evidence import summary_text


@dataclass(frozen=True)
class Recognition:
    """One object's latest recognition as the KB recorded it."""

    object_id: str
    category: str
    fact_id: int
    parts: list[PartFact]
    looks_like: str | None
    """The object-level look; None for recognitions recorded before it was kept."""

    def instance(self) -> dict[str, str]:
        """The AABL instance the recognition was made from (:func:`features`)."""
        return features(self.parts, self.looks_like)

    def parts_text(self) -> str:
        """``handle like a mug (share 0.21, confidence 0.93); body like a mug (…)``."""
        return "; ".join(
            f"{p.part} like a {p.like} (share {p.share:.2f}, confidence {p.confidence:.2f})"
            for p in self.parts
        )


def recognitions(facts: list[dict]) -> dict[str, Recognition]:
    """Each recognised object's latest recognition (``facts`` as ``KnowledgeBase.facts``
    returns them, oldest first), in one pass over the facts grouped by object."""
    by_object: dict[str, list[dict]] = defaultdict(list)
    for f in facts:
        part_of = f["predicate"] == "like" and "/" in f["subject"]
        by_object[f["subject"].rpartition("/")[0] if part_of else f["subject"]].append(f)
    found = {}
    for obj, own in by_object.items():
        answers = [f for f in own if f["subject"] == obj and f["predicate"] == RECOGNISED]
        if not answers:
            continue
        after = answers[-2]["id"] if len(answers) > 1 else 0
        window = [f for f in own if after < f["id"] < answers[-1]["id"]]
        likes = {f["subject"].rpartition("/")[2]: f for f in window if f["predicate"] == "like"}
        parts = [
            PartFact(
                part,
                likes[part]["object"],
                likes[part]["confidence"] or 0.0,
                f["confidence"] or 0.0,
            )
            for f in window
            if f["predicate"] == "has_part" and (part := f["object"]) in likes
        ]
        looks = [f["object"] for f in window if f["predicate"] == LOOKS_LIKE]
        found[obj] = Recognition(
            obj, answers[-1]["object"], answers[-1]["id"], parts, looks[-1] if looks else None
        )
    return dict(sorted(found.items(), key=lambda kv: kv[1].fact_id))


def local_hdp_answers(facts: list[dict]) -> dict[str, dict]:
    """Each object's latest Local-HDP answer (``like_category``, from ``seewhy
    perceive ask`` or the app's Categories page): the fact itself, by object,
    oldest answer first."""
    latest = {f["subject"]: f for f in facts if f["predicate"] == LIKE_CATEGORY}
    return dict(sorted(latest.items(), key=lambda kv: kv[1]["id"]))


@dataclass(frozen=True)
class RecordedExplanation:
    """Why ``object_id`` is what the KB recorded, as the KB's arguments say now."""

    object_id: str
    recorded: str
    method: str
    """``parts + AABL`` (``seewhy see``) or ``Local-HDP`` (``seewhy perceive ask``)."""
    text: str
    now: PredictionExplanation | None = None
    recognition: Recognition | None = None
    scores: dict[str, float] | None = None
    """A Local-HDP answer's recorded per-word bounds, best first."""

    def to_dict(self) -> dict:
        doc = {"object": self.object_id, "recorded": self.recorded, "method": self.method,
               "text": self.text}  # fmt: skip
        if self.scores is not None:
            doc["scores"] = self.scores
        if self.now is not None and self.recognition is not None:
            doc |= {
                "now": self.now.prediction,
                "instance": self.recognition.instance(),
                "explanation": self.now.to_dict(),
            }
        return doc


def explain_recorded(kb, object_id: str) -> RecordedExplanation:
    """Explain ``object_id``'s latest recorded recognition (:class:`NotFoundError`,
    listing the recognised objects, when the KB has none of it)."""
    facts = kb.facts()
    seen = recognitions(facts)
    if object_id in seen:
        rec = seen[object_id]
        learner = AABL.load(kb, FRAMEWORK)
        x = rec.instance()
        now = explain_prediction(learner, x)
        text = explanation_text(now)
        text += "".join(f"; {c}" for c in expert_citations(kb, x, now.prediction))
        if now.prediction != rec.category:
            cause = (
                "the KB's arguments have changed since"
                if rec.looks_like is not None
                else "its overall look was not recorded then, so only its parts count now"
            )
            text += f" (recorded as {rec.category}; {cause})"
        return RecordedExplanation(object_id, rec.category, "parts + AABL", text, now, rec)
    asked = [f for f in facts if f["subject"] == object_id and f["predicate"] == LIKE_CATEGORY]
    if asked:
        last = asked[-1]
        after = asked[-2]["id"] if len(asked) > 1 else 0
        recorded = {
            f["predicate"]: json.loads(f["object"])
            for f in facts
            if f["subject"] == object_id
            and f["predicate"] in (LOCAL_HDP_BOUNDS, LOCAL_HDP_EVIDENCE)
            and after < f["id"] < last["id"]
        }
        if LOCAL_HDP_BOUNDS in recorded:
            answer = Answer(recorded[LOCAL_HDP_BOUNDS])
            text = answer.text(object_id)
            if LOCAL_HDP_EVIDENCE in recorded:
                text += f"; {summary_text(recorded[LOCAL_HDP_EVIDENCE])}"
            return RecordedExplanation(
                object_id, last["object"], "Local-HDP", text, scores=answer.scores
            )
        conf = "" if last["confidence"] is None else f" (confidence {last['confidence']:.2f})"
        text = (
            f"{object_id}: {last['object']}{conf}: the {last['object']} Local-HDP model explained "
            "its visual words best; the bounds of the other categories were not recorded"
        )
        return RecordedExplanation(object_id, last["object"], "Local-HDP", text)
    known = sorted(set(seen) | set(local_hdp_answers(facts)))
    listed = ", ".join(known[:20]) + (" …" if len(known) > 20 else "") if known else "none"
    raise NotFoundError(f"no recognition of {object_id!r} in the KB; recognised: {listed}")
