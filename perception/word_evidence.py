"""Where on a view Local-HDP's answer comes from: each keypoint's visual word,
weighed by how much likelier it is under the answer's model than under the
runner-up's.

Local-HDP decides by the per-word variational bound of the whole view (§4.3.5).
That bound does not split into terms a person could point at, because the view's
topic proportions are fitted to all of its words together (the document step,
Eq. 4.5–4.7). The evidence here uses each category model's predictive word
distribution instead,

    p(w | c) = Σ_k E_q[β_k] E_q[φ_kw],

the corpus-level topic weights β (the top-level sticks of Eq. 4.1) times the
topics' word distributions φ (E_q[φ_kw] = λ_kw / Σ_w' λ_kw'). It is therefore an
explanation of the answer, not the answer itself: when the keypoints' words,
counted one by one, lean the other way, the text says so.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from perception.hdp import OnlineHDP
from perception.local_hdp import LocalHDP

#: Nats under which a word is about as likely under either model ("either").
NEUTRAL = 0.1


def word_log_probs(model: OnlineHDP) -> np.ndarray:
    """log p(w | c) for every visual word w under one category's model (V,)."""
    phi = model.lam / model.lam.sum(axis=1, keepdims=True)
    return np.log(model.topic_weights() @ phi)


@dataclass(frozen=True)
class WordEvidence:
    """The keypoints of a view and each one's evidence for ``best`` over ``second``:
    log p(w | best) − log p(w | second) of its visual word, in nats."""

    best: str
    second: str
    keypoints: np.ndarray
    evidence: np.ndarray

    @property
    def names(self) -> tuple[str, str, str]:
        """What a keypoint leans to: ``like a <best>``, ``like a <second>``, ``either``."""
        return f"like a {self.best}", f"like a {self.second}", "either"

    def leaning(self) -> list[str]:
        """Per keypoint, one of :attr:`names`."""
        best, second, either = self.names
        return [best if e > NEUTRAL else second if e < -NEUTRAL else either
                for e in self.evidence]  # fmt: skip

    def counts(self) -> tuple[int, int]:
        """How many keypoints lean to ``best`` and to ``second`` (beyond ``NEUTRAL``)."""
        return int((self.evidence > NEUTRAL).sum()), int((self.evidence < -NEUTRAL).sum())

    @property
    def per_keypoint(self) -> float:
        """The mean evidence (nats per keypoint); positive favours ``best``."""
        return float(self.evidence.mean()) if len(self.evidence) else 0.0

    def text(self) -> str:
        """``of its 120 keypoints, 70 have visual words likelier under bowl …``"""
        return summary_text(self.to_dict())

    def to_dict(self) -> dict:
        for_best, for_second = self.counts()
        return {"best": self.best, "second": self.second, "keypoints": len(self.evidence),
                "for_best": for_best, "for_second": for_second,
                "nats_per_keypoint": self.per_keypoint}  # fmt: skip


def summary_text(summary: dict) -> str:
    """The sentence of a :meth:`WordEvidence.to_dict` summary (also as the KB keeps it)."""
    best, second, mean = summary["best"], summary["second"], summary["nats_per_keypoint"]
    line = (
        f"of its {summary['keypoints']} keypoints, {summary['for_best']} have visual words "
        f"likelier under {best} and {summary['for_second']} under {second}; one by one, the "
        f"words favour {best if mean >= 0 else second} by {abs(mean):.3f} nats per keypoint"
    )
    if mean < 0:
        line += (
            f", yet {best} wins on the view as a whole, where each model fits its "
            "topic proportions to all the view's words together"
        )
    return line


def weigh(
    learner: LocalHDP, scores: dict[str, float], words: np.ndarray, keypoints: np.ndarray
) -> WordEvidence | None:
    """The evidence of a view's keypoints (``words``: each one's visual word) for
    the best of ``scores`` (category → bound) over the runner-up; None with fewer
    than two categories."""
    if len(scores) < 2:
        return None
    best, second = sorted(scores, key=scores.__getitem__, reverse=True)[:2]
    lp = [word_log_probs(learner.models[c]) for c in (best, second)]
    return WordEvidence(best, second, keypoints, lp[0][words] - lp[1][words])
