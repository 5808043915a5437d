"""Shared vocabulary of the argumentation-based learners (thesis chapters 2 and 3).

An instance is a dict of discrete feature values (river style).  Each feature
value becomes an *item* ``"feature=value"``; a feature-value combination (a
supporting node of the BAF, the precondition of a hypothesis) is a set of
items, kept in memory as an ``int`` bit mask over a :class:`Vocabulary` that
grows as new values appear (open-ended learning, §2.1.2).  Behaviour labels
(class labels) are plain strings and are not known in advance either.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

Instance = Mapping[str, Any]
"""A data instance: feature name → discrete value."""

AND = " ∧ "
"""Separator of items in the display name of a combination."""


def item(feature: str, value: Any) -> str:
    """The item ``"feature=value"`` of one feature value."""
    return f"{feature}={value}"


def items_of(x: Instance) -> list[str]:
    """The items of instance ``x`` in feature order."""
    return [item(f, v) for f, v in x.items()]


class Vocabulary:
    """Item ↔ bit index; a combination is the ``int`` with the bits of its items."""

    def __init__(self) -> None:
        self.bit: dict[str, int] = {}
        self.items: list[str] = []

    def add(self, name: str) -> int:
        """The bit mask of item ``name``, interning it when new."""
        b = self.bit.get(name)
        if b is None:
            b = self.bit[name] = len(self.items)
            self.items.append(name)
        return 1 << b

    def mask(self, names: list[str] | tuple[str, ...], *, grow: bool = True) -> int:
        """The combination of ``names``; with ``grow=False`` unknown items are left out
        (no stored combination can contain them)."""
        m = 0
        for n in names:
            b = self.bit.get(n)
            if b is not None:
                m |= 1 << b
            elif grow:
                m |= self.add(n)
        return m

    def bits(self, names: list[str], *, grow: bool = True) -> list[int]:
        """One single-item mask per known (or, with ``grow``, interned) item."""
        out = []
        for n in names:
            b = self.bit.get(n)
            if b is not None:
                out.append(1 << b)
            elif grow:
                out.append(self.add(n))
        return out

    def names(self, mask: int) -> tuple[str, ...]:
        """The items of ``mask``, in interning order."""
        out = []
        while mask:
            low = mask & -mask
            out.append(self.items[low.bit_length() - 1])
            mask ^= low
        return tuple(out)

    def label(self, mask: int) -> str:
        """Display name of a combination: its items sorted, joined by ``∧``."""
        return AND.join(sorted(self.names(mask)))


def submasks(mask: int) -> Iterator[int]:
    """Every non-empty subset of ``mask`` (the powerset ``P(d_t)`` of Eq. 2.4 minus ∅)."""
    s = mask
    while s:
        yield s
        s = (s - 1) & mask


def hypothesis_name(pre: str, post: str) -> str:
    """Display name (and KB argument name) of the hypothesis ``pre → post``."""
    return f"{pre} → {post}"


@dataclass(frozen=True)
class Guess:
    """What a learner proposes for one instance.

    ``first`` are the first-guess candidates (ABL: the post-conditions of the
    best matching grounded hypotheses, Eq. 2.16–2.18; AABL: the list ``Y`` of
    Algorithm 3.1, one entry per matching supporting node), ``second`` the
    second guesses (ABL: Algorithm 2.3; AABL: every known label when ``Y`` is
    empty), ``choice`` the single behaviour to apply (``None`` when nothing is
    known) and ``source`` where it came from: ``"first"``, ``"second"`` or
    ``"none"``.
    """

    first: tuple[str, ...] = ()
    second: tuple[str, ...] = ()
    choice: str | None = None
    source: str = "none"
    fired: tuple[str, ...] = field(default=(), compare=False)


class Learner(Protocol):
    """The river-style interface both learners share."""

    def learn_one(self, x: Instance, y: str) -> None: ...

    def predict_one(self, x: Instance) -> str | None: ...

    def predict_ranked(self, x: Instance) -> Guess: ...
