"""Open-ended part segmentation with a simulated teacher (thesis §6.5.2, Table 6.3).

The protocol is Kasaei et al.'s (as in :mod:`perception.teacher`, thesis
§4.4.3) with the part task of §6.5.2 in place of category recognition:

* Categories and their views are shuffled once per experiment
  (:func:`perception.teacher.experiment_order`, so every method sees the same
  order). A category is *introduced* by teaching three randomly selected views
  with all their parts (§6.5.2: "the simulated teacher presents three randomly
  selected object views of the corresponding category").
* Test-then-train: the teacher then shows unseen views of the learned
  categories in turn; the agent segments each with its category known (the
  ShapeNet-style part task), and the teacher scores the view's part-wise mIoU.
  A view segmented with mIoU below τ is a *wrong segmentation*, and the teacher
  corrects it by teaching that view's true parts (§6.5.2: "in case of wrong
  segmentation of an object by the model, the correcting feedback is sent").
* The teacher keeps the mIoU of the last 3n answers since the latest
  introduction, n = the number of learned **categories** (§6.5.2: "a sliding
  window of size 3n, where n is the number of learned categories"). Once at
  least 3n answers are in and their mean reaches τ = 0.75, the latest category
  counts as learned and the next is introduced. The experiment stops when no
  category is left ("lack of data"), when 100 iterations pass without reaching
  τ ("breakpoint"), or when the learned categories run out of unseen views
  ("out of views").

Metrics (§6.5.2): #CI — the question/correction iterations, i.e. every
test-then-train step (as Kasaei's QCI; Table 6.3's #CI grows with the number
of categories learned, so it counts iterations, not only the corrections,
which are reported separately as ``corrections``); #LP — the parts of the
learned categories that have a model; AIP — the views stored (taught or
corrected) per learned part, averaged over those parts; mIoU — the mean of
the view mIoUs over all the experiment's test-then-train predictions.

With a ``clean`` function (the SDT-BP clean-up, :func:`perception.recognise.cleanup`)
the same predictions are also scored after it — ``miou_cleanup``, counted
separately as the issue asks: the teacher still judges and corrects the raw
segmentation, so the run itself is the same with or without it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from perception.parts import PartSegmenter, Segmentation, mean_iou
from perception.synthetic import View
from perception.teacher import experiment_order, teaching_loop


@dataclass
class PartExperimentResult:
    """One open-ended part-segmentation experiment; ``curve`` holds
    (iteration, learned categories, view mIoU, corrected) per question."""

    ci: int
    corrections: int
    lp: int
    lc: int
    categories: int
    aip: float
    miou: float
    stop: str
    order: list[str]
    stored: dict[tuple[str, str], int]
    curve: list[tuple[int, int, float, bool]] = field(repr=False)
    miou_cleanup: float | None = None

    def summary(self) -> dict[str, float | int | str]:
        return {
            "ci": self.ci,
            "corrections": self.corrections,
            "lp": self.lp,
            "lc": self.lc,
            "categories": self.categories,
            "aip": self.aip,
            "miou": self.miou,
            "stop": self.stop,
        } | ({} if self.miou_cleanup is None else {"miou_cleanup": self.miou_cleanup})


def _parts_of_view(view: View) -> list[str]:
    return [view.part_names[i] for i in np.unique(view.parts)]


Cleanup = Callable[[np.ndarray, Segmentation], Segmentation]
"""A label clean-up of a segmented cloud, ``clean(points, segmentation)``."""


def _miou(view: View, seg: Segmentation) -> float:
    predicted = [part for _, part in seg.point_parts()]
    truth = [view.part_names[i] for i in view.parts]
    return mean_iou(truth, predicted, view.part_names)


def view_scores(
    segmenter: PartSegmenter, view: View, clean: Cleanup | None = None
) -> tuple[float, float | None]:
    """Part-wise mIoU of ``view`` segmented with its category known, and of the
    same segmentation after ``clean`` (``None`` without one)."""
    seg = segmenter.segment(view.points, view.category, view.normals)
    return _miou(view, seg), None if clean is None else _miou(view, clean(view.points, seg))


def run_part_experiment(
    segmenter: PartSegmenter,
    views: Sequence[View],
    seed: int,
    tau: float = 0.75,
    teach_views: int = 3,
    patience: int = 100,
    on_question: Callable[[], None] | None = None,
    clean: Cleanup | None = None,
) -> PartExperimentResult:
    """Run the §6.5.2 protocol on a fresh ``segmenter`` with ``views``; with
    ``clean``, also score every prediction after it (module notes)."""
    order, pool = experiment_order([v.category for v in views], seed)
    pool = {c: list(idx) for c, idx in pool.items()}
    stored: dict[tuple[str, str], int] = {}
    scores: list[float] = []
    cleaned: list[float] = []
    curve: list[tuple[int, int, float, bool]] = []

    def store(view: View) -> None:
        segmenter.teach_view(view)
        for part in _parts_of_view(view):
            stored[(view.category, part)] = stored.get((view.category, part), 0) + 1

    def introduce(cat: str) -> None:
        for _ in range(min(teach_views, len(pool[cat]))):
            store(views[pool[cat].pop()])

    def answer(cat: str, i: int) -> float:
        score, after = view_scores(segmenter, views[i], clean)
        if after is not None:
            cleaned.append(after)
        if score < tau:  # a wrong segmentation: the teacher corrects it
            store(views[i])
        return score

    def record(score: float, learned: int) -> None:
        scores.append(score)
        curve.append((len(scores), learned, score, score < tau))
        if on_question is not None:
            on_question()

    stop, learned = teaching_loop(order, pool, introduce, answer, tau, patience, record)
    counted = learned if stop == "lack of data" else learned[:-1]
    parts = [lab for lab in segmenter.labels if lab[0] in counted]
    return PartExperimentResult(
        ci=len(scores),
        corrections=sum(wrong for *_, wrong in curve),
        lp=len(parts),
        lc=len(counted),
        categories=len(order),
        aip=float(np.mean([stored[lab] for lab in parts])) if parts else 0.0,
        miou=float(np.mean(scores)) if scores else 0.0,
        stop=stop,
        order=order,
        stored=stored,
        curve=curve,
        miou_cleanup=None if clean is None else float(np.mean(cleaned)) if cleaned else 0.0,
    )


def summarise(results: Sequence[PartExperimentResult]) -> dict[str, dict[str, float]]:
    """Mean and standard deviation of #CI, corrections, #LP, #LC, AIP and mIoU
    (Table 6.3's Avg and ±std rows), and of the mIoU after the clean-up when
    every experiment measured it."""
    keys = ("ci", "corrections", "lp", "lc", "aip", "miou")
    if results and all(r.miou_cleanup is not None for r in results):
        keys += ("miou_cleanup",)
    return {
        k: {
            "mean": float(np.mean([getattr(r, k) for r in results])),
            "std": float(np.std([getattr(r, k) for r in results])),
        }
        for k in keys
    }
