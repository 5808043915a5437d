"""The simulated teacher of thesis §4.4.3 (Kasaei et al.'s open-ended protocol).

Categories and their views are shuffled once per experiment (the same order
for every method). The teacher introduces a category by teaching three of its
views, then asks about unseen views of the learned categories in turn
(test-then-train: a wrong answer is followed by ``correct``). After each
question it computes the accuracy over the last 3n answers since the latest
introduction (n = learned categories); once at least 3n answers are in and
that accuracy reaches τ, the latest category counts as learned and the next
is introduced. The experiment stops when no category is left ("lack of
data"), when 100 questions pass without reaching τ ("breakpoint"), or when the
learned categories run out of unseen views.

Metrics: #QCI (questions asked), #LC (learned categories), AIC (views stored
— taught or corrected — per introduced category) and GCA (share of right answers
over the whole experiment).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from perception.features import Features


class Learner(Protocol):
    def teach(self, x: Features, label: str) -> None: ...
    def correct(self, x: Features, label: str) -> None: ...
    def ask(self, x: Features) -> tuple[str | None, dict[str, float]]: ...


@dataclass
class ExperimentResult:
    """One open-ended experiment; ``curve`` holds (qci, learned, global accuracy)
    after each question."""

    qci: int
    lc: int
    categories: int
    aic: float
    gca: float
    stop: str
    stored: dict[str, int]
    curve: list[tuple[int, int, float]] = field(repr=False)

    def summary(self) -> dict[str, float | int | str]:
        return {
            "qci": self.qci,
            "lc": self.lc,
            "categories": self.categories,
            "aic": self.aic,
            "gca": self.gca,
            "stop": self.stop,
        }


def experiment_order(labels: Sequence[str], seed: int) -> tuple[list[str], dict[str, list[int]]]:
    """The shuffled category order and per-category shuffled view indices."""
    rng = np.random.default_rng(seed)
    cats = sorted(set(labels))
    order = [cats[i] for i in rng.permutation(len(cats))]
    views = {c: [i for i, lab in enumerate(labels) if lab == c] for c in cats}
    return order, {c: [views[c][i] for i in rng.permutation(len(views[c]))] for c in cats}


def teaching_loop(
    order: Sequence[str],
    pool: dict[str, list[int]],
    introduce: Callable[[str], None],
    answer: Callable[[str, int], float],
    tau: float,
    patience: int,
    on_answer: Callable[[float, int], None],
) -> tuple[str, list[str]]:
    """The §4.4.3 protocol, shared by the category teacher and the part teacher
    (:mod:`perception.part_teacher`).

    ``introduce(cat)`` teaches a new category's first views (taken from
    ``pool[cat]``); ``answer(cat, i)`` asks about unseen view ``i`` of a learned
    category, corrects the learner when needed and returns the score the window
    averages (1 / 0 for a right / wrong category, a view's mIoU for parts).
    After each answer ``on_answer(score, learned)`` gets the number of
    categories that count as learned. Returns the stop reason and the
    categories introduced, in order."""
    learned: list[str] = []
    remaining = list(order)

    def start(cat: str) -> None:
        introduce(cat)
        learned.append(cat)

    start(remaining.pop(0))
    window: list[float] = []
    turn = 0
    while True:
        live = [c for c in learned if pool[c]]
        if not live:
            return "out of views", learned
        cat = live[turn % len(live)]
        turn += 1
        window.append(answer(cat, pool[cat].pop()))
        n = len(learned)
        reached = len(window) >= 3 * n and float(np.mean(window[-3 * n :])) >= tau
        on_answer(window[-1], n - (not reached))
        if reached:
            if not remaining:
                return "lack of data", learned
            start(remaining.pop(0))
            window = []
        elif len(window) >= patience:
            return "breakpoint", learned


def run_experiment(
    learner: Learner,
    features: Sequence[Features],
    labels: Sequence[str],
    seed: int,
    tau: float = 0.67,
    teach_views: int = 3,
    patience: int = 100,
    on_question: Callable[[], None] | None = None,
) -> ExperimentResult:
    """Run the §4.4.3 protocol on ``learner`` with views ``features`` / ``labels``."""
    order, pool = experiment_order(labels, seed)
    pool = {c: list(v) for c, v in pool.items()}
    stored = {c: 0 for c in order}
    scores: list[float] = []
    curve: list[tuple[int, int, float]] = []

    def introduce(cat: str) -> None:
        for _ in range(min(teach_views, len(pool[cat]))):
            learner.teach(features[pool[cat].pop()], cat)
            stored[cat] += 1

    def answer(cat: str, i: int) -> float:
        guess, _ = learner.ask(features[i])
        if guess != cat:
            learner.correct(features[i], cat)
            stored[cat] += 1
        return float(guess == cat)

    def record(score: float, learned: int) -> None:
        scores.append(score)
        curve.append((len(scores), learned, sum(scores) / len(scores)))
        if on_question is not None:
            on_question()

    stop, learned = teaching_loop(order, pool, introduce, answer, tau, patience, record)
    asked, right = len(scores), sum(scores)
    lc = len(learned) - (stop != "lack of data")
    n_stored = sum(stored[c] for c in learned)
    return ExperimentResult(
        asked,
        lc,
        len(order),
        n_stored / max(len(learned), 1),
        right / max(asked, 1),
        stop,
        stored,
        curve,
    )
