"""Why a learner predicts what it predicts, in terms of its arguments.

ABL (thesis §2.4.6–2.4.7): the hypotheses that fired (Eq. 2.16–2.17) with
their weights and their grounded-extension certificate from
:func:`reasoning.explanation.explain` (no undefeated attacker); the competing
hypotheses whose precondition also holds but which are outside the grounded
extension, with the attackers that defeat them, or inside it but outweighed;
and the supporting weights of Eq. 2.9 for each behaviour.  When the AF has no
first guess the explanation is the second-guess scores (Algorithm 2.3).

AABL (thesis §3.4): the supporting nodes that fired for each behaviour, and
the instance's combinations that were pruned (marked) for supporting more than
one behaviour.

Both: the instance's feature values that the learner never met while learning
(``unseen``), which no argument can use, with what it did meet (``hints``); an
instance made only of them gets the second guess.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace
from typing import Any

from learners.aabl import AABL
from learners.abl import ABL
from learners.base import Instance, items_of, submasks
from reasoning import grounded
from reasoning.explanation import explain
from reasoning.weighted import support_scores


@dataclass(frozen=True)
class PredictionExplanation:
    """A prediction and its reasons (JSON-ready through :meth:`to_dict`)."""

    learner: str
    instance: dict[str, Any]
    prediction: str | None
    source: str
    fired: list[dict[str, Any]] = field(default_factory=list)
    defeated: list[dict[str, Any]] = field(default_factory=list)
    outweighed: list[dict[str, Any]] = field(default_factory=list)
    scores: dict[str, float] = field(default_factory=dict)
    unseen: list[str] = field(default_factory=list)
    hints: list[str] = field(default_factory=list)
    """For unseen values and an empty instance: what the learner did learn from."""

    def to_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent, ensure_ascii=False)

    def to_text(self) -> str:
        lines = [f"{self.learner} predicts {self.prediction} ({self.source} guess)"]
        for f in self.fired:
            weight = "" if f.get("weight") is None else f" : {f['weight']:.3g}"
            lines.append(f"  fired: {f['argument']}{weight}")
            lines += [f"    {line}" for line in f.get("why", "").splitlines()]
        for d in self.defeated:
            lines.append(f"  defeated: {d['argument']} by {', '.join(d['by'])}")
        for o in self.outweighed:
            lines.append(f"  outweighed: {o['argument']} : {o['weight']:.3g}")
        if self.scores:
            parts = ", ".join(f"{b} {w:g}" for b, w in self.scores.items())
            lines.append(f"  supporting weights (Eq. 2.9): {parts}")
        if self.unseen:
            unseen = ", ".join(self.unseen)
            lines.append(f"  never seen while learning (no argument uses them): {unseen}")
        lines += [f"    {hint}" for hint in self.hints]
        return "\n".join(lines)


def _abl(learner: ABL, x: Instance) -> PredictionExplanation:
    guess = learner.predict_ranked(x)
    af, hyps = learner.argumentation_framework()
    ge = grounded(af)
    mask = learner.vocab.mask(items_of(x), grow=False)
    fired_names = set(guess.fired)
    fired, defeated, outweighed = [], [], []
    for name, h in hyps.items():
        if h.pre & ~mask:
            continue
        if name in fired_names:
            e = explain(af, name, "GR", "credulous")
            fired.append(
                {
                    "argument": name,
                    "weight": h.weight,
                    "why": e.to_text(),
                    "certificate": e.to_dict(),
                }
            )
        elif name in ge:
            outweighed.append({"argument": name, "weight": h.weight})
        else:
            e = explain(af, name, "GR", "credulous")
            defeated.append({"argument": name, "weight": h.weight, "by": list(e.attackers)})
    support = {}
    for s in submasks(mask):
        for b in learner.behaviours:
            w = learner.weights[b].get(s)
            if w:
                support[(learner.vocab.label(s), b)] = w
    scores = support_scores(learner.behaviours, {c for c, _ in support}, support)
    return PredictionExplanation(
        learner.kind, dict(x), guess.choice, guess.source, fired, defeated, outweighed, scores
    )


def _aabl(learner: AABL, x: Instance) -> PredictionExplanation:
    guess = learner.predict_ranked(x)
    label = learner.vocab.label
    fired = [
        {"argument": f"{label(c)} → {b}", "weight": None, "why": f"{label(c)} supports only {b}"}
        for c, b in learner.matching(x)
    ]
    bits = learner.vocab.bits(items_of(x), grow=False)
    combs = [c for size in range(1, learner.max_size + 1) for c in learner.combs(bits, size)]
    defeated = [
        {"argument": label(c), "by": ["pruned: supported more than one behaviour"]}
        for c in combs
        if c in learner.marked
    ]
    scores: dict[str, float] = {}
    for b in guess.first:
        scores[b] = scores.get(b, 0) + 1
    return PredictionExplanation(
        learner.kind, dict(x), guess.choice, guess.source, fired, defeated, [], scores
    )


def _hints(learner: ABL | AABL, x: Instance, unseen: list[str]) -> list[str]:
    """What the learner met while learning, for each unseen value's feature (its
    values, or the features if it never met this one) and for an empty instance."""
    values: dict[str, list[str]] = {}
    for name in learner.vocab.items:
        feature, _, value = name.partition("=")
        values.setdefault(feature, []).append(value)
    features = ", ".join(sorted(values)) or "nothing yet"
    hints = [] if x else [f"no feature value given; it learned from {features}"]
    for feature in dict.fromkeys(name.partition("=")[0] for name in unseen):
        if feature in values:
            hints.append(f"{feature} took {', '.join(sorted(values[feature]))} while learning")
        else:
            hints.append(f"it met no feature {feature}; it learned from {features}")
    return hints


def explain_prediction(learner: ABL | AABL, x: Instance) -> PredictionExplanation:
    """Why ``learner`` predicts what it does for ``x`` (see the module docstring)."""
    unseen = [i for i in items_of(x) if i not in learner.vocab.bit]
    explanation = _abl(learner, x) if isinstance(learner, ABL) else _aabl(learner, x)
    return replace(explanation, unseen=unseen, hints=_hints(learner, x, unseen))
