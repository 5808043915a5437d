"""Accelerated Argumentation-Based Learning (AABL), thesis chapter 3, Algorithms 3.1–3.2.

Only a BAF (§3.4.2): behaviour nodes (class labels) that attack each other
bidirectionally, and supporting nodes — feature-value combinations of size
``L`` — each supporting exactly one behaviour.  A combination seen with a
second behaviour is not a unique supporter: it is pruned from the BAF and
*marked* so that it never supports anything again (Algorithm 3.2, step 2).

Prediction (Algorithm 3.1): ``Y`` lists the supported behaviour of every
supporting node among the instance's combinations of size ``L``; the learner
applies ``Y[random index]``, or a random known label when ``Y`` is empty.

Readings of details the thesis leaves open:

* *The size* ``L`` is chosen per instance: it starts at 1 and is raised (up to
  ``max_size`` = 2) while every combination of the current size is marked —
  "the model begins with the subsets of size 1 and increases the size of the
  subsets when all the nodes are pruned and no nodes of subset-size L=1 are
  available" (§3.4.2).  Algorithm 3.2's ``should Increment L`` is exactly
  "every combination was marked"; prediction uses the same rule before the
  update, which is how the §3.4.1 example predicts from size-1 nodes for
  ``Y-Ba`` after the size-2 node ``B-P`` was created.  An item never seen
  before is unmarked, so it keeps ``L`` at 1.
* *Y keeps duplicates* ("Y.Add" per matching node), so the random index
  weighs a behaviour by its number of matching supporters.
* *Attacks* between behaviour nodes are all pairs (Step 1) and are implicit in
  memory; :mod:`learners.persistence` writes them out.
* The §3.4.1 narrative also adds ``R-P`` and ``G-P`` to ``Ask`` when ``P`` is
  pruned at ``B-P``; Algorithm 3.2 only sees the current instance's
  combinations, so this implementation (the algorithm) does not — see the
  worked-example test for the resulting node count.

Expert rules (:mod:`learners.expert`) are supporting nodes that fire when all
their premises hold; a supporting node attacked by an expert argument that
``reasoning.grounded`` accepts does not fire.
"""

from __future__ import annotations

import random
from itertools import combinations

from learners.base import AND, Guess, Instance, Vocabulary, items_of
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


