"""The robot failure-recovery scenarios (thesis §2.3, §3.3) and the §2.4.1 example.

A state shows one of 13 things at each location ``loc1 … locN``: an obstacle
of 3 types × 4 colours (``red-ball`` …) or ``none``.  The best recovery
behaviour depends on the relevant locations only, through a table drawn at
random for each run (§2.5.1): each key of obstacles at the relevant locations
maps to one of Push, Ask or Alternative route, uniformly; the key with no
obstacle at any relevant location maps to Continue ("when there is no
obstacle ahead of the robot, the best recovery behavior is Continue", §2.4).

* scenario 1: 6 locations, location 5 relevant (13 keys);
* scenario 2: 9 locations, locations 5 and 8 relevant (169 keys);
* scenario 3: 12 locations, locations 5 and 8 relevant;
* ``locations:N``: N locations, location 5 relevant (thesis Fig. 3.6).

The table over *all* keys of the relevant locations (``table="joint"``, 169
keys in scenarios 2 and 3) is the reading of "a randomly generated table like
Table 2.1" for several relevant locations.  The thesis does not say how two
relevant locations combine; ``table="path"`` is the other reading its Fig. 2.4
allows: the first obstacle on the robot's path decides (location 5, else
location 8), each relevant location with its own random 12-entry table, so
scenario 2 has 25 keys instead of 169.

Each attempt draws a new state uniformly.  The environment only answers
success or failure; after a wrong first guess the behaviours are tried in
order of run-time, so the first success is the best behaviour (§2.4.10).
"""

from __future__ import annotations

import random
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from itertools import product
from typing import Any

COLOURS = ("red", "green", "blue", "yellow")
TYPES = ("ball", "box", "person")
NONE = "none"
VALUES = (NONE, *(f"{c}-{t}" for c in COLOURS for t in TYPES))
RUN_TIME = {"Continue": 2.0, "Ask": 4.0, "Push": 5.0, "Alt": 10.0}
"""Recovery behaviours and their run-times in seconds (§2.3.1)."""
BEHAVIOURS = tuple(sorted(RUN_TIME, key=RUN_TIME.__getitem__))
OBSTACLE_BEHAVIOURS = ("Push", "Ask", "Alt")

State = dict[str, str]


@dataclass(frozen=True)
class Scenario:
    """``locations`` locations of which ``relevant`` (1-based) decide the behaviour."""

    name: str
    locations: int
    relevant: tuple[int, ...]
    table_kind: str = "joint"

    def keys(self) -> list[tuple[str, ...]]:
        """Every key :meth:`key` can return."""
        if self.table_kind == "path":
            obstacles = [v for v in VALUES if v != NONE]
            return [(f"loc{i}", v) for i in self.relevant for v in obstacles] + [(NONE,)]
        return list(product(VALUES, repeat=len(self.relevant)))

    def table(self, rng: random.Random) -> dict[tuple[str, ...], str]:
        """A random best-behaviour table: each key with an obstacle maps to Push,
        Ask or Alt uniformly, the obstacle-free key to Continue."""
        out = {}
        for key in self.keys():
            empty = all(v == NONE for v in key)
            out[key] = "Continue" if empty else rng.choice(OBSTACLE_BEHAVIOURS)
        return out

    def key(self, state: State) -> tuple[str, ...]:
        """What decides the behaviour of ``state``: the values at the relevant
        locations (``joint``), or the first obstacle on the path (``path``)."""
        if self.table_kind == "path":
            for i in self.relevant:
                if state[f"loc{i}"] != NONE:
                    return (f"loc{i}", state[f"loc{i}"])
            return (NONE,)
        return tuple(state[f"loc{i}"] for i in self.relevant)

    def states(self, rng: random.Random) -> Iterator[State]:
        """An endless stream of uniformly random states."""
        while True:
            yield {f"loc{i}": rng.choice(VALUES) for i in range(1, self.locations + 1)}

    def _draw(
        self, rng: random.Random, attempts: int
    ) -> tuple[dict[tuple[str, ...], str], list[State]]:
        """A fresh table, then ``attempts`` states."""
        table = self.table(rng)
        states = self.states(rng)
        return table, [next(states) for _ in range(attempts)]

    def stream(self, rng: random.Random, attempts: int) -> list[tuple[State, str]]:
        """One run: a fresh table, then ``attempts`` states with their best behaviour."""
        table, states = self._draw(rng, attempts)
        return [(s, table[self.key(s)]) for s in states]

    def multi_stream(
        self, rng: random.Random, attempts: int, p: float = 0.5
    ) -> list[tuple[State, frozenset[str]]]:
        """One run of the multi-success reading (§2.4.10): the table and states of
        :meth:`stream` with the same ``rng``; each key's table behaviour succeeds
        and so does each slower behaviour, independently with probability ``p``
        (Alt "may not always lead to success", §2.3.1), so the table behaviour
        stays the best (fastest successful) one."""
        table, states = self._draw(rng, attempts)
        successes = {
            key: frozenset(
                b for b in BEHAVIOURS if b == best or (slower(b, best) and rng.random() < p)
            )
            for key, best in table.items()
        }
        return [(s, successes[self.key(s)]) for s in states]


