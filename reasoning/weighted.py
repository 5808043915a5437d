"""The weighted-support BAF of the thesis's second-guess step (§2.4.4, Eq. 2.9, Algorithm 2.3).

The hypotheses-generation BAF links feature-value combinations to recovery
behaviour nodes ``RBN`` by weighted supports ``W(x, a)`` (Eq. 2.8).  For a new
instance with combinations ``Combs`` a second BAF is built with the same nodes
and supports, but with attacks recomputed from the *matching* support weights
(Eq. 2.9)::

    score(a) = Σ_{x ∈ Combs, (x, a) ∈ R_sup} W(x, a)
    a R_att b  iff  a, b ∈ RBN, a ≠ b, score(a) ≥ score(b)

The second guess is the union of the preferred extensions intersected with
``RBN`` (Algorithm 2.3, §2.4.4).

Why ``≥`` (as Eq. 2.9 prints it) rather than the ``>`` of Algorithm 2.3's
pseudocode: with ``≥`` behaviours of equal score attack each other, exactly as
every pair of behaviours does in the main BAF (Eq. 2.6), so each preferred
extension proposes one behaviour and ties show up as alternative extensions.
The second-guess *set* is the same under both readings — the behaviours of
maximal score: a top-scored behaviour is attacked only by equally scored ones,
which it attacks back, so it is defended; any other behaviour is attacked by a
top-scored one that it cannot attack — and it agrees with the thesis's
Fig. 2.9 example (Alt scores the same as Ask and more than Push: second
guesses {Alt, Ask}).  ``a ≠ b`` excludes the self-attack ``score(a) ≥ score(a)``.

Preferred extensions are computed by :func:`reasoning.api.extensions` under
Dung's ``PR`` on the attack relation alone: supporting nodes are never
attacked, so they sit in every preferred extension and play no part in the
choice among behaviours; their role is the score.  (Reading the supports with
the thesis's support-closed admissibility instead would expel every
combination that supports two competing behaviours.)
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from reasoning.framework import BAF, Edge


def support_scores(
    behaviours: Iterable[str], combs: Iterable[str], support_weights: Mapping[Edge, float]
) -> dict[str, float]:
    """``score(a) = Σ_{x ∈ Combs, (x, a) ∈ R_sup} W(x, a)`` for each behaviour ``a`` (Eq. 2.9)."""
    current = set(combs)
    scores = dict.fromkeys(behaviours, 0.0)
    for (x, a), weight in support_weights.items():
        if x in current and a in scores:
            scores[a] += float(weight)
    return scores


def weighted_support_baf(
    behaviours: Iterable[str], combs: Iterable[str], support_weights: Mapping[Edge, float]
) -> BAF:
    """The second-guess BAF of Eq. 2.9.

    Arguments: the behaviours (in the given order) and every supporting node
    named in ``support_weights``; supports: the keys of ``support_weights``
    (``(comb, behaviour) → W``), with their weights; attacks: ``a → b`` for
    behaviours ``a ≠ b`` with ``score(a) ≥ score(b)``.
    """
    rbn = list(dict.fromkeys(behaviours))
    scores = support_scores(rbn, combs, support_weights)
    supporters = sorted({x for x, _ in support_weights} - set(rbn))
    attacks = [(a, b) for a in rbn for b in rbn if a != b and scores[a] >= scores[b]]
    return BAF(
        [*rbn, *supporters],
        attacks,
        support_weights.keys(),
        support_weights=support_weights,
    )


def second_guesses(
    behaviours: Iterable[str],
    combs: Iterable[str],
    support_weights: Mapping[Edge, float],
    engine: str = "native",
) -> list[str]:
    """Algorithm 2.3: behaviours in the union of the preferred extensions of the
    Eq. 2.9 BAF, in the order of ``behaviours``."""
    from reasoning.api import extensions

    rbn = list(dict.fromkeys(behaviours))
    baf = weighted_support_baf(rbn, combs, support_weights)
    chosen = set().union(*extensions(baf.as_af(), "PR", engine=engine))
    return [a for a in rbn if a in chosen]
