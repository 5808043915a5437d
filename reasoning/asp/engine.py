"""The ASP engine: Dung semantics by our clingo encodings (``*.lp`` in this package).

Exposes the same :func:`grounded`, :func:`extensions` and :func:`find_extension`
as :mod:`reasoning.native`; both inherit the tasks from
:class:`reasoning.engine.Engine`.  Python only builds constraint text over
argument indices, grounds, solves and maps models back (:mod:`.driver`).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence

import numpy as np

from reasoning.asp.driver import models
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
    index = fw.index
    return sorted(index[a] for a in names)


def _constraints(
    fw: AF, include: Names = frozenset(), exclude: Names = frozenset(), escape: Sequence[Names] = ()
) -> str:
    lines = [f":- not in({i})." for i in _indices(fw, include)]
    lines += [f":- in({i})." for i in _indices(fw, exclude)]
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
        assert mode in SEARCH_MODES and not (mode == "PR" and exclude)
        options = DOM_REC if mode == "PR" else ()
        extra = _constraints(fw, include, exclude, escape)
        return models(fw, PROGRAMS[mode], extra=extra, options=options)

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
