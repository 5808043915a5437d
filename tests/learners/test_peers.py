"""The river peers on nominal streams, and what ``evaluate`` does when a method fails."""

from __future__ import annotations

import os

import pytest

from learners import evaluate as ev
from learners.evaluate import MethodError, Task, evaluate, run_once
from learners.peers import PEERS

RED = {"colour": "red"}
BLUE = {"colour": "blue"}


@pytest.mark.parametrize("method", sorted(PEERS))
def test_every_peer_learns_two_nominal_instances_apart(method: str) -> None:
    """String-valued features, as every scenario and data set has them.  150 rounds:
    a Hoeffding tree splits only after its grace period of 200 examples."""
    peer = PEERS[method](0)
    for _ in range(150):
        peer.predict_one(RED)
        peer.learn_one(RED, "push")
        peer.predict_one(BLUE)
        peer.learn_one(BLUE, "ask")
    assert (peer.predict_one(RED), peer.predict_one(BLUE)) == ("push", "ask")


@pytest.mark.parametrize("method", sorted(PEERS))
def test_every_peer_runs_a_whole_scenario_stream(method: str) -> None:
    task = Task("1", runs=1, attempts=120, seed=3)
    stream = task.stream(0)
    hits = run_once(PEERS[method](3), stream, task.behaviours(stream))
    assert len(hits) == 120 and sum(hits[60:]) > 0


class Raises:
    def predict_one(self, x):
        raise TypeError("must be real number, not str")


class Dies:
    def predict_one(self, x):
        os._exit(3)


@pytest.mark.parametrize(
    ("learner", "message"),
    [(Raises, "broken failed: TypeError: must be real number, not str"),
     (Dies, "broken died with exit code 3")],
)  # fmt: skip
def test_a_failing_method_is_an_error_not_a_hang(monkeypatch, learner, message) -> None:
    monkeypatch.setitem(ev.METHODS, "broken", lambda seed: learner())
    with pytest.raises(MethodError, match=message):
        evaluate(Task("1", runs=1, attempts=5, seed=0), ["aabl", "broken"])
