"""The §6.5.2 simulated teacher for open-ended part segmentation (Table 6.3)."""

from __future__ import annotations

import numpy as np
import pytest

from perception.part_teacher import run_part_experiment, summarise
from perception.parts import PartSegmenter
from perception.recognise import cleanup
from perception.synthetic import generate_dataset

CATS = ["can", "knife"]  # 2 + 2 parts


@pytest.fixture(scope="module")
def views():
    return generate_dataset(CATS, per_category=3, views=3, seed=4)


def _consistent(res, seg: PartSegmenter, tau: float) -> None:
    assert res.ci == len(res.curve)
    assert res.corrections == sum(wrong for *_, wrong in res.curve)
    assert all(wrong == (score < tau) for _, _, score, wrong in res.curve)
    assert res.miou == pytest.approx(np.mean([s for _, _, s, _ in res.curve]))
    counted = res.order[: res.lc]
    learned_parts = [lab for lab in seg.labels if lab[0] in counted]
    assert res.lp == len(learned_parts)
    if learned_parts:
        assert res.aip == pytest.approx(np.mean([res.stored[lab] for lab in learned_parts]))


def test_an_easy_teacher_introduces_every_category_after_3n_answers(views) -> None:
    seg = PartSegmenter()
    res = run_part_experiment(seg, views, seed=0, tau=0.0)
    _consistent(res, seg, 0.0)
    assert res.stop == "lack of data" and res.lc == 2
    assert res.ci == 3 * 1 + 3 * 2  # window 3n, n = learned categories
    assert res.corrections == 0
    assert res.lp == 4 == len(seg.labels)
    assert all(1 <= n <= 3 for n in res.stored.values())  # three taught views each


def test_an_impossible_threshold_corrects_every_view_and_stops(views) -> None:
    seg = PartSegmenter()
    res = run_part_experiment(seg, views, seed=1, tau=1.01, patience=5)
    _consistent(res, seg, 1.01)
    assert res.stop == "breakpoint" and res.lc == 0 and res.lp == 0
    assert res.ci == 5 == res.corrections
    first = res.order[0]
    assert {c for c, _ in seg.labels} == {first}
    assert sum(res.stored[lab] for lab in seg.labels) >= 3 + 5  # taught + corrected


def test_the_real_threshold_learns_both_categories_and_corrects_only_bad_views() -> None:
    views = generate_dataset(["lamp", "plate"], per_category=3, views=3, seed=4)  # 3 + 2 parts
    results = []
    for seed in (0, 1):
        seg = PartSegmenter()
        res = run_part_experiment(seg, views, seed=seed)
        _consistent(res, seg, 0.75)
        results.append(res)
    assert all(r.lc == 2 and r.lp == 5 for r in results)
    assert all(r.miou > 0.75 and r.corrections < r.ci for r in results)
    table = summarise(results)
    assert table["lp"] == {"mean": 5.0, "std": 0.0}
    assert table["ci"]["mean"] >= 9


def test_the_clean_up_is_scored_apart_and_leaves_the_run_unchanged(views) -> None:
    """With ``clean`` every prediction is also scored after it; the teacher still
    judges the raw segmentation, so the run (answers, corrections) is the same."""
    plain = run_part_experiment(PartSegmenter(), views, seed=2)
    seen: list[int] = []

    def clean(points, seg):
        seen.append(len(points))
        return cleanup(points, seg)

    cleaned = run_part_experiment(PartSegmenter(), views, seed=2, clean=clean)
    assert plain.miou_cleanup is None and "miou_cleanup" not in plain.summary()
    assert cleaned.curve == plain.curve and cleaned.miou == plain.miou
    assert len(seen) == cleaned.ci
    assert 0.0 <= cleaned.miou_cleanup <= 1.0
    assert cleaned.miou_cleanup != cleaned.miou  # the clean-up relabels some points
    assert "miou_cleanup" in summarise([cleaned, cleaned])
    assert "miou_cleanup" not in summarise([cleaned, plain])
