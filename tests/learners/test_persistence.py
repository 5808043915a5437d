"""Save / load round trip, expert injection and retraction (issue 4)."""

from __future__ import annotations

import random

import pytest

from learners.aabl import AABL
from learners.abl import ABL
from learners.multi_success import RewardABL
from learners.scenarios import episode, scenario


def _trained(cls, n=60):
    stream = scenario("1").stream(random.Random(5), n + 40)
    learner = cls(seed=2)
    for x, y in stream[:n]:
        learner.learn_one(x, episode(learner.predict_one(x), y)[1])
    return learner, stream[n:]


@pytest.mark.parametrize("cls", [ABL, AABL, RewardABL])
def test_round_trip_predicts_exactly_as_before_and_keeps_learning(kb, cls):
    learner, rest = _trained(cls)
    learner.save(kb, "robot")
    restored = cls.load(kb, "robot")
    assert restored.records().arguments and restored.size() == learner.size()
    for x, y in rest:
        assert restored.predict_ranked(x) == learner.predict_ranked(x)
        restored.learn_one(x, y)
        learner.learn_one(x, y)
    assert restored.size() == learner.size()
    learner.save(kb, "robot")  # a second checkpoint writes only the difference
    again = cls.load(kb, "robot")
    assert all(again.predict_ranked(x) == learner.predict_ranked(x) for x, _ in rest)
    assert all(a.source == "learner" for a in kb.arguments("robot"))


def test_abl_expert_rule_and_attack_take_part_and_retract(kb):
    learner = ABL(seed=0)
    for _ in range(3):
        learner.learn_one({"loc5": "blue-person", "loc1": "none"}, "Ask")
    learner.learn_one({"loc5": "red-box", "loc1": "none"}, "Push")
    learner.save(kb, "abl")
    learner.attach(kb, "abl")
    x = {"loc5": "blue-person", "loc1": "red-ball"}
    before = learner.predict_ranked(x)
    assert before.choice == "Ask" and "loc5=blue-person → Ask" in before.fired
    # an attack by an expert argument on the learned hypothesis
    with kb.transaction(actor="ann", source="expert") as tx:
        tx.add_argument("abl", "ann: blue persons do not move", source="expert")
        tx.add_relation(
            "abl",
            "attack",
            "ann: blue persons do not move",
            "loc5=blue-person → Ask",
            provenance="expert",
        )
    attacked = learner.predict_ranked(x)
    assert "loc5=blue-person → Ask" not in attacked.fired
    # an expert rule loc5=blue-person ∧ loc1=red-ball → Alt
    txid = kb.add_argument(
        "abl",
        "expert: blue person and red ball → Alt",
        source="expert",
        premises=["loc5=blue-person", "loc1=red-ball"],
        conclusion="Alt",
    )
    assert learner.predict_ranked(x).choice == "Alt"
    kb.undo(txid)
    kb.retract_argument("abl", "ann: blue persons do not move")
    assert learner.predict_ranked(x) == before


def test_aabl_expert_rule_and_attack_take_part_and_retract(kb):
    learner = AABL(seed=0)
    learner.learn_one({"loc5": "blue-person", "loc1": "none"}, "Ask")
    learner.save(kb, "aabl")
    learner.attach(kb, "aabl")
    x = {"loc5": "blue-person", "loc1": "red-ball"}
    assert learner.predict_ranked(x).first == ("Ask",)
    txid = kb.add_argument(
        "aabl",
        "expert rule",
        source="expert",
        premises=["loc5=blue-person", "loc1=red-ball"],
        conclusion="Alt",
    )
    assert learner.predict_ranked(x).first == ("Ask", "Alt")
    kb.add_argument("aabl", "objection", source="expert")
    kb.add_attack("aabl", "objection", "loc5=blue-person", provenance="expert")
    assert learner.predict_ranked(x).first == ("Alt",)
    kb.undo(txid)
    kb.retract_argument("aabl", "objection")
    assert learner.predict_ranked(x).first == ("Ask",)
    # the checkpoint keeps expert attacks on learner arguments it rewrites
    kb.add_argument("aabl", "objection", source="expert")
    kb.add_attack("aabl", "objection", "loc5=blue-person", provenance="expert")
    learner.learn_one({"loc5": "red-ball", "loc1": "none"}, "Push")
    learner.save(kb, "aabl")
    assert learner.predict_ranked({"loc5": "blue-person", "loc1": "none"}).first == ()
