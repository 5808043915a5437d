"""ABL for several successful behaviours per state (thesis §2.4.10, Eq. 2.19).

When more than one recovery behaviour may succeed and their rewards are not
known in advance, the thesis changes ABL in three places:

* the reward of a behaviour is ``1 / run-time`` when it succeeds, 0 when it
  fails (Eq. 2.19); the learner only sees the rewards it earns;
* hypotheses become ``pre → post : weight : reward``; the first guess is the
  post-condition of the grounded matching hypotheses with the **highest
  reward**, the weight deciding between equal rewards (Eq. 2.16–2.18 with
  the reward as the first key);
* the behaviour is chosen ε-greedily (ε = 0.05): with probability ε a random
  known behaviour is explored instead of the first guess.

Readings of what §2.4.10 leaves open:

* *Reward of a hypothesis*: the reward depends on the behaviour only
  (Eq. 2.19), so a hypothesis carries the last reward its post-condition
  earned; a behaviour never seen succeeding has no reward and no hypotheses.
* *What counts as wrong* (Algorithm 2.1's "first guess was not correct"):
  the first guess failed, there was none, or an explored behaviour succeeded
  with a higher reward than the first guess's.  Then the BAF learns the
  successful behaviour and hypotheses are generated as in ABL, the
  not-correctly rule included, so the better behaviour's rule attacks the
  worse one (Eq. 2.15).
* *An explored behaviour that succeeds with a lower reward* than the first
  guess teaches nothing: the first guess stays the best behaviour known, and
  supporting the worse one would make it the BAF's best (Eq. 2.8 counts
  *best* behaviours).
* *Attacks* stay those of Eq. 2.15 (§2.4.10 does not change them): when two
  behaviours both succeed under one precondition, their hypotheses defeat
  each other and the choice falls to more specific preconditions or to the
  BAF's second guess (Algorithm 2.3).
"""

from __future__ import annotations

from collections.abc import Iterable

from learners.abl import ABL, Hypothesis
from learners.base import Guess, Instance, items_of


class RewardABL(ABL):
    """ABL with rewards and ε-greedy exploration (§2.4.10); ``epsilon`` = 0.05."""

    kind = "ABL-eps"

    def __init__(self, threshold: float = 0.4, seed: int | None = None, epsilon: float = 0.05):
        super().__init__(threshold, seed)
        self.epsilon = epsilon
        self.rewards: dict[str, float] = {}

    def reward(self, behaviour: str) -> float:
        """The reward ``behaviour`` earned when it last succeeded (0 if never)."""
        return self.rewards.get(behaviour, 0.0)

    def best_hypotheses(self, x: Instance) -> list[Hypothesis]:
        """The grounded matching hypotheses with the highest reward, then weight."""
        mask = self.vocab.mask(items_of(x), grow=False)
        matching = [h for h in self.grounded_hypotheses() if h.pre & ~mask == 0]
        if not matching:
            return []
        top = max((self.reward(h.post), h.weight) for h in matching)
        return [h for h in matching if (self.reward(h.post), h.weight) == top]

    def predict_ranked(self, x: Instance) -> Guess:
        """ABL's guess, or with probability ε a random known behaviour (``explore``)."""
        guess = super().predict_ranked(x)
        if self.behaviours and self._rng.random() < self.epsilon:
            choice = self._rng.choice(self.behaviours)
            return Guess(guess.first, guess.second, choice, "explore", guess.fired)
        return guess

    def learn_one(
        self, x: Instance, y: str, reward: float | None = None, failed: Iterable[str] = ()
    ) -> None:
        """Learn that ``y`` succeeded on ``x`` earning ``reward`` (Eq. 2.19), after the
        behaviours in ``failed`` failed.  Without ``reward`` the behaviour's last
        reward is kept (a single-success stream: every success is the best)."""
        self.sync()
        if reward is not None:
            self.rewards[y] = reward
        best = self.best_hypotheses(x)
        guess = self._first_guess(best)
        untried = guess is not None and guess != y and guess not in set(failed)
        if untried and self.reward(y) <= self.reward(guess):
            return  # a worse explored success: the first guess stays the best
        self.update_baf(x, y)
        if guess == y:
            return
        wrong = [h for h in best if h.post == guess]
        self.update_af(self.generate(y, wrong))

    def records(self):
        records = super().records()
        records.params.update(epsilon=self.epsilon, rewards=self.rewards)
        return records

    def restore(self, params, arguments, relations) -> None:
        super().restore(params, arguments, relations)
        self.epsilon = params["epsilon"]
        self.rewards = dict(params["rewards"])
