"""Reading recognitions back from KB facts and explaining them again
(:mod:`perception.recorded`), on a real SQLite KB and a real AABL."""

from __future__ import annotations

import pytest

from kb.errors import NotFoundError
from kb.store import KnowledgeBase
from learners.aabl import AABL
from perception.recognise import FRAMEWORK, PartFact
from perception.recorded import explain_recorded, local_hdp_answers, recognitions


def _fact(i, s, p, o, c=None):
    return {"id": i, "subject": s, "predicate": p, "object": o, "confidence": c}


def test_recognitions_keep_each_objects_latest_with_its_parts_and_look() -> None:
    facts = [
        _fact(1, "o", "has_part", "handle", 0.4),
        _fact(2, "o/handle", "like", "mug", 0.9),
        _fact(3, "o", "recognised_as", "mug"),
        _fact(4, "p", "has_part", "neck", 0.3),
        _fact(5, "o", "has_part", "body", 1.0),
        _fact(6, "o/body", "like", "cup", 0.5),
        _fact(7, "o", "looks_like", "cup"),
        _fact(8, "o", "recognised_as", "cup"),
        _fact(9, "p/neck", "like", "bottle", 0.8),
        _fact(10, "p", "recognised_as", "bottle"),
    ]
    found = recognitions(facts)
    assert list(found) == ["o", "p"]
    assert found["o"].parts == [PartFact("body", "cup", 0.5, 1.0)]
    assert found["o"].instance() == {"has_body": "like_cup", "like": "cup"}
    assert found["p"].instance() == {"has_neck": "like_bottle"}  # no look recorded
    assert found["p"].looks_like is None and found["p"].fact_id == 10


@pytest.fixture
def kb(tmp_path):
    with KnowledgeBase(f"sqlite:///{tmp_path / 'kb.db'}") as store:
        learner = AABL(seed=0)
        for _ in range(3):
            learner.learn_one({"has_body": "like_cup", "like": "cup"}, "cup")
            learner.learn_one(
                {"has_body": "like_mug", "has_handle": "like_mug", "like": "mug"}, "mug"
            )
        learner.save(store, FRAMEWORK)
        yield store


def test_a_recognition_without_its_look_is_explained_from_its_parts(kb) -> None:
    """A recognition recorded before ``looks_like`` was kept: AABL sees its parts only,
    and the explanation says so instead of blaming changed arguments."""
    kb.add_fact("old", "has_part", "body", confidence=1.0)
    kb.add_fact("old/body", "like", "mug", confidence=0.6)
    kb.add_fact("old", "recognised_as", "cup")
    explained = explain_recorded(kb, "old")
    assert explained.now is not None and explained.now.prediction == "mug"
    assert "recorded as cup; its overall look was not recorded then" in explained.text
    assert explained.to_dict()["instance"] == {"has_body": "like_mug"}


def test_an_unknown_object_is_refused_with_the_recognised_ones(kb) -> None:
    kb.add_fact("vase", "like_category", "bowl", confidence=0.54)
    with pytest.raises(NotFoundError, match=r"no recognition of 'x' in the KB; recognised: vase"):
        explain_recorded(kb, "x")


def test_a_local_hdp_answer_without_its_bounds_says_so(kb) -> None:
    kb.add_fact("vase", "like_category", "bowl", confidence=0.54)
    explained = explain_recorded(kb, "vase")
    assert explained.method == "Local-HDP" and explained.scores is None
    assert "vase: bowl (confidence 0.54)" in explained.text
    assert "the bounds of the other categories were not recorded" in explained.text


def test_local_hdp_answers_keep_each_objects_latest_in_the_order_asked() -> None:
    facts = [
        _fact(1, "vase", "like_category", "bowl", 0.54),
        _fact(2, "cup", "like_category", "mug", 0.61),
        _fact(3, "cup", "recognised_as", "cup"),
        _fact(4, "vase", "like_category", "vase", 0.7),
    ]
    answers = local_hdp_answers(facts)
    assert list(answers) == ["cup", "vase"]
    assert (answers["vase"]["object"], answers["vase"]["confidence"]) == ("vase", 0.7)
    assert local_hdp_answers([f for f in facts if f["predicate"] != "like_category"]) == {}