class AABL(Persistent):
    """Accelerated argumentation-based online incremental learner (Algorithm 3.1).

    ``max_size`` is the largest subset size (thesis: 2); ``seed`` seeds the
    random choices of Algorithm 3.1.
    """

    kind = "AABL"

    def __init__(self, max_size: int = 2, seed: int | None = None) -> None:
        self.max_size = max_size
        self.seed = seed
        self._rng = random.Random(seed)
        self.vocab = Vocabulary()
        self.behaviours: list[str] = []
        self.supports: dict[int, str] = {}
        self.marked: set[int] = set()
        self.expert = ExpertKnowledge()
        self._expert_rules: list[tuple[int, str, str]] = []
        self._defeated: set[int] = set()

    @staticmethod
    def combs(bits: list[int], size: int) -> list[int]:
        """The combinations of ``size`` of the instance's items (as masks)."""
        if size == 1:
            return bits
        return [sum(c) for c in combinations(bits, size)]

    def _level(self, x: Instance) -> list[int]:
        """The instance's combinations at its size ``L`` (see module docstring)."""
        names = items_of(x)
        bits = self.vocab.bits(names, grow=False)
        if len(bits) < len(names):
            return bits
        for size in range(1, self.max_size + 1):
            found = self.combs(bits, size)
            if any(c not in self.marked for c in found):
                return found
        return []

    # -- Algorithm 3.2 ------------------------------------------------------------------
    def update(self, brb: str, combs: list[int]) -> bool:
        """Algorithm 3.2: add ``brb`` (attacks are all pairs), then add, keep or prune
        and mark each combination's support; returns ``should Increment L``."""
        if brb not in self.behaviours:
            self.behaviours.append(brb)
        increment = True
        for c in combs:
            add = True
            supported = self.supports.get(c)
            if supported is not None:
                add = False
                if supported != brb:
                    self.marked.add(c)
                    del self.supports[c]
            if c not in self.marked:
                increment = False
                if add:
                    self.supports[c] = brb
        return increment

    def learn_one(self, x: Instance, y: str) -> None:
        """Algorithm 3.1's update: Algorithm 3.2 at ``L = 1``, raised while it says so."""
        bits = self.vocab.bits(items_of(x))
        size = 1
        increment = self.update(y, self.combs(bits, size))
        while increment and size < self.max_size:
            size += 1
            increment = self.update(y, self.combs(bits, size))

    # -- Algorithm 3.1 ------------------------------------------------------------------
    def set_expert(self, expert: ExpertKnowledge) -> None:
        """Use ``expert``'s rules and attacks from the next prediction on."""
        self.expert = expert
        self._expert_rules = [
            (self.vocab.mask(list(r.premises)), r.conclusion, r.name) for r in expert.rules
        ]
        self._defeated = set()
        if expert.attacks:
            ends = {n for edge in expert.attacks for n in edge}
            rejected = ends - grounded(AF(sorted(ends), expert.attacks))
            by_name = {name: mask for mask, _, name in self._expert_rules}
            for name in rejected:
                if name in by_name:
                    self._defeated.add(by_name[name])
                elif "=" in name:  # a supporting node is named by its combination
                    self._defeated.add(self.vocab.mask(name.split(AND)))

    def matching(self, x: Instance) -> list[tuple[int, str]]:
        """Supporting nodes that fire for ``x``: ``(combination, behaviour)`` pairs."""
        found = [(c, self.supports[c]) for c in self._level(x) if c in self.supports]
        if self._expert_rules:
            mask = self.vocab.mask(items_of(x), grow=False)
            found += [(m, post) for m, post, _ in self._expert_rules if m & ~mask == 0]
        return [(c, b) for c, b in found if c not in self._defeated]

    def predict_ranked(self, x: Instance) -> Guess:
        """``Y`` and the random choice of Algorithm 3.1."""
        self.sync()
        found = self.matching(x)
        if found:
            ys = tuple(b for _, b in found)
            fired = tuple(self.vocab.label(c) for c, _ in found)
            return Guess(first=ys, choice=self._rng.choice(ys), source="first", fired=fired)
        if not self.behaviours:
            return Guess()
        labels = tuple(self.behaviours)
        return Guess(second=labels, choice=self._rng.choice(labels), source="second")

    def predict_one(self, x: Instance) -> str | None:
        """The behaviour to apply to ``x`` (``None`` before any label is known)."""
        return self.predict_ranked(x).choice

    def size(self) -> dict[str, int]:
        """Nodes (behaviours + supporting nodes), relations (undirected attacks +
        supports), weights (none, §3.4.1) and the marked (pruned) combinations."""
        b = len(self.behaviours)
        return {
            "nodes": b + len(self.supports),
            "relations": b * (b - 1) // 2 + len(self.supports),
            "weights": 0,
            "marked": len(self.marked),
        }

    # -- persistence (learners.persistence) ---------------------------------------------
    def records(self) -> Records:
        """Behaviours, supporting nodes with their supports, marked (pruned) nodes."""
        v = self.vocab
        args = [argument(b, "behaviour") for b in self.behaviours]
        rels = behaviour_attacks(self.behaviours)
        for c, b in self.supports.items():
            args.append(argument(v.label(c), "supporter", premises=sorted(v.names(c))))
            rels.append(relation("support", v.label(c), b))
        args += [argument(v.label(c), "pruned", premises=sorted(v.names(c))) for c in self.marked]
        params = {
            "max_size": self.max_size,
            "seed": self.seed,
            "behaviours": self.behaviours,
            "rng": self._rng.getstate(),
        }
        return Records(params, args, rels)

    def restore(self, params, arguments, relations) -> None:
        """Rebuild from :meth:`records`."""
        AABL.__init__(self, params["max_size"], params["seed"])
        self._rng.setstate(rng_state(params["rng"]))
        self.behaviours = list(params["behaviours"])
        masks = {a.name: self.vocab.mask(list(a.premises)) for a in arguments if a.premises}
        self.marked = {masks[a.name] for a in arguments if a.kind == "pruned"}
        for r in relations:
            if r.kind == "support":
                self.supports[masks[r.src]] = r.dst
