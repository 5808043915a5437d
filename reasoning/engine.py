"""The engine interface shared by the native and the ASP engine.

An engine implements four primitives — :meth:`Engine.grounded`,
:meth:`Engine.search`, :meth:`Engine.range_maximal` and :meth:`Engine.ideal` —
and inherits every semantics and every task from them, so the two engines
differ only in how they search, never in what a task means.

Argument sets are ``frozenset``s of argument names throughout.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Iterator, Sequence

from reasoning.framework import AF
from reasoning.semantics import check_semantics

SEARCH_MODES = frozenset({"CF", "AD", "CO", "ST", "PR"})
"""Semantics that :meth:`Engine.search` enumerates directly."""

Names = frozenset[str]


class Engine(ABC):
    """Dung semantics over :class:`~reasoning.framework.AF` values (BAFs: attacks only)."""

    name: str

    # -- primitives ------------------------------------------------------------------
    @abstractmethod
    def grounded(self, fw: AF) -> Names:
        """The grounded extension (Dung 1995, Def. 20)."""

    @abstractmethod
    def search(
        self,
        fw: AF,
        mode: str,
        include: Names = frozenset(),
        exclude: Names = frozenset(),
        escape: Sequence[Names] = (),
    ) -> Iterator[Names]:
        """Enumerate the ``mode``-extensions ``E`` (``mode`` in :data:`SEARCH_MODES`) with
        ``include ⊆ E``, ``E ∩ exclude = ∅`` and ``E ⊄ P`` for every ``P`` in ``escape``.

        For ``PR`` the result is the set of preferred extensions satisfying the
        constraints, and ``exclude`` must be empty: a ⊆-maximal admissible set
        among those avoiding ``exclude`` need not be preferred, whereas one among
        those containing ``include`` (or escaping every ``P``) is, because the
        constraint is closed under supersets.
        """

    @abstractmethod
    def range_maximal(self, fw: AF, base: str) -> Iterator[Names]:
        """The ``base``-extensions (``CO`` or ``CF``) whose range ``E ∪ E⁺`` is ⊆-maximal
        among the ranges of all ``base``-extensions: semi-stable for ``CO``
        (Caminada 2006), stage for ``CF`` (Verheij 1996)."""

    @abstractmethod
    def ideal(self, fw: AF) -> Names:
        """The ideal extension (Dung, Mancarella & Toni 2007)."""

    # -- semantics ---------------------------------------------------------------------
    def extensions(self, fw: AF, semantics: str) -> Iterator[Names]:
        """Enumerate the ``semantics``-extensions of ``fw`` (each exactly once)."""
        check_semantics(semantics)
        if semantics == "GR":
            yield self.grounded(fw)
        elif semantics == "ID":
            yield self.ideal(fw)
        elif semantics in SEARCH_MODES:
            yield from self.search(fw, semantics)
        else:
            yield from self._semi_stable_or_stage(fw, semantics)

    def _semi_stable_or_stage(self, fw: AF, semantics: str) -> Iterator[Names]:
        """SST and STG coincide with ST whenever a stable extension exists
        (Caminada 2006, Thm. 3; Verheij 1996): their range is then all of ``AR``."""
        stable = list(self.search(fw, "ST"))
        if stable:
            yield from stable
        else:
            yield from self.range_maximal(fw, "CO" if semantics == "SST" else "CF")

    # -- tasks -------------------------------------------------------------------------
    def find_extension(
        self,
        fw: AF,
        semantics: str,
        include: Names = frozenset(),
        exclude: Names = frozenset(),
    ) -> Names | None:
        """Some ``semantics``-extension ``E`` with ``include ⊆ E`` and ``E ∩ exclude = ∅``,
        or ``None``.  ``SE`` is the unconstrained call, ``DC`` of ``a`` asks for
        ``include={a}`` and ``DS`` of ``a`` for a counter-example ``exclude={a}``.

        CF/AD/CO/ST are constrained searches (AD through CO when only
        ``include`` is given; CF and AD answer ``∅`` when nothing must be
        included); PR with ``exclude`` runs the counter-example loop of
        :meth:`_preferred_avoiding`; GR and ID are unique; SST and STG scan
        their enumeration and stop at the first match.
        """
        check_semantics(semantics)
        if semantics in {"CF", "AD"} and not include:
            return frozenset()  # ∅ is conflict-free and admissible, and avoids everything
        if semantics == "AD" and not exclude:
            # an admissible set S exists iff a complete extension ⊇ S does (Dung 1995,
            # Thm. 25), and complete search propagates far more
            return next(self.search(fw, "CO", include), None)
        if semantics in {"CF", "AD", "CO", "ST"}:
            return next(self.search(fw, semantics, include, exclude), None)
        if semantics == "PR":
            if exclude:
                return self._preferred_avoiding(fw, include, exclude)
            return next(self.search(fw, "PR", include), None)
        return next(
            (e for e in self.extensions(fw, semantics) if include <= e and not e & exclude),
            None,
        )

    def _preferred_avoiding(self, fw: AF, include: Names, exclude: Names) -> Names | None:
        """A preferred extension ``P ⊇ include`` with ``P ∩ exclude = ∅``, or ``None``.

        Loop (as in Cegartix / PrefSAT): find a complete extension ``C`` meeting
        the constraints that is not a subset of any preferred extension already
        refuted; grow it to a preferred ``P ⊇ C``; if ``P`` avoids ``exclude``
        it is the answer, otherwise record ``P`` and repeat.  A wanted ``Q``
        is complete and, being maximal, no subset of a recorded ``P ≠ Q``, so it
        is never cut off; each round records a new preferred extension.
        """
        refuted: list[Names] = []
        while True:
            seed = next(self.search(fw, "CO", include, exclude, refuted), None)
            if seed is None:
                return None
            grown = next(self.search(fw, "PR", seed))
            if not grown & exclude:
                return grown
            refuted.append(grown)
