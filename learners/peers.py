"""Peers that see the same streams as ABL/AABL (thesis §2.5.3), behind one interface.

river online classifiers — Hoeffding tree (``ht``), Hoeffding adaptive tree
(``hat``), adaptive random forest (``arf``), one-hot + multinomial (``nb``) and
Bernoulli (``bnb``) naive Bayes, one-hot + k-NN (``knn``) — learn
``(x, best behaviour)`` after every attempt, like the argumentation learners.

``bandit`` is river's contextual :class:`river.bandit.LinUCBDisjoint` on the
one-hot context.  It pulls one of the labels seen so far and is updated with
reward 1 for a success, 0 for a failure; after a failure it is also updated
with the best action and reward 1, "the same procedure as ABL" (§2.5.3).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from types import ModuleType

from learners.base import Guess, Instance, item


def _river(module: str) -> ModuleType:
    """``river.<module>``, imported when a peer is first built: river, with the
    scipy.stats it loads, takes about a second, which every ``seewhy`` command
    would otherwise pay."""
    return importlib.import_module(f"river.{module}")


def _onehot(x: Instance) -> dict[str, float]:
    return {item(f, v): 1.0 for f, v in x.items()}


class RiverPeer:
    """A river classifier as a learner (``predict_one`` may be ``None`` at first)."""

    def __init__(self, model) -> None:
        self.model = model

    def learn_one(self, x: Instance, y: str) -> None:
        self.model.learn_one(dict(x), y)

    def predict_one(self, x: Instance) -> str | None:
        return self.model.predict_one(dict(x))

    def predict_ranked(self, x: Instance) -> Guess:
        y = self.predict_one(x)
        return Guess() if y is None else Guess(first=(y,), choice=y, source="first")


class BanditPeer:
    """LinUCB (disjoint) over the labels seen so far, updated as in §2.5.3."""

    def __init__(self, seed: int | None = None) -> None:
        self.policy = _river("bandit").LinUCBDisjoint(seed=seed)
        self.arms: list[str] = []
        self._last: tuple[dict, str] | None = None

    def predict_one(self, x: Instance) -> str | None:
        if not self.arms:
            return None
        ctx = _onehot(x)
        arm = self.policy.pull(self.arms, context=ctx)
        self._last = (ctx, arm)
        return arm

    def predict_ranked(self, x: Instance) -> Guess:
        y = self.predict_one(x)
        return Guess() if y is None else Guess(first=(y,), choice=y, source="first")

    def learn_one(self, x: Instance, y: str) -> None:
        ctx = _onehot(x)
        if self._last is not None and self._last[0] == ctx:
            pulled = self._last[1]
            self.policy.update(pulled, ctx, 1.0 if pulled == y else 0.0)
            if pulled == y:
                return
        if y not in self.arms:
            self.arms.append(y)
        self.policy.update(y, ctx, 1.0)


class NominalPeer(RiverPeer):
    """A river tree model (Hoeffding tree, adaptive random forest) with every feature
    declared nominal.

    The features of the scenarios and data sets are nominal (string values).  river
    0.27 hands these models, unless they declare ``nominal_attributes``, to its
    numeric-only native backend, which raises on a string; declared, they keep
    river's Python trees, which split a nominal feature multi-way as earlier
    releases did on their own.  ``build(names)`` makes the model once the first
    instance has shown the feature names.
    """

    def __init__(self, build: Callable[[list[str]], object]) -> None:
        super().__init__(None)
        self.build = build

    def learn_one(self, x: Instance, y: str) -> None:
        if self.model is None:
            self.model = self.build(sorted(x))
        super().learn_one(x, y)

    def predict_one(self, x: Instance) -> str | None:
        return None if self.model is None else super().predict_one(x)


def _pipe(model) -> RiverPeer:
    return RiverPeer(_river("preprocessing").OneHotEncoder() | model)


PEERS: dict[str, Callable[[int], object]] = {
    "ht": lambda seed: NominalPeer(
        lambda names: _river("tree").HoeffdingTreeClassifier(nominal_attributes=names)
    ),
    "hat": lambda seed: RiverPeer(_river("tree").HoeffdingAdaptiveTreeClassifier(seed=seed)),
    "arf": lambda seed: NominalPeer(
        lambda names: _river("forest").ARFClassifier(seed=seed, nominal_attributes=names)
    ),
    "nb": lambda seed: _pipe(_river("naive_bayes").MultinomialNB()),
    "bnb": lambda seed: _pipe(_river("naive_bayes").BernoulliNB()),
    "knn": lambda seed: _pipe(_river("neighbors").KNNClassifier()),
    "bandit": lambda seed: BanditPeer(seed=seed),
}
"""Method name → factory taking the run's seed."""
