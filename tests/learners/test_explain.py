"""``learners.explain``: what the explanation says about values the learner never met."""

from __future__ import annotations

import pytest

from learners.aabl import AABL
from learners.abl import ABL
from learners.explain import explain_prediction

TAUGHT = [
    ({"shape": "round", "size": "small"}, "ball"),
    ({"shape": "square", "size": "small"}, "box"),
    ({"shape": "round", "size": "large"}, "ball"),
]


@pytest.mark.parametrize("make", [ABL, AABL])
def test_values_never_met_are_named_and_change_nothing(make):
    learner = make(seed=0)
    for x, y in TAUGHT:
        learner.learn_one(x, y)
    known = {"shape": "round", "size": "small"}
    with_unknown = {**known, "colour": "green"}
    plain = explain_prediction(learner, known)
    marked = explain_prediction(learner, with_unknown)
    assert plain.unseen == [] and "never seen" not in plain.to_text()
    assert marked.unseen == ["colour=green"]
    assert "never seen while learning (no argument uses them): colour=green" in marked.to_text()
    assert marked.to_dict()["unseen"] == ["colour=green"]
    assert marked.hints == ["it met no feature colour; it learned from shape, size"]
    odd = explain_prediction(learner, {"shape": "oval", "size": "small"})
    assert odd.hints == ["shape took round, square while learning"]
    assert "    shape took round, square while learning" in odd.to_text()
    empty = explain_prediction(learner, {})
    assert empty.hints == ["no feature value given; it learned from shape, size"]
    assert plain.hints == []
    # an unseen value is left out, not learned: the same answer and reasons as without it
    assert (marked.prediction, marked.fired) == (plain.prediction, plain.fired)
    assert explain_prediction(learner, with_unknown).unseen == ["colour=green"]
