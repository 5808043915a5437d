"""Step-by-step trace of why ABL misses the thesis's scenario-1 accuracy (issue 4).

The thesis's 74 % after 30 attempts equals an oracle that answers every key it
has seen and guesses the others at chance.  ABL as specified (Algorithm 2.4,
Eq. 2.11, frozen hypothesis weights, Eq. 2.16 maximum) loses attempts on keys
it *has* seen: while a behaviour has been the best once, every feature value of
that state qualifies (normalised weight 1) and becomes a hypothesis of weight
1/1, so a value at an irrelevant location competes with the relevant one on
equal terms.  This trace shows it on three states.
"""

from __future__ import annotations

from learners.abl import ABL

S1 = {"loc1": "red-box", "loc2": "blue-ball", "loc5": "none"}  # → Continue
S2 = {"loc1": "green-box", "loc2": "yellow-ball", "loc5": "red-ball"}  # → Push
S3 = {"loc1": "red-box", "loc2": "green-person", "loc5": "red-ball"}  # → Push (loc5 seen)


def test_an_irrelevant_first_sighting_hypothesis_beats_the_relevant_one():
    abl = ABL(seed=0)
    assert abl.predict_ranked(S1).source == "none"
    abl.learn_one(S1, "Continue")
    # step 1: every singleton of S1 qualifies with weight 1/1 (and no combination
    # of two survives the subset-minimal rule)
    first = {(abl.vocab.label(pre), post): w for (pre, post), w in abl.hypotheses.items()}
    assert first == {
        ("loc1=red-box", "Continue"): 1.0,
        ("loc2=blue-ball", "Continue"): 1.0,
        ("loc5=none", "Continue"): 1.0,
    }
    # step 2: nothing matches S2, the second guess is Continue (the only
    # behaviour), wrong; Push's hypotheses are S2's singletons, weight 1/1
    guess = abl.predict_ranked(S2)
    assert guess.source == "second" and guess.choice == "Continue"
    abl.learn_one(S2, "Push")
    assert abl.hypotheses[(abl.vocab.mask(["loc5=red-ball"]), "Push")] == 1.0
    # step 3: loc5=red-ball was seen with Push, but loc1=red-box → Continue has
    # the same weight 1 (Eq. 2.16 keeps both), and the tie goes to the older
    # behaviour node: ABL answers Continue, an attempt the oracle wins
    guess = abl.predict_ranked(S3)
    assert set(guess.fired) == {"loc1=red-box → Continue", "loc5=red-ball → Push"}
    assert guess.choice == "Continue"
    # the not-correctly rule then refutes loc1=red-box (Eq. 2.11, 2.15): both
    # hypotheses of that precondition attack each other and leave the grounded
    # extension, and S3 is answered right from then on
    abl.learn_one(S3, "Push")
    assert abl.predict_one(S3) == "Push"
    names = {h.name for h in abl.grounded_hypotheses()}
    assert "loc1=red-box → Continue" not in names and "loc5=red-ball → Push" in names
