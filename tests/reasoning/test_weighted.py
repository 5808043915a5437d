"""The weighted-support BAF of Eq. 2.9 and the second guess of Algorithm 2.3."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from reasoning.weighted import second_guesses, support_scores, weighted_support_baf

# Table 2.1 (thesis §2.4.1): colour, type, best recovery behaviour.
TABLE_2_1 = [
    ("R", "Ba", "Push"), ("R", "Bo", "Alt"), ("R", "P", "Ask"),
    ("G", "Ba", "Push"), ("G", "Bo", "Alt"), ("G", "P", "Ask"),
    ("B", "Ba", "Push"), ("B", "Bo", "Alt"), ("B", "P", "Alt"),
    ("Y", "Ba", "Push"), ("Y", "Bo", "Alt"), ("Y", "P", "Ask"),
    ("None", "None", "Cont"),
]  # fmt: skip


def combs(colour: str, kind: str) -> list[str]:
    """Non-empty feature-value combinations of an instance (Eq. 2.4; Fig. 2.6: R, Ba, R-Ba)."""
    return [colour, kind, f"{colour}-{kind}"]


def test_thesis_fig_2_9() -> None:
    """Train on instances 1–11 with Eq. 2.8 (weight +1 per repeated support), then
    12: Y-P.  Matching weights: Push ← Y (1); Alt ← Y (1), P (1, from 9: B-P);
    Ask ← P (2, from 3 and 6).  So Alt = Ask = 2 > Push = 1 and the second
    guesses are {Alt, Ask} (§2.4.2)."""
    weights: dict[tuple[str, str], float] = {}
    behaviours: list[str] = []
    for colour, kind, best in TABLE_2_1[:11]:
        behaviours += [best] if best not in behaviours else []
        for c in combs(colour, kind):
            weights[(c, best)] = weights.get((c, best), 0) + 1  # Eq. 2.8
    current = combs("Y", "P")
    assert support_scores(behaviours, current, weights) == {"Push": 1, "Alt": 2, "Ask": 2}
    baf = weighted_support_baf(behaviours, current, weights)
    assert baf.attacks == {("Alt", "Ask"), ("Ask", "Alt"), ("Alt", "Push"), ("Ask", "Push")}
    assert baf.support_weight(("Bo", "Alt")) == 4 and ("P", "Ask") in baf.supports
    assert second_guesses(behaviours, current, weights) == ["Alt", "Ask"]
    assert second_guesses(behaviours, current, weights, engine="both") == ["Alt", "Ask"]


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.sampled_from("abcdef"), min_size=1, max_size=6, unique=True),
    st.dictionaries(
        st.tuples(st.sampled_from(["x", "y", "z", "w"]), st.sampled_from("abcdef")),
        st.integers(1, 4),
        max_size=12,
    ),
    st.lists(st.sampled_from(["x", "y", "z", "w"]), unique=True),
)
def test_second_guesses_are_the_top_scored(behaviours, weights, current) -> None:
    """Union of preferred extensions ∩ RBN = the behaviours of maximal score."""
    weights = {(x, a): w for (x, a), w in weights.items() if a in behaviours}
    scores = support_scores(behaviours, current, weights)
    top = max(scores.values())
    assert second_guesses(behaviours, current, weights) == [
        a for a in behaviours if scores[a] == top
    ]


def test_no_behaviours() -> None:
    assert second_guesses([], ["x"], {}) == []
