"""Argumentation-Based Learning (ABL), thesis chapter 2, Algorithms 2.1–2.5.

Two units (Fig. 2.5):

* **Hypotheses generation unit** — a BAF (Eq. 2.1–2.8).  Its arguments are
  the recovery-behaviour nodes ``RBN`` (Eq. 2.5) and every non-empty
  feature-value combination seen so far (the powerset of each instance,
  Eq. 2.3–2.4); each behaviour attacks every other one (Eq. 2.6); each
  combination of an instance supports that instance's best behaviour with a
  weight counting how often it did (Eq. 2.7–2.8).  ``CBRB`` counts how often
  each behaviour was the best one.
* **Hypotheses argumentation unit** — a Dung AF of hypotheses
  ``pre → post : weight`` (Eq. 2.12–2.15), where hypotheses with the same
  precondition and different post-conditions attack each other.

Prediction (Algorithm 2.1): the first guess is the post-condition of the
highest-weight hypothesis of the **grounded extension** whose precondition is
a combination of the instance (Eq. 2.16–2.18).  When there is none, the second
guesses are the behaviours of the preferred extensions of the weighted BAF of
Eq. 2.9 (Algorithm 2.3, :func:`reasoning.weighted.second_guesses`).

Learning (Algorithm 2.1): after a correct first guess only the BAF is updated
(Algorithm 2.2); after a wrong or missing one the BAF is updated, hypotheses
are generated from the best behaviour's supporting nodes (Algorithm 2.4,
Eq. 2.10–2.11) and added to the AF (Algorithm 2.5, Eq. 2.14–2.15).

Readings of details the thesis leaves open (each is the one its equations support):

* *Normalisation* (Algorithm 2.4, "normalise the supporting weights of BRB to
  [0, 1]"; Eq. 2.11 "linear normalisation"): ``W / max W`` over the best
  behaviour's supporting nodes, so the strongest supporter is 1; a node
  qualifies when its normalised weight is ``≥ threshold`` (Eq. 2.11's ``≥``;
  the pseudocode prints ``>``).  Min-max scaling is undefined on the first
  instance, where all weights are 1 and the thesis still generates
  ``R → Push`` and ``Ba → Push`` (§2.4.1).
* *Subset-minimal preconditions* (Algorithm 2.4's inner loop): a qualifying
  node is dropped when another qualifying node is a proper subset of it.
* *Not-correctly rule* (Eq. 2.11): ``NC_t`` is each best-matching hypothesis
  (Eq. 2.16) whose post-condition was the wrong first guess; ``NC.pre → BRB``
  joins ``HS`` with weight 1 ("a hypothesis shown as ``pre → post`` has weight
  1", §2.4.5).  It attacks the wrong rule by Eq. 2.15.
* *Accumulation* (Eq. 2.14, ``AR_t = AR_{t-1} ∪ HS_t``): a hypothesis is
  identified by ``(pre, post)``; generated again with another weight it keeps
  the larger one — the union of weighted copies, which never attack each other
  (same post-condition), is decided by the same maximum in Eq. 2.16.
* *Ties in Eq. 2.16* between post-conditions of equal weight: the behaviour
  that became a behaviour node first (``RBN`` order) wins, so that
  :meth:`learn_one` finds the same first guess as :meth:`predict_one`.
* *Second guesses* (Algorithm 2.3) are only needed to act when the AF has no
  first guess; :meth:`predict_one` then applies one of them chosen by the
  learner's own seeded RNG (several tie when their scores tie).

The AF's grounded extension is computed by :func:`reasoning.grounded` on an AF
kept incrementally as index arrays, recomputed only after the AF changed.  It
is a disjoint union of cliques (one per precondition, §2.4.1), so its grounded
extension is the set of hypotheses whose precondition has a single
post-condition — a property test checks this against ``reasoning``.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

import numpy as np

from learners.base import Guess, Instance, Vocabulary, hypothesis_name, items_of, submasks
from learners.expert import ExpertKnowledge
from learners.persistence import (
    Persistent,
    Records,
    argument,
    behaviour_attacks,
    relation,
    rng_state,
)
from reasoning import AF, grounded
from reasoning.weighted import second_guesses


@dataclass(frozen=True)
class Hypothesis:
    """``pre → post : weight`` with ``pre`` a combination mask (§2.4.5)."""

    pre: int
    post: str
    weight: float
    name: str


class ABL(Persistent):
    """Argumentation-based online incremental learner (Algorithm 2.1).

    ``threshold`` is Eq. 2.11's threshold on normalised supporting weights
    (thesis: 0.4); ``seed`` seeds the choice among tied second guesses.
    """

    kind = "ABL"

    def __init__(self, threshold: float = 0.4, seed: int | None = None) -> None:
        self.threshold = threshold
        self.seed = seed
        self._rng = random.Random(seed)
        self.vocab = Vocabulary()
        self.expert = ExpertKnowledge()
        # BAF unit (Eq. 2.1–2.8)
        self.behaviours: list[str] = []
        self.counts: dict[str, int] = {}
        self.weights: dict[str, dict[int, int]] = {}
        self._buckets: dict[str, dict[int, set[int]]] = {}
        self._top: dict[str, int] = {}
        # AF unit (Eq. 2.12–2.15): hypotheses in insertion order, attacks as indices
        self.hypotheses: dict[tuple[int, str], float] = {}
        self._order: list[tuple[int, str]] = []
        self._index: dict[tuple[int, str], int] = {}
        self._by_pre: dict[int, list[int]] = {}
        self._src: list[int] = []
        self._dst: list[int] = []
        self._ge: list[Hypothesis] | None = None

    # -- hypotheses generation unit (BAF) ----------------------------------------------
    def _add_behaviour(self, brb: str) -> None:
        """Eq. 2.5–2.6: a new behaviour node, attacking and attacked by all others."""
        self.behaviours.append(brb)
        self.counts[brb] = 0
        self.weights[brb] = {}
        self._buckets[brb] = {}
        self._top[brb] = 0

    def update_baf(self, x: Instance, brb: str) -> None:
        """Algorithm 2.2 (Eq. 2.3–2.8): every combination of ``x`` supports ``brb``,
        its weight incremented (1 when new); ``CBRB`` is incremented."""
        if brb not in self.counts:
            self._add_behaviour(brb)
        self.counts[brb] += 1
        weights, buckets = self.weights[brb], self._buckets[brb]
        for s in submasks(self.vocab.mask(items_of(x))):
            w = weights.get(s, 0)
            if w:
                bucket = buckets[w]
                bucket.discard(s)
                if not bucket:
                    del buckets[w]
            weights[s] = w + 1
            buckets.setdefault(w + 1, set()).add(s)
        self._top[brb] = max(buckets)

    def generate(self, brb: str, wrong: list[Hypothesis]) -> list[tuple[int, str, float]]:
        """Algorithm 2.4 / Eq. 2.11: subset-minimal supporting nodes of ``brb`` whose
        normalised weight ``W / max W`` is at least the threshold, with weight
        ``W / CBRB``, plus the not-correctly rules ``NC.pre → brb : 1``."""
        top = self._top[brb]
        qualified = [
            s for w, nodes in self._buckets[brb].items() if w / top >= self.threshold for s in nodes
        ]
        qualified.sort(key=int.bit_count)
        minimal: list[int] = []
        for s in qualified:
            if not any(m & s == m for m in minimal):
                minimal.append(s)
        weights, count = self.weights[brb], self.counts[brb]
        out = [(s, brb, weights[s] / count) for s in minimal]
        out.extend((h.pre, brb, 1.0) for h in wrong)
        return out

    # -- hypotheses argumentation unit (AF) --------------------------------------------
    def update_af(self, hs: list[tuple[int, str, float]]) -> None:
        """Algorithm 2.5 (Eq. 2.14–2.15): add ``HS`` to the AF; hypotheses with the same
        precondition and different post-conditions attack each other."""
        for pre, post, weight in hs:
            key = (pre, post)
            old = self.hypotheses.get(key)
            if old is not None:
                self.hypotheses[key] = max(old, weight)
                continue
            i = len(self._order)
            self.hypotheses[key] = weight
            self._order.append(key)
            self._index[key] = i
            for j in self._by_pre.setdefault(pre, []):
                self._src += (i, j)
                self._dst += (j, i)
            self._by_pre[pre].append(i)
        self._ge = None

    def set_expert(self, expert: ExpertKnowledge) -> None:
        """Use ``expert``'s rules and attacks from the next prediction on."""
        self.expert = expert
        for rule in expert.rules:
            self.vocab.mask(list(rule.premises))
        self._ge = None

    def argumentation_framework(self) -> tuple[AF, dict[str, Hypothesis]]:
        """The AF unit as a ``reasoning`` value, expert rules and attacks included,
        with its hypotheses by argument name."""
        label = self.vocab.label
        hyps = {}
        for (pre, post), w in self.hypotheses.items():
            name = hypothesis_name(label(pre), post)
            hyps[name] = Hypothesis(pre, post, w, name)
        names = list(hyps)
        src, dst = list(self._src), list(self._dst)
        if self.expert:
            position = {n: i for i, n in enumerate(names)}
            for rule in self.expert.rules:
                pre = self.vocab.mask(list(rule.premises))
                i = position[rule.name] = len(names)
                names.append(rule.name)
                hyps[rule.name] = Hypothesis(pre, rule.conclusion, rule.weight, rule.name)
                for other in names[:i]:
                    h = hyps[other]
                    if h.pre == pre and h.post != rule.conclusion:  # Eq. 2.15
                        j = position[other]
                        src += (i, j)
                        dst += (j, i)
            for other in self.expert.others:
                position[other] = len(names)
                names.append(other)
            for a, b in self.expert.attacks:
                if a in position and b in position:
                    src.append(position[a])
                    dst.append(position[b])
        af = AF.from_indices(names, np.array(src, np.int64), np.array(dst, np.int64))
        return af, hyps

    def grounded_hypotheses(self) -> list[Hypothesis]:
        """The hypotheses of the AF's grounded extension (``reasoning.grounded``)."""
        if self._ge is None:
            af, hyps = self.argumentation_framework()
            ge = grounded(af)
            self._ge = [h for n, h in hyps.items() if n in ge]
        return self._ge

    # -- prediction ---------------------------------------------------------------------
    def best_hypotheses(self, x: Instance) -> list[Hypothesis]:
        """``BH`` of Eq. 2.16: the highest-weight hypotheses of ``H`` (Eq. 2.17), the
        grounded hypotheses whose precondition is a combination of ``x``."""
        mask = self.vocab.mask(items_of(x), grow=False)
        matching = [h for h in self.grounded_hypotheses() if h.pre & ~mask == 0]
        if not matching:
            return []
        top = max(h.weight for h in matching)
        return [h for h in matching if h.weight == top]

    def _rank(self, post: str) -> tuple[int, str]:
        known = post in self.counts
        return (self.behaviours.index(post) if known else len(self.behaviours), post)

    def _first_guess(self, best: list[Hypothesis]) -> str | None:
        """Eq. 2.18 with ties between post-conditions broken by ``RBN`` order."""
        return min((h.post for h in best), key=self._rank, default=None)

    def second_guesses(self, x: Instance) -> list[str]:
        """Algorithm 2.3 / Eq. 2.9 through :func:`reasoning.weighted.second_guesses`.

        Only the supports of ``x``'s combinations are passed: the other
        supporting nodes add nothing to any score and, never attacked, take no
        part in the choice among behaviours (see :mod:`reasoning.weighted`).
        """
        if not self.behaviours:
            return []
        mask = self.vocab.mask(items_of(x), grow=False)
        support: dict[tuple[str, str], float] = {}
        for s in submasks(mask):
            for a in self.behaviours:
                w = self.weights[a].get(s)
                if w:
                    support[(f"c{s}", a)] = w
        return second_guesses(self.behaviours, {c for c, _ in support}, support)

    def predict_ranked(self, x: Instance) -> Guess:
        """First guesses (Eq. 2.16–2.18), else second guesses (Algorithm 2.3)."""
        self.sync()
        best = self.best_hypotheses(x)
        if best:
            posts = sorted({h.post for h in best}, key=self._rank)
            fired = tuple(h.name for h in best)
            return Guess(first=tuple(posts), choice=posts[0], source="first", fired=fired)
        second = self.second_guesses(x)
        if not second:
            return Guess()
        return Guess(second=tuple(second), choice=self._rng.choice(second), source="second")

    def predict_one(self, x: Instance) -> str | None:
        """The behaviour to apply to ``x`` (``None`` before anything was learned)."""
        return self.predict_ranked(x).choice

    # -- learning -----------------------------------------------------------------------
    def learn_one(self, x: Instance, y: str) -> None:
        """Algorithm 2.1 given the best behaviour ``y`` found by trial and error."""
        self.sync()
        best = self.best_hypotheses(x)
        guess = self._first_guess(best)
        self.update_baf(x, y)
        if guess == y:
            return
        wrong = [h for h in best if h.post == guess]
        self.update_af(self.generate(y, wrong))

    # -- size ---------------------------------------------------------------------------
    def size(self) -> dict[str, int]:
        """Arguments and relations held: BAF nodes, supports and attacks; AF hypotheses
        and attacks (thesis §3.4.1 counts nodes and relations, attacks undirected)."""
        supporters = set().union(*(w.keys() for w in self.weights.values()))
        supports = sum(len(w) for w in self.weights.values())
        b = len(self.behaviours)
        return {
            "nodes": b + len(supporters) + len(self.hypotheses),
            "relations": supports + b * (b - 1) // 2 + len(self._src) // 2,
            "weights": supports + len(self.hypotheses),
        }

    # -- persistence (learners.persistence) ---------------------------------------------
    def records(self) -> Records:
        """Behaviours (weight ``CBRB``), supporting nodes with weighted supports, the
        hypotheses (weight = hypothesis weight) and all attacks."""
        v = self.vocab
        args = [argument(b, "behaviour", weight=float(self.counts[b])) for b in self.behaviours]
        rels = behaviour_attacks(self.behaviours)
        supporters: dict[int, str] = {}
        for b in self.behaviours:
            for s, w in self.weights[b].items():
                if s not in supporters:
                    supporters[s] = v.label(s)
                    args.append(argument(supporters[s], "supporter", premises=sorted(v.names(s))))
                rels.append(relation("support", supporters[s], b, float(w)))
        names = []
        for pre, post in self._order:
            names.append(hypothesis_name(v.label(pre), post))
            w = self.hypotheses[(pre, post)]
            fields = {"premises": sorted(v.names(pre)), "conclusion": post, "weight": w}
            args.append(argument(names[-1], "hypothesis", **fields))
        rels += [
            relation("attack", names[i], names[j])
            for i, j in zip(self._src, self._dst, strict=True)
        ]
        params = {
            "threshold": self.threshold,
            "seed": self.seed,
            "behaviours": self.behaviours,
            "rng": self._rng.getstate(),
        }
        return Records(params, args, rels)

    def restore(self, params, arguments, relations) -> None:
        """Rebuild from :meth:`records` (attacks follow from Eq. 2.6 and Eq. 2.15)."""
        ABL.__init__(self, params["threshold"], params["seed"])
        self._rng.setstate(rng_state(params["rng"]))
        count = {a.name: int(a.weight) for a in arguments if a.kind == "behaviour"}
        for b in params["behaviours"]:
            self._add_behaviour(b)
            self.counts[b] = count[b]
        masks = {a.name: self.vocab.mask(list(a.premises)) for a in arguments if a.premises}
        for r in relations:
            if r.kind == "support":
                self.weights[r.dst][masks[r.src]] = int(r.weight)
                self._buckets[r.dst].setdefault(int(r.weight), set()).add(masks[r.src])
        for b in self.behaviours:
            self._top[b] = max(self._buckets[b], default=0)
        self.update_af(
            [(masks[a.name], a.conclusion, a.weight) for a in arguments if a.kind == "hypothesis"]
        )
