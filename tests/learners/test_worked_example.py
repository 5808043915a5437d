"""Thesis §2.4.1 / §3.4.1: the Table 2.1 (= Table 3.1) stream, step by step."""

from __future__ import annotations

from learners.aabl import AABL
from learners.abl import ABL
from learners.scenarios import table_2_1_stream


def _trace(learner) -> list[tuple[tuple[str, ...], tuple[str, ...], str]]:
    """Per instance: first-guess candidates, second guesses, best behaviour."""
    rows = []
    for x, y in table_2_1_stream():
        g = learner.predict_ranked(x)
        rows.append((g.first, g.second, y))
        learner.learn_one(x, y)
    return rows


def test_abl_counts_match_the_thesis_step_by_step():
    rows = _trace(ABL())
    first = [r[0] for r in rows]
    # hand-derived from Algorithms 2.1–2.5 (threshold 0.4, W / max W):
    assert first == [
        (), ("Push",), (), ("Push",), ("Alt",), ("Ask",), ("Push",),
        ("Alt",), ("Ask",), ("Push",), ("Alt",), (), (),
    ]  # fmt: skip
    correct = sum(1 for f, _, y in rows if f and f[0] == y)
    wrong = sum(1 for f, _, y in rows if f and f[0] != y)
    none = sum(1 for f, _, _ in rows if not f)
    assert (correct, wrong, none) == (7, 2, 4)  # §2.4.1: seven correct, two wrong
    # Fig. 2.9: for 12:Y-P the AF has no guess; the BAF suggests Alt and Ask.
    assert set(rows[11][1]) == {"Alt", "Ask"}


def test_abl_hypothesis_weight_b_alt_is_two_quarters():
    learner = ABL()
    for x, y in table_2_1_stream():
        learner.learn_one(x, y)
    ge = {h.name: h.weight for h in learner.grounded_hypotheses()}
    assert ge["color=blue → Alt"] == 2 / 4  # §2.4.6: "B → Alt : 2/4"
    assert ge["type=ball → Push"] == 1.0  # §2.4.6: "Ba → Push : 1"
    best = learner.best_hypotheses({"color": "blue", "type": "ball"})
    assert [h.post for h in best] == ["Push"]  # §2.4.6: Push is chosen for a blue ball


def test_aabl_trace_and_model_size():
    """Algorithm 3.1–3.2 literally.  Y at each step; instances 5, 8 and 11 offer
    two behaviours (Y[random index]); the thesis's 7 correct / 2 wrong / 4 none
    is the branch where all three random picks are right (probability 1/8)."""
    learner = AABL(seed=0)
    rows = _trace(learner)
    assert [r[0] for r in rows] == [
        (), ("Push",), (), ("Push",), ("Push", "Alt"), ("Ask",), ("Push",),
        ("Push", "Alt"), ("Ask",), ("Push",), ("Push", "Alt"), (), (),
    ]  # fmt: skip
    sure = sum(1 for f, _, y in rows if f == (y,))
    ties = sum(1 for f, _, y in rows if len(f) > 1 and y in f)
    wrong = sum(1 for f, _, y in rows if f and y not in f)
    none = sum(1 for f, _, _ in rows if not f)
    assert (sure, ties, wrong, none) == (4, 3, 2, 4)
    assert (sure + ties, wrong, none) == (7, 2, 4)  # the thesis's counts, best branch
    # §3.4.1 keeps 11 nodes and 13 relations; Algorithm 3.2 keeps
    # Ba→Push, Bo→Alt, B∧P→Alt, Y∧P→Ask, color=none→Cont, type=none→Cont:
    # 4 behaviours + 6 supporters = 10 nodes, 6 attack pairs + 6 supports = 12.
    # The narrative's extra R∧P, G∧P (+2) are not in the algorithm, and it
    # draws None-None as one node (−1): 10 + 2 − 1 = 11, 12 + 2 − 1 = 13.
    assert learner.size()["nodes"] == 10
    assert learner.size()["relations"] == 12
    supporters = {learner.vocab.label(c): b for c, b in learner.supports.items()}
    assert supporters == {
        "type=ball": "Push",
        "type=box": "Alt",
        "color=blue ∧ type=person": "Alt",
        "color=yellow ∧ type=person": "Ask",
        "color=none": "Continue",
        "type=none": "Continue",
    }
