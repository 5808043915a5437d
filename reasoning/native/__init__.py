"""The native engine: numpy label propagation for GR, labelling search for the rest
(split into strongly connected pieces for CO, ST and PR, :mod:`.decompose`).

Module-level :func:`grounded`, :func:`extensions` and :func:`find_extension`
are bound to one :class:`NativeEngine`; :mod:`reasoning.asp.engine` exposes the
same three functions.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

from reasoning.engine import SEARCH_MODES, Engine, Names
from reasoning.framework import AF
from reasoning.native import decompose, propagation
from reasoning.native.labelling import Graph, Search, bits


class NativeEngine(Engine):
    """Pure-Python/numpy engine (see :mod:`reasoning.native.labelling`)."""

    name = "native"

    def grounded(self, fw: AF) -> Names:
        return propagation.grounded(fw)

    def search(
        self,
        fw: AF,
        mode: str,
        include: Names = frozenset(),
        exclude: Names = frozenset(),
        escape: Sequence[Names] = (),
    ) -> Iterator[Names]:
        """Complete, stable and preferred extensions piecewise
        (:mod:`.decompose`) unless ``escape`` constraints (global ones) are given;
        the other modes by one labelling search over the whole framework."""
        assert mode in SEARCH_MODES and not (mode == "PR" and exclude)
        index = fw.index
        inside, outside = [index[a] for a in include], [index[a] for a in exclude]
        if mode in decompose.DECOMPOSABLE and not escape:
            return decompose.extensions(fw, mode, inside, outside)
        masks = [sum(1 << index[a] for a in p) for p in escape]
        run = Search(Graph.of(fw), mode).run(inside, outside, masks)
        return (_names(fw, mask) for mask in run)

    def _preferred_avoiding(self, fw: AF, include: Names, exclude: Names) -> Names | None:
        """The counter-example loop of the base class on ``AF↓U`` only, ``U`` the
        upstream closure of ``include ∪ exclude``.  Preferred semantics is
        directional (Baroni & Giacomin 2007, AIJ 171): the preferred extensions
        of ``AF↓U`` are the restrictions to ``U`` of those of ``AF``.  So the loop's
        answer ``P_U`` extends to a preferred ``P ⊇ P_U`` of ``AF``, and every such
        ``P`` has ``P ∩ U = P_U`` (``P ∩ U`` is admissible in ``AF↓U``)."""
        index = fw.index
        seeds = [index[a] for a in include | exclude]
        closed = decompose.upstream(len(fw.names), fw.src, fw.dst, seeds)
        found = super()._preferred_avoiding(decompose.restrict(fw, closed), include, exclude)
        return None if found is None else next(self.search(fw, "PR", found))

    def range_maximal(self, fw: AF, base: str) -> Iterator[Names]:
        """Enumerate all ``base``-extensions, group them by range and keep the groups
        whose range is ⊆-maximal."""
        graph = Graph.of(fw)
        by_range: dict[int, list[int]] = {}
        for mask in Search(graph, base).run():
            by_range.setdefault(graph.range_mask(mask), []).append(mask)
        kept: list[int] = []
        for r in sorted(by_range, key=int.bit_count, reverse=True):
            if all(r & ~k for k in kept):  # r ⊄ k (ranges are distinct keys)
                kept.append(r)
                for mask in by_range[r]:
                    yield _names(fw, mask)

    def ideal(self, fw: AF) -> Names:
        """The ideal extension as the largest admissible subset of
        ``Ψ = {a ∈ CA | no attacker of a is in CA}``, ``CA`` the credulously
        PR-accepted arguments (Dunne 2009, "The computational complexity of
        ideal semantics", AIJ 173: every admissible subset of ``Ψ`` is compatible
        with every preferred extension, hence contained in it)."""
        graph = Graph.of(fw)
        credulous = self._credulous(graph)
        psi = {a for a in credulous if not credulous.intersection(graph.attackers[a])}
        return _names(fw, sum(1 << a for a in _largest_admissible_subset(graph, psi)))

    @staticmethod
    def _credulous(graph: Graph) -> set[int]:
        """Arguments in some admissible (equivalently complete) set, i.e. the
        credulously PR-accepted ones, by one constrained complete-extension search
        per argument not yet covered by an earlier witness."""
        accepted: set[int] = set()
        for a in range(graph.n):
            if a not in accepted:
                witness = next(Search(graph, "CO").run([a]), 0)
                accepted.update(bits(witness))
        return accepted


def _largest_admissible_subset(graph: Graph, candidates: set[int]) -> set[int]:
    """Greatest fixed point of ``S ↦ X ∩ F(S)`` from ``S = X`` (``X`` conflict-free):
    every admissible ``T ⊆ X`` stays inside each iterate, and the limit defends
    itself, so it is the ⊆-largest admissible subset of ``X``."""
    current = set(candidates)
    while True:
        defeated = {t for a in current for t in graph.targets[a]}
        kept = {a for a in current if defeated.issuperset(graph.attackers[a])}
        if kept == current:
            return current
        current = kept


def _names(fw: AF, mask: int) -> Names:
    names = fw.names
    return frozenset(names[i] for i in bits(mask))


ENGINE = NativeEngine()
grounded = ENGINE.grounded
extensions = ENGINE.extensions
find_extension = ENGINE.find_extension

__all__ = ["ENGINE", "NativeEngine", "extensions", "find_extension", "grounded"]
