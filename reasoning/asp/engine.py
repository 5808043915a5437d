"""The ASP engine: Dung semantics by our clingo encodings (``*.lp`` in this package).

Exposes the same :func:`grounded`, :func:`extensions` and :func:`find_extension`
as :mod:`reasoning.native`; both inherit the tasks from
:class:`reasoning.engine.Engine`.  Python only grounds each program once,
solves it under assumptions over argument indices (``include``/``exclude``)
and maps models back (:mod:`.driver`).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence

import numpy as np

from reasoning.asp.driver import Program, models
from reasoning.engine import SEARCH_MODES, Engine, Names
from reasoning.framework import AF

PROGRAMS: dict[str, list[str]] = {
    "CF": ["cf.lp"],
    "AD": ["cf.lp", "adm.lp"],
    "CO": ["cf.lp", "adm.lp", "com.lp"],
    "ST": ["cf.lp", "stb.lp"],
    "PR": ["cf.lp", "adm.lp", "prf.lp"],
}
"""Encodings per semantics, loaded together."""

DOM_REC = ("--heuristic=Domain", "--enum-mode=domRec")
"""Enumerate the answer sets that are ⊆-maximal on the ``#heuristic … [1,true]`` atoms."""

BRAVE = ("--enum-mode=brave",)

ESCAPE_RULES = """
esc_done(K) :- esc(K), in(X), not esc_member(K, X).
:- esc(K), not esc_done(K).
"""
"""``E ⊄ P_K`` for every fact ``esc(K)``, with ``P_K`` given by ``esc_member(K, X)``."""


def _indices(fw: AF, names: Iterable[str]) -> list[int]:
    """Sorted positions of ``names`` in ``fw.names``."""
    index = fw.index
    return sorted(index[a] for a in names)


def _escape_rules(fw: AF, escape: Sequence[Names]) -> str:
    """Facts and rules for ``E ⊄ P`` for every ``P`` in ``escape``."""
    lines = []
    for k, p in enumerate(escape):
        lines.append(f"esc({k}).")
        lines += [f"esc_member({k}, {i})." for i in _indices(fw, p)]
    if escape:
        lines.append(ESCAPE_RULES)
    return "\n".join(lines)


def _range(fw: AF, ext: Names) -> frozenset[int]:
    """Indices of ``E ∪ E⁺``."""
    members = np.zeros(len(fw.names), bool)
    members[_indices(fw, ext)] = True
    return frozenset(np.flatnonzero(members).tolist()) | frozenset(fw.dst[members[fw.src]].tolist())


def _last(results: Iterator[Names]) -> Names:
    """The last model of a brave/cautious enumeration: the consequence set."""
    final = frozenset()
    for final in results:  # noqa: B007 - only the last approximation matters
        pass
    return final


class AspEngine(Engine):
    """clingo engine (see the encodings for each semantics)."""

    name = "asp"

    def grounded(self, fw: AF) -> Names:
        return next(models(fw, ["grd.lp"], limit=1))

    def search(
        self,
        fw: AF,
        mode: str,
        include: Names = frozenset(),
        exclude: Names = frozenset(),
        escape: Sequence[Names] = (),
    ) -> Iterator[Names]:
        """One grounding; ``include``/``exclude`` as assumptions, ``escape`` as rules."""
        assert mode in SEARCH_MODES and not (mode == "PR" and exclude)
        options = DOM_REC if mode == "PR" else ()
        program = Program(fw, PROGRAMS[mode], extra=_escape_rules(fw, escape), options=options)
        return program.models(_indices(fw, include), _indices(fw, exclude))

    def _preferred_avoiding(self, fw: AF, include: Names, exclude: Names) -> Names | None:
        """The counter-example loop of the base class on one grounded program
        (complete extensions with the preferred heuristic, domRec): each round asks,
        under assumptions, for a ⊆-maximal complete ``C ⊇ include`` avoiding
        ``exclude`` (``C = include`` in the first round), then for a preferred
        ``P ⊇ C``; a ``P`` that meets ``exclude``
        becomes the constraint ``E ⊄ P`` for the next rounds (Cegartix, Dvořák et
        al. 2014; the constraint is closed under supersets, so the ⊆-maximal models
        satisfying it are still preferred extensions)."""
        program = Program(fw, [*PROGRAMS["CO"], "prf.lp"], options=DOM_REC)
        inside, outside = _indices(fw, include), _indices(fw, exclude)
        seed = inside  # first round: the first preferred P ⊇ include, often the answer
        while True:
            grown = next(program.models(seed, limit=1), None)
            if grown is None or not grown & exclude:
                return grown
            program.forbid_subsets_of(_indices(fw, grown))
            found = next(program.models(inside, outside, limit=1), None)
            if found is None:
                return None
            seed = _indices(fw, found)

    def range_maximal(self, fw: AF, base: str) -> Iterator[Names]:
        """Two passes: domRec on ``in_range/1`` yields one extension per ⊆-maximal
        range; then every ``base``-extension with exactly that range."""
        program = [*PROGRAMS[base], "range.lp"]
        everything = frozenset(range(len(fw.names)))
        for witness in list(models(fw, program, options=DOM_REC)):
            r = _range(fw, witness)
            extra = "\n".join(
                [f":- not in_range({i})." for i in sorted(r)]
                + [f":- in_range({i})." for i in sorted(everything - r)]
            )
            yield from models(fw, program, extra=extra)

    def ideal(self, fw: AF) -> Names:
        """Two brave runs (see ``idl.lp``): the credulously accepted arguments
        ``CA`` (union of all admissible sets), then the union of the admissible
        subsets of ``Ψ``."""
        credulous = _last(models(fw, PROGRAMS["AD"], options=BRAVE))
        facts = "\n".join(f"cred({i})." for i in _indices(fw, credulous))
        return _last(models(fw, [*PROGRAMS["AD"], "idl.lp"], extra=facts, options=BRAVE))


ENGINE = AspEngine()
grounded = ENGINE.grounded
extensions = ENGINE.extensions
find_extension = ENGINE.find_extension

__all__ = ["ENGINE", "AspEngine", "extensions", "find_extension", "grounded"]
