"""Labelling-based backtracking search with propagation (native engine).

A search state labels every argument ``BLANK`` (undecided), ``IN`` (in the
set ``S``), ``OUT`` (attacked by ``S``), ``MUST_OUT`` (attacks ``S`` and is not
yet attacked by it: it still needs an ``IN`` attacker) or ``UNDEC`` (decided
not in ``S``) — the labels of Nofal, Atkinson & Dunne, "Algorithms for
decision problems in argument systems under preferred semantics" (AIJ 2014)
and Modgil & Caminada (2009, §6).  The search branches on a ``BLANK``
argument, first ``IN`` and then excluded, and propagates:

- ``x IN`` ⇒ every target of ``x`` is ``OUT``, every attacker of ``x`` that is
  not ``OUT`` is ``MUST_OUT`` (conflict if any is ``IN``: conflict-freeness);
- a ``MUST_OUT`` argument with no ``BLANK`` attacker left is a dead end, and
  one with a single ``BLANK`` attacker forces that attacker ``IN``;
- complete-based modes: an argument all of whose attackers are ``OUT`` is
  defended and so must be ``IN`` (dead end if it was excluded);
- ``ST``: an excluded argument must be attacked, so it is ``MUST_OUT``.

Distinct leaves have distinct ``IN`` sets, and the ``IN`` branch is explored
first, so if a leaf ``T`` is a strict superset of a leaf ``S`` then ``T`` is
reached before ``S`` (at the decision where their paths part, ``S`` took the
exclusion).  Hence for ``PR`` a leaf is preferred iff it is no subset of a
preferred extension already found (Nofal et al. 2014, Alg. 1), and a state
whose ``IN ∪ BLANK`` lies inside a found one is cut off.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from reasoning.framework import AF

BLANK, IN, OUT, MUST_OUT, UNDEC = range(5)


@dataclass(frozen=True)
class Graph:
    """Adjacency lists of an AF, built once per query from its index arrays."""

    n: int
    attackers: tuple[tuple[int, ...], ...]
    targets: tuple[tuple[int, ...], ...]
    order: tuple[int, ...]
    """Static branching order: most targets per attacker first."""

    @classmethod
    def of(cls, fw: AF) -> Graph:
        return cls.from_edges(len(fw.names), fw.src, fw.dst)

    @classmethod
    def from_edges(cls, n: int, src: np.ndarray, dst: np.ndarray) -> Graph:
        """The graph on arguments ``0 … n-1`` with attacks ``src[k] → dst[k]``."""
        return cls(n, _rows(dst, src, n), _rows(src, dst, n), _order(src, dst, n))

    def range_mask(self, in_mask: int) -> int:
        """Bitmask of ``S ∪ S⁺`` for ``S`` given as a bitmask."""
        out = in_mask
        for i in bits(in_mask):
            for t in self.targets[i]:
                out |= 1 << t
        return out


def _rows(key: np.ndarray, value: np.ndarray, n: int) -> tuple[tuple[int, ...], ...]:
    """Group ``value`` by ``key`` into ``n`` tuples."""
    order = np.argsort(key, kind="stable")
    bounds = np.cumsum(np.bincount(key, minlength=n))[:-1] if n else []
    return tuple(tuple(row.tolist()) for row in np.split(value[order], bounds)) if n else ()


def _order(src: np.ndarray, dst: np.ndarray, n: int) -> tuple[int, ...]:
    outdeg = np.bincount(src, minlength=n)
    indeg = np.bincount(dst, minlength=n)
    return tuple(np.lexsort((np.arange(n), -(outdeg + 1) / (indeg + 1))).tolist())


def bits(mask: int) -> Iterator[int]:
    while mask:
        low = mask & -mask
        yield low.bit_length() - 1
        mask ^= low


class _State:
    """One node of the search: labels, OUT-attacker counters and the ``IN ∪ BLANK`` mask."""

    __slots__ = ("label", "outs", "possible", "cursor", "obligations")

    def __init__(
        self, label: list[int], outs: list[int], possible: int, cursor: int, obligations: list[int]
    ) -> None:
        self.label = label
        self.outs = outs
        self.possible = possible
        self.cursor = cursor
        self.obligations = obligations  # arguments made MUST_OUT, newest last

    def copy(self) -> _State:
        return _State(
            self.label.copy(), self.outs.copy(), self.possible, self.cursor, self.obligations.copy()
        )


class Search:
    """Enumerate the extensions of one semantics over a :class:`Graph`.

    ``mode`` is ``CF``, ``AD``, ``CO``, ``ST`` or ``PR`` (see
    :meth:`reasoning.engine.Engine.search` for the constraints).
    """

    def __init__(self, graph: Graph, mode: str) -> None:
        self.g = graph
        self.defend = mode != "CF"
        self.complete = mode in {"CO", "ST", "PR"}  # every preferred/stable set is complete
        self.stable = mode == "ST"
        self.maximal = mode == "PR"

    # -- propagation (each returns False on a dead end) ---------------------------------
    def _set_in(self, st: _State, queue: list[int]) -> bool:
        g, label = self.g, st.label
        while queue:
            x = queue.pop()
            if label[x] == IN:
                continue
            if label[x] != BLANK:
                return False
            label[x] = IN
            for y in g.targets[x]:
                if not self._set_out(st, y, queue):
                    return False
            for z in g.attackers[x]:
                lz = label[z]
                if lz == IN:
                    return False
                if lz == BLANK or (lz == UNDEC and self.defend):
                    st.possible &= ~(1 << z)
                    if not self.defend:
                        label[z] = UNDEC
                    elif not self._must_out(st, z, queue):
                        return False
                    if lz == BLANK and not self._lost_in(st, z, queue):
                        return False
        return True

    def _set_out(self, st: _State, y: int, queue: list[int]) -> bool:
        label = st.label
        ly = label[y]
        if ly == OUT:
            return True
        if ly == IN:
            return False
        label[y] = OUT
        st.possible &= ~(1 << y)
        if self.complete:
            g, outs = self.g, st.outs
            for t in g.targets[y]:
                outs[t] += 1
                if outs[t] == len(g.attackers[t]):
                    if label[t] == BLANK:
                        queue.append(t)
                    elif label[t] in (UNDEC, MUST_OUT):  # defended, yet excluded or attacking S
                        return False
        return ly != BLANK or self._lost_in(st, y, queue)

    def _lost_in(self, st: _State, z: int, queue: list[int]) -> bool:
        """``z`` can no longer be ``IN``: re-check the ``MUST_OUT`` arguments it attacks."""
        label = st.label
        return all(
            label[m] != MUST_OUT or self._check_must_out(st, m, queue) for m in self.g.targets[z]
        )

    def _must_out(self, st: _State, m: int, queue: list[int]) -> bool:
        """Label ``m`` ``MUST_OUT`` and record the obligation."""
        st.label[m] = MUST_OUT
        st.obligations.append(m)
        return self._check_must_out(st, m, queue)

    def _check_must_out(self, st: _State, m: int, queue: list[int]) -> bool:
        """``m`` needs an ``IN`` attacker: fail without a candidate, force a single one.
        An ``IN`` attacker whose targets are still being labelled ``OUT`` counts."""
        label = st.label
        blank = []
        for b in self.g.attackers[m]:
            if label[b] == IN:
                return True
            if label[b] == BLANK:
                blank.append(b)
        if len(blank) == 1:
            queue.append(blank[0])
        return bool(blank)

    def _exclude(self, st: _State, x: int) -> bool:
        label = st.label
        if label[x] == IN:
            return False
        if label[x] != BLANK:
            return True
        queue: list[int] = []
        label[x] = UNDEC
        st.possible &= ~(1 << x)
        if self.complete and st.outs[x] == len(self.g.attackers[x]):
            return False
        if self.stable and not self._must_out(st, x, queue):
            return False
        return self._lost_in(st, x, queue) and self._set_in(st, queue)

    # -- search --------------------------------------------------------------------------
    def _root(self, include: Iterable[int], exclude: Iterable[int]) -> _State | None:
        g = self.g
        st = _State([BLANK] * g.n, [0] * g.n, (1 << g.n) - 1, 0, [])
        ok = all(self._exclude(st, x) for x in range(g.n) if x in g.attackers[x])
        if ok and self.complete:
            ok = self._set_in(st, [x for x in range(g.n) if not g.attackers[x]])
        ok = ok and self._set_in(st, list(include))
        ok = ok and all(self._exclude(st, x) for x in exclude)
        return st if ok else None

    def _choose(self, st: _State) -> int:
        """The next branching argument, or -1 at a leaf.  Fail-first: a ``BLANK``
        attacker of the newest open ``MUST_OUT`` obligation (so that defences are
        chosen while they matter); otherwise the next ``BLANK`` in static order."""
        label, obligations = st.label, st.obligations
        while obligations and label[obligations[-1]] != MUST_OUT:
            obligations.pop()
        if obligations:
            return next(b for b in self.g.attackers[obligations[-1]] if label[b] == BLANK)
        order, n = self.g.order, self.g.n
        while st.cursor < n and label[order[st.cursor]] != BLANK:
            st.cursor += 1
        return order[st.cursor] if st.cursor < n else -1

    def run(
        self, include: Iterable[int] = (), exclude: Iterable[int] = (), escape: Sequence[int] = ()
    ) -> Iterator[int]:
        """Yield the ``IN`` sets of the leaves, as bitmasks; ``escape`` holds bitmasks
        ``P`` that every result must not be a subset of."""
        root = self._root(include, exclude)
        if root is None:
            return
        escape = list(escape)
        stack = [root]
        while stack:
            st = stack.pop()
            if any((st.possible & ~p) == 0 for p in escape):
                continue
            x = self._choose(st)
            if x < 0:  # leaf: no BLANK left, so possible == IN
                if self.maximal:
                    escape.append(st.possible)
                yield st.possible
                continue
            other = st.copy()
            if self._exclude(other, x):
                stack.append(other)
            if self._set_in(st, [x]):
                stack.append(st)
