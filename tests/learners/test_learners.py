"""ABL / AABL properties: grounded extension against reasoning, open-endedness."""

from __future__ import annotations

import random

from hypothesis import given, settings
from hypothesis import strategies as st

from learners.aabl import AABL
from learners.abl import ABL
from learners.scenarios import episode, scenario
from reasoning import AF, extensions

streams = st.lists(
    st.tuples(
        st.fixed_dictionaries({f"f{i}": st.sampled_from("abc") for i in range(3)}),
        st.sampled_from(["P", "Q", "R"]),
    ),
    min_size=1,
    max_size=25,
)


@settings(max_examples=40, deadline=None)
@given(streams)
def test_abl_grounded_is_the_single_postcondition_hypotheses(stream):
    """The AF is a disjoint union of cliques (§2.4.1), so its grounded extension is
    the hypotheses whose precondition has one post-condition; cross-checked with
    the ASP engine of reasoning."""
    learner = ABL()
    for x, y in stream:
        learner.learn_one(x, y)
    af, hyps = learner.argumentation_framework()
    posts: dict[int, set[str]] = {}
    for h in hyps.values():
        posts.setdefault(h.pre, set()).add(h.post)
    direct = {n for n, h in hyps.items() if len(posts[h.pre]) == 1}
    assert {h.name for h in learner.grounded_hypotheses()} == direct
    assert extensions(AF(af.names, af.attacks), "GR", engine="asp") == [frozenset(direct)]


@settings(max_examples=40, deadline=None)
@given(streams)
def test_aabl_supporters_are_unique_and_never_marked(stream):
    """Algorithm 3.2: a supporting node supports one behaviour, the one every
    instance containing it had; a combination seen with two is marked."""
    learner = AABL(seed=1)
    labels: dict[frozenset[str], set[str]] = {}
    for x, y in stream:
        learner.learn_one(x, y)
        for item in x.items():
            labels.setdefault(frozenset([f"{item[0]}={item[1]}"]), set()).add(y)
    for c, b in learner.supports.items():
        assert c not in learner.marked
        names = frozenset(learner.vocab.names(c))
        if len(names) == 1:
            assert labels[names] == {b}
    for names, ys in labels.items():
        if len(ys) > 1:
            assert learner.vocab.mask(sorted(names)) in learner.marked


def test_open_ended_new_labels_and_values():
    for learner in (ABL(seed=0), AABL(seed=0)):
        for _ in range(3):
            learner.learn_one({"a": "1", "b": "2"}, "old")
        assert learner.predict_one({"a": "1", "b": "2"}) == "old"
        learner.learn_one({"a": "9", "b": "7"}, "brand-new")  # new label and new values
        assert learner.predict_one({"a": "9", "b": "7"}) == "brand-new"
        assert learner.predict_one({"a": "1", "b": "2"}) == "old"
        assert learner.predict_one({"a": "x", "c": "y"}) in ("old", "brand-new")  # unseen


def test_episode_tries_in_run_time_order():
    ok, found, tried = episode("Push", "Alt")
    assert (ok, found, tried) == (False, "Alt", ["Push", "Continue", "Ask", "Alt"])
    assert episode("Ask", "Ask") == (True, "Ask", ["Ask"])
    assert episode(None, "Continue") == (False, "Continue", ["Continue"])


def test_scenario_one_learns_location_five():
    sc = scenario("1")
    for cls in (ABL, AABL):
        stream = sc.stream(random.Random(3), 200)
        learner = cls(seed=1)
        hits = 0
        for x, y in stream:
            ok, found, _ = episode(learner.predict_one(x), y)
            hits += ok
            learner.learn_one(x, found)
        assert hits / 200 > 0.7, cls
