"""The multi-success variant (§2.4.10): rewards, ε-greedy exploration, its stream."""

from __future__ import annotations

import random

from learners.evaluate import Task, evaluate
from learners.multi_success import RewardABL
from learners.scenarios import (
    RUN_TIME,
    best_of,
    multi_episode,
    reward,
    scenario,
)

X = {"loc5": "red-ball", "loc1": "none"}


def test_reward_is_the_inverse_run_time():
    assert reward("Continue") == 1 / 2 and reward("Alt") == 1 / 10


def test_multi_stream_keeps_the_table_behaviour_best():
    sc = scenario("1")
    single = sc.stream(random.Random(3), 300)
    multi = sc.multi_stream(random.Random(3), 300)
    # the same table and states are drawn first, so the best behaviours agree
    for (s1, best), (s2, successes) in zip(single, multi, strict=True):
        assert s1 == s2
        assert best in successes and best_of(successes) == best
        assert all(RUN_TIME[b] >= RUN_TIME[best] for b in successes)
    assert any(len(s) > 1 for _, s in multi)


def test_multi_episode_tries_the_choice_then_run_time_order():
    successes = frozenset({"Push", "Alt"})
    assert multi_episode("Alt", successes) == (False, "Alt", ["Alt"])
    assert multi_episode("Push", successes) == (True, "Push", ["Push"])
    assert multi_episode("Continue", successes) == (False, "Push", ["Continue", "Ask", "Push"])


def test_epsilon_explores_a_known_behaviour():
    learner = RewardABL(seed=0, epsilon=1.0)
    learner.learn_one(X, "Alt", reward=reward("Alt"))
    learner.learn_one({"loc5": "blue-box", "loc1": "none"}, "Push", reward=reward("Push"))
    guesses = {learner.predict_ranked(X).source for _ in range(20)}
    assert guesses == {"explore"}
    greedy = RewardABL(seed=0, epsilon=0.0)
    greedy.learn_one(X, "Alt", reward=reward("Alt"))
    assert greedy.predict_ranked(X).source == "first" and greedy.predict_one(X) == "Alt"


def test_a_worse_explored_success_teaches_nothing_a_better_one_does():
    learner = RewardABL(seed=0, epsilon=0.0)
    learner.learn_one(X, "Push", reward=reward("Push"))
    before = learner.size()
    learner.learn_one(X, "Alt", reward=reward("Alt"))  # explored, succeeded, slower
    assert learner.size() == before and learner.predict_one(X) == "Push"
    learner.learn_one(X, "Ask", reward=reward("Ask"))  # explored, succeeded, faster
    assert learner.size()["nodes"] > before["nodes"]
    assert learner.weights["Ask"] and learner.rewards["Ask"] == reward("Ask")


def test_a_failed_first_guess_is_wrong_whatever_its_reward():
    learner = RewardABL(seed=0, epsilon=0.0)
    learner.learn_one(X, "Ask", reward=reward("Ask"))
    learner.learn_one(X, "Alt", reward=reward("Alt"), failed=["Ask"])
    assert learner.counts["Alt"] == 1 and any(post == "Alt" for _, post in learner.hypotheses)


def test_evaluation_on_a_multi_success_stream():
    task = Task("1", runs=3, attempts=60, seed=0, successes="multi")
    result = evaluate(task, ["abl_eps", "aabl"])
    assert result["successes"] == "multi"
    for r in result["methods"].values():
        assert 0 < r["acc_final"] <= 1
        parts = r["breakdown"]
        first, after = (round(sum(parts[p].values())) for p in ("first_30", "after_30"))
        assert first == after == 30
