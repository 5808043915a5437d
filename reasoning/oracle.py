"""Brute-force subset oracle, straight from the definitions; for tests only.

Every subset of ``AR`` (as a bitmask) is checked against the definitions of
Dung (1995) and Baroni, Caminada & Giacomin (KER 2011, §3).  Exponential by
design: refuses frameworks with more than :data:`MAX_ARGUMENTS` arguments.
"""

from __future__ import annotations

from reasoning.framework import AF
from reasoning.semantics import check_semantics

MAX_ARGUMENTS = 12


def extensions(fw: AF, semantics: str) -> list[frozenset[str]]:
    """All ``semantics``-extensions of ``fw``, sorted by their sorted member tuples."""
    check_semantics(semantics)
    n = len(fw.names)
    if n > MAX_ARGUMENTS:
        raise ValueError(f"oracle is limited to {MAX_ARGUMENTS} arguments, got {n}")
    attackers = [0] * n  # attackers[a]: bitmask of b with (b, a) in R
    for s, d in zip(fw.src.tolist(), fw.dst.tolist(), strict=True):
        attackers[d] |= 1 << s
    everything = (1 << n) - 1

    def plus(s: int) -> int:  # S⁺: arguments attacked by S
        return sum(1 << a for a in range(n) if attackers[a] & s)

    def defended(s: int) -> int:  # F(S): arguments all of whose attackers S attacks
        sp = plus(s)
        return sum(1 << a for a in range(n) if attackers[a] & ~sp == 0)

    def conflict_free(s: int) -> bool:
        return all(attackers[a] & s == 0 for a in range(n) if s >> a & 1)

    def admissible(s: int) -> bool:
        return conflict_free(s) and s & ~defended(s) == 0

    def maximal(sets: list[int], key=lambda s: s) -> list[int]:
        """The members of ``sets`` whose ``key`` is ⊆-maximal among all keys."""
        keys = {key(s) for s in sets}
        top = {k for k in keys if not any(k != j and k & ~j == 0 for j in keys)}
        return [s for s in sets if key(s) in top]

    subsets = range(1 << n)
    cf = [s for s in subsets if conflict_free(s)]
    ad = [s for s in cf if admissible(s)]
    co = [s for s in ad if defended(s) == s]
    if semantics == "CF":
        result = cf
    elif semantics == "AD":
        result = ad
    elif semantics == "CO":
        result = co
    elif semantics == "GR":
        s = 0
        while defended(s) != s:
            s = defended(s)
        result = [s]
    elif semantics == "PR":
        result = maximal(ad)
    elif semantics == "ST":
        result = [s for s in cf if s | plus(s) == everything]
    elif semantics == "SST":
        result = maximal(co, key=lambda s: s | plus(s))
    elif semantics == "STG":
        result = maximal(cf, key=lambda s: s | plus(s))
    else:  # ID: the ⊆-greatest admissible set contained in every preferred extension
        common = everything
        for p in maximal(ad):
            common &= p
        result = maximal([s for s in ad if s & ~common == 0])
    names = fw.names
    sets = [frozenset(names[i] for i in range(n) if s >> i & 1) for s in result]
    return sorted(sets, key=lambda e: tuple(sorted(e)))
