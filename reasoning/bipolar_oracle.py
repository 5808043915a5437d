"""Brute-force bipolar semantics: every subset checked against the literal definitions.

The reference the tests hold :mod:`reasoning.bipolar` to.  It shares no code
with it: complex attacks are closed by applying the one-step rules of
Cayrol & Lagasquie-Schiex (2005, Def. 3) until nothing changes (not the matrix
closed form), and each semantics is its definition from the
:mod:`reasoning.bipolar` docstring, tested on all ``2^n`` subsets.  Exponential:
for frameworks of up to about 12 arguments.
"""

from __future__ import annotations

from collections.abc import Callable
from itertools import combinations

from reasoning.framework import AF, BAF, Edge


def _supports(fw: AF) -> frozenset[Edge]:
    return fw.supports if isinstance(fw, BAF) else frozenset()


def closed_attacks(fw: AF) -> frozenset[Edge]:
    """Direct attacks plus supported (``a sup b, b R c``) and secondary
    (``a R b, b sup c``) attacks, re-applied to a fixpoint."""
    closed = set(fw.attacks)
    supports = _supports(fw)
    while True:
        new = {(a, c) for a, b in supports for b2, c in closed if b == b2}
        new |= {(a, c) for a, b in closed for b2, c in supports if b == b2}
        if new <= closed:
            return frozenset(closed)
        closed |= new


def _supported_by(fw: AF, s: frozenset[str]) -> set[str]:
    """Arguments reachable from ``s`` by one or more supports (``S`` set-supports them)."""
    supports = _supports(fw)
    reached: set[str] = set()
    frontier = set(s)
    while frontier:
        frontier = {b for a, b in supports if a in frontier} - reached
        reached |= frontier
    return reached


def _conflict_free(s: frozenset[str], attacks: frozenset[Edge]) -> bool:
    return not any((a, b) in attacks for a in s for b in s)


def _defends_all(fw: AF, s: frozenset[str], attacks: frozenset[Edge]) -> bool:
    return all(any((c, b) in attacks for c in s) for b in fw.names for a in s if (b, a) in attacks)


def _attacks_outside(fw: AF, s: frozenset[str], attacks: frozenset[Edge]) -> bool:
    return all(any((c, b) in attacks for c in s) for b in fw.names if b not in s)


def _closed_for_support(fw: AF, s: frozenset[str]) -> bool:
    return all(b in s for a, b in _supports(fw) if a in s)


def _safe(fw: AF, s: frozenset[str], attacks: frozenset[Edge]) -> bool:
    attacked = {b for a, b in attacks if a in s}
    return not attacked & (set(s) | _supported_by(fw, s))


def _test(code: str, fw: AF) -> Callable[[frozenset[str]], bool]:
    closed = closed_attacks(fw)
    direct = fw.attacks
    tests: dict[str, Callable[[frozenset[str]], bool]] = {
        "DAD": lambda s: _conflict_free(s, closed) and _defends_all(fw, s, closed),
        "SAD": lambda s: _safe(fw, s, closed) and _defends_all(fw, s, closed),
        "CAD": lambda s: (
            _conflict_free(s, direct) and _closed_for_support(fw, s) and _defends_all(fw, s, direct)
        ),
        "DST": lambda s: _conflict_free(s, closed) and _attacks_outside(fw, s, closed),
        "CST": lambda s: (
            _conflict_free(s, direct)
            and _closed_for_support(fw, s)
            and _attacks_outside(fw, s, direct)
        ),
    }
    return tests[code]


def oracle_extensions(fw: AF, code: str) -> list[frozenset[str]]:
    """Extensions under bipolar ``code``, sorted like ``bipolar_extensions``."""
    subsets = [frozenset(c) for k in range(len(fw.names) + 1) for c in combinations(fw.names, k)]
    if code in {"DPR", "SPR", "CPR"}:
        admissible = [s for s in subsets if _test(code[0] + "AD", fw)(s)]
        found = [s for s in admissible if not any(s < t for t in admissible)]
    else:
        found = [s for s in subsets if _test(code, fw)(s)]
    return sorted(found, key=lambda e: tuple(sorted(e)))