SCENARIOS = {
    "1": Scenario("scenario 1", 6, (5,)),
    "2": Scenario("scenario 2", 9, (5, 8)),
    "3": Scenario("scenario 3", 12, (5, 8)),
}


TABLES = ("joint", "path")


class UnknownScenarioError(ValueError):
    """A scenario name that is none of ``1``, ``2``, ``3`` or ``locations:N``."""


def scenario(name: str, table: str = "joint") -> Scenario:
    """``1``, ``2``, ``3`` or ``locations:N``, with the ``joint`` or ``path`` table."""
    if table not in TABLES:
        raise ValueError(f"unknown table {table!r}; known: {' '.join(TABLES)}")
    if name in SCENARIOS:
        return replace(SCENARIOS[name], table_kind=table)
    if name.startswith("locations:"):
        count = name.split(":", 1)[1]
        if not count.isdigit():
            raise ValueError(f"locations:N needs a whole number N, not {count!r}")
        n = int(count)
        if n < 5:
            raise ValueError("locations:N needs N ≥ 5 (location 5 is the relevant one)")
        return Scenario(f"{n} locations", n, (5,), table)
    raise UnknownScenarioError(f"unknown scenario {name!r}; known: 1 2 3 locations:N")


def seen_keys(stream: list[tuple[State, Any]], sc: Scenario) -> list[bool]:
    """Per attempt: whether its key (:meth:`Scenario.key`) came up before in the run."""
    seen: set[tuple[str, ...]] = set()
    out = []
    for state, _ in stream:
        key = sc.key(state)
        out.append(key in seen)
        seen.add(key)
    return out


def slower(a: str, b: str) -> bool:
    """Whether behaviour ``a`` takes longer than ``b`` (§2.3.1 run-times)."""
    return RUN_TIME[a] > RUN_TIME[b]


def best_of(outcome: str | frozenset[str]) -> str:
    """The best behaviour of an attempt: the behaviour itself, or the fastest of
    the behaviours that succeed (multi-success streams)."""
    if isinstance(outcome, str):
        return outcome
    return min(outcome, key=RUN_TIME.__getitem__)


def reward(behaviour: str) -> float:
    """Eq. 2.19: the reward of a successful behaviour is 1 / run-time."""
    return 1.0 / RUN_TIME[behaviour]


def multi_episode(
    choice: str | None, successes: frozenset[str], behaviours: tuple[str, ...] = BEHAVIOURS
) -> tuple[bool, str, list[str]]:
    """One attempt when several behaviours may succeed (§2.4.10): the choice
    first, then the others in run-time order until one succeeds.  Returns
    (the choice was the best behaviour, the behaviour that succeeded, the
    behaviours tried)."""
    tried = [] if choice is None else [choice]
    if choice in successes:
        return choice == best_of(successes), choice, tried
    for b in behaviours:
        if b not in tried:
            tried.append(b)
            if b in successes:
                return False, b, tried
    raise ValueError("no behaviour succeeds")


def episode(
    guess: str | None, best: str, behaviours: tuple[str, ...] = BEHAVIOURS
) -> tuple[bool, str, list[str]]:
    """One failure-recovery attempt against an environment that answers only
    success (the best behaviour) or failure: the guess first, then the others in
    run-time order (§2.4.10).  Returns (first try succeeded, the behaviour that
    succeeded, the behaviours tried)."""
    succeeds: Callable[[str], bool] = best.__eq__
    tried = [] if guess is None else [guess]
    if guess is not None and succeeds(guess):
        return True, guess, tried
    for b in behaviours:
        if b not in tried:
            tried.append(b)
            if succeeds(b):
                return False, b, tried
    return False, best, tried


def ceiling_curve(stream: list[tuple[State, Any]], sc: Scenario, guessing: bool) -> list[float]:
    """Successes of an oracle that knows the table but must see each relevant key
    once before it can answer it; with ``guessing`` it guesses an unseen key's
    behaviour uniformly among the three obstacle behaviours (expected value)."""
    guess = 1 / len(OBSTACLE_BEHAVIOURS) if guessing else 0.0
    return [
        1.0 if seen else (guess if best_of(outcome) != "Continue" else 0.0)
        for seen, (_, outcome) in zip(seen_keys(stream, sc), stream, strict=True)
    ]


TABLE_2_1 = (
    ("red", "ball", "Push"),
    ("red", "box", "Alt"),
    ("red", "person", "Ask"),
    ("green", "ball", "Push"),
    ("green", "box", "Alt"),
    ("green", "person", "Ask"),
    ("blue", "ball", "Push"),
    ("blue", "box", "Alt"),
    ("blue", "person", "Alt"),
    ("yellow", "ball", "Push"),
    ("yellow", "box", "Alt"),
    ("yellow", "person", "Ask"),
    ("none", "none", "Continue"),
)
"""Thesis Table 2.1 (= Table 3.1), in the order the §2.4.1 / §3.4.1 examples see it."""


def table_2_1_stream() -> list[tuple[State, str]]:
    """The worked example's stream: one location with a colour and a type feature."""
    return [({"color": c, "type": t}, b) for c, t, b in TABLE_2_1]
