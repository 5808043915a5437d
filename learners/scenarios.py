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

Each attempt draws a new state uniformly.  The environment only answers
success or failure; after a wrong first guess the behaviours are tried in
order of run-time, so the first success is the best behaviour (§2.4.10).
"""

from __future__ import annotations

import random
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from itertools import product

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

    def table(self, rng: random.Random) -> dict[tuple[str, ...], str]:
        """A random best-behaviour table over the keys of the relevant locations."""
        out = {}
        for key in product(VALUES, repeat=len(self.relevant)):
            empty = all(v == NONE for v in key)
            out[key] = "Continue" if empty else rng.choice(OBSTACLE_BEHAVIOURS)
        return out

    def key(self, state: State) -> tuple[str, ...]:
        return tuple(state[f"loc{i}"] for i in self.relevant)

    def states(self, rng: random.Random) -> Iterator[State]:
        """An endless stream of uniformly random states."""
        while True:
            yield {f"loc{i}": rng.choice(VALUES) for i in range(1, self.locations + 1)}

    def stream(self, rng: random.Random, attempts: int) -> list[tuple[State, str]]:
        """One run: a fresh table, then ``attempts`` states with their best behaviour."""
        table = self.table(rng)
        states = self.states(rng)
        return [(s, table[self.key(s)]) for s in (next(states) for _ in range(attempts))]


SCENARIOS = {
    "1": Scenario("scenario 1", 6, (5,)),
    "2": Scenario("scenario 2", 9, (5, 8)),
    "3": Scenario("scenario 3", 12, (5, 8)),
}


def scenario(name: str) -> Scenario:
    """``1``, ``2``, ``3`` or ``locations:N``."""
    if name in SCENARIOS:
        return SCENARIOS[name]
    if name.startswith("locations:"):
        n = int(name.split(":", 1)[1])
        if n < 5:
            raise ValueError("locations:N needs N ≥ 5 (location 5 is the relevant one)")
        return Scenario(f"{n} locations", n, (5,))
    raise ValueError(f"unknown scenario {name!r}; known: 1 2 3 locations:N")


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


def ceiling_curve(stream: list[tuple[State, str]], sc: Scenario, guessing: bool) -> list[float]:
    """Successes of an oracle that knows the table but must see each relevant key
    once before it can answer it; with ``guessing`` it guesses an unseen key's
    behaviour uniformly among the three obstacle behaviours (expected value)."""
    seen: set[tuple[str, ...]] = set()
    out = []
    for state, _ in stream:
        key = sc.key(state)
        if key in seen:
            out.append(1.0)
        else:
            empty = all(v == NONE for v in key)
            out.append(1 / len(OBSTACLE_BEHAVIOURS) if guessing and not empty else 0.0)
            seen.add(key)
    return out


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
