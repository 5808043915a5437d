"""Bipolar argumentation semantics (thesis §2.2.2; Cayrol & Lagasquie-Schiex 2005, 2013).

A bipolar framework ``BAF = <AR, R_att, R_sup>`` adds a support relation to a
Dung framework.  Write ``sup+`` for the transitive and ``sup*`` for the
reflexive-transitive closure of ``R_sup``.

Complex attacks (Cayrol & Lagasquie-Schiex 2005, Def. 3; 2013, §3.3)
--------------------------------------------------------------------
* *supported attack* of ``b`` by ``a``: ``a sup+ c`` and ``c R_att b``;
* *secondary* (2005: *indirect*) attack of ``b`` by ``a``: ``a R_att c`` and ``c sup+ b``;
* *mediated attack* of ``b`` by ``a`` (deductive support, 2013 §4.1):
  ``a R_att c`` and ``b sup+ c``;
* *extended attack* (necessary support, 2013 §4.2) is the mediated attack of
  the reversed support relation (a necessary support ``a N b`` is the
  deductive support ``b D a``).

:func:`attack_closure` closes ``R_att`` under the chosen attack kinds to a
fixpoint.  Each rule adds support chains at one end of an attack, so the
fixpoint has a closed form that the native engine computes with sparse
matrix products (``∘`` is relational composition)::

    general    (supported + secondary)  R* = sup* ∘ R_att ∘ sup*
    deductive  (supported + mediated)   R* = sup* ∘ R_att ∘ (sup*)⁻¹
    necessary  (secondary + extended)   R* = (sup*)⁻¹ ∘ R_att ∘ sup*

The fixpoint also contains mixed chains such as ``a sup+ c R_att d sup+ b``,
which the 2005 set-defeat (a supported *or* an indirect defeat, not both)
leaves out; the 2013 paper closes the relation, and so do we.

Semantics codes (``R*`` is the *general* closure above)
-------------------------------------------------------
``DAD`` d-admissible (2005, Def. 6): ``S`` is conflict-free w.r.t. ``R*`` and
    defends each of its elements against ``R*``: for every ``b R* a`` with
    ``a ∈ S`` some ``c ∈ S`` has ``c R* b``.  (Dung admissibility of ``<AR, R*>``.)
``SAD`` s-admissible (2005, Defs. 5, 7): ``S`` is *safe* — no ``b`` is both
    set-attacked by ``S`` (``s R* b``) and in ``S`` or set-supported by ``S``
    (``s' sup+ b``) — and defends its elements against ``R*``.  Because ``R*``
    is closed under supported attacks, safety is conflict-freeness of ``S``
    w.r.t. the pairwise relation ``R* ∘ (sup*)⁻¹`` (``s`` attacks something
    that ``s'`` supports or is).
``CAD`` c-admissible, *exactly the thesis §2.2.2 definition*: ``S`` is
    conflict-free w.r.t. the direct attacks ``R_att``, closed for ``R_sup``
    (``b ∈ S`` and ``b R_sup c`` imply ``c ∈ S``), and defends all its elements
    in Dung's sense (§2.2.1 acceptability, direct attacks).  Cayrol &
    Lagasquie-Schiex 2005 (Def. 8) state c-admissibility with set-defeats
    instead; the thesis states it with direct attacks, and this code follows
    the thesis.
``DPR`` / ``SPR`` / ``CPR``: the ⊆-maximal DAD / SAD / CAD sets (d-, s-,
    c-preferred extensions, 2005 Def. 9; thesis "preferred extension").
``DST`` d-stable (2005, Def. 4 stable extension with set-defeats): ``S`` is
    conflict-free w.r.t. ``R*`` and ``S R*``-attacks every argument outside ``S``
    (Dung stability of ``<AR, R*>``).
``CST`` c-stable, the stable counterpart of ``CAD``: ``S`` is closed for
    ``R_sup``, conflict-free w.r.t. ``R_att`` and directly attacks every
    argument outside ``S`` (the support-closed stable extensions of
    ``<AR, R_att>``).  Every CST set is c-preferred.

Engines
-------
``native`` builds a CNF over one variable ``in(a)`` per argument (clauses:
conflicts ``¬a ∨ ¬b``, support closure ``¬a ∨ b``, defence ``¬a ∨ c₁ ∨ … ∨ cₖ``
for each attacker ``b`` of ``a`` with attackers ``cᵢ``, stability
``a ∨ c₁ ∨ … ∨ cₖ``) and enumerates its models with a DPLL search (unit
propagation, chronological backtracking).  Preferred extensions are found as
in PrefSAT: grow an admissible set until no strict superset is admissible,
block everything below it, repeat.  ``asp`` runs the ``baf_*.lp`` encodings
through :func:`reasoning.asp.driver.models`; ``both`` runs the two and raises
:class:`~reasoning.semantics.CrosscheckError` on any difference.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.sparse as sp

from reasoning.framework import AF, BAF

Reading = Literal["general", "deductive", "necessary"]

BIPOLAR_SEMANTICS: frozenset[str] = frozenset(
    {"DAD", "SAD", "CAD", "DPR", "SPR", "CPR", "DST", "CST"}
)

#: Each code's base admissibility notion ("D", "S", "C") and task kind.
_CODES: dict[str, tuple[str, str]] = {
    "DAD": ("D", "admissible"),
    "SAD": ("S", "admissible"),
    "CAD": ("C", "admissible"),
    "DPR": ("D", "preferred"),
    "SPR": ("S", "preferred"),
    "CPR": ("C", "preferred"),
    "DST": ("D", "stable"),
    "CST": ("C", "stable"),
}


# -- complex attacks ---------------------------------------------------------------


def _supports_of(fw: AF) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(fw, BAF):
        return fw.sup_src, fw.sup_dst
    empty = np.empty(0, np.int64)
    return empty, empty


def _relation(n: int, src: np.ndarray, dst: np.ndarray) -> sp.csr_array:
    return sp.csr_array((np.ones(src.size, np.int64), (src, dst)), shape=(n, n))


def _booleanise(m: sp.csr_array) -> sp.csr_array:
    m = sp.csr_array(m)
    m.eliminate_zeros()
    m.data[:] = 1
    return m


def support_closure(fw: AF) -> sp.csr_array:
    """The reflexive-transitive closure ``sup*`` of ``R_sup`` as a 0/1 CSR matrix.

    Computed by repeated squaring of ``I + R_sup`` until the number of stored
    entries stops growing (at most ``⌈log₂ n⌉ + 1`` sparse products).
    """
    n = len(fw.names)
    closure = _booleanise(
        sp.eye_array(n, dtype=np.int64, format="csr") + _relation(n, *_supports_of(fw))
    )
    while True:
        squared = _booleanise(closure @ closure)
        if squared.nnz == closure.nnz:
            return closure
        closure = squared


def attack_closure(fw: AF, reading: Reading = "general") -> AF:
    """``R_att`` closed to a fixpoint under the complex attacks of ``reading``.

    ``general``: supported and secondary attacks (Cayrol & Lagasquie-Schiex
    2005, Def. 3), ``sup* ∘ R_att ∘ sup*``; ``deductive``: supported and mediated
    attacks (2013 §4.1), ``sup* ∘ R_att ∘ (sup*)⁻¹``; ``necessary``: secondary and
    extended attacks (2013 §4.2), ``(sup*)⁻¹ ∘ R_att ∘ sup*``.  Returns the Dung
    framework ``<AR, R*>`` over the same argument names.
    """
    n = len(fw.names)
    star = support_closure(fw)
    att = _relation(n, fw.src, fw.dst)
    if reading == "general":
        closed = star @ att @ star
    elif reading == "deductive":
        closed = star @ att @ star.T
    elif reading == "necessary":
        closed = star.T @ att @ star
    else:
        raise ValueError(f"unknown support reading {reading!r}")
    coo = _booleanise(closed).tocoo()
    return AF.from_indices(fw.names, coo.row.astype(np.int64), coo.col.astype(np.int64))


# -- the CNF view of a semantics -----------------------------------------------------


@dataclass(frozen=True)
class _Problem:
    """A semantics as relations over argument indices (see the module docstring).

    ``conflict``: pairs that may not both be in ``S``; ``defeat``: the attack
    relation ``S`` must defend against (and, for stable sets, use to attack
    every outsider); ``implies``: ``a ∈ S ⇒ b ∈ S``.
    """

    n: int
    conflict: tuple[np.ndarray, np.ndarray]
    defeat: tuple[np.ndarray, np.ndarray]
    implies: tuple[np.ndarray, np.ndarray]


def _problem(fw: AF, base: str) -> _Problem:
    n = len(fw.names)
    empty = (np.empty(0, np.int64), np.empty(0, np.int64))
    if base == "C":
        direct = (fw.src, fw.dst)
        return _Problem(n, direct, direct, _supports_of(fw))
    closed = attack_closure(fw)
    defeat = (closed.src, closed.dst)
    if base == "D":
        return _Problem(n, defeat, defeat, empty)
    # "S": s R* y and s' sup* y  — s attacks what s' is or supports.
    unsafe = _booleanise(_relation(n, *defeat) @ support_closure(fw).T).tocoo()
    return _Problem(n, (unsafe.row.astype(np.int64), unsafe.col.astype(np.int64)), defeat, empty)


def _pairs(relation: tuple[np.ndarray, np.ndarray]) -> Iterator[tuple[int, int]]:
    return zip(relation[0].tolist(), relation[1].tolist(), strict=True)


def _clauses(problem: _Problem, stable: bool) -> list[list[int]]:
    """CNF clauses over literals ``±(i+1)`` meaning ``(not) in(i)``."""
    n = problem.n
    attackers: list[list[int]] = [[] for _ in range(n)]
    for b, a in _pairs(problem.defeat):
        attackers[a].append(b)
    clauses = [[-(a + 1), -(b + 1)] for a, b in _pairs(problem.conflict)]
    clauses += [[-(a + 1), b + 1] for a, b in _pairs(problem.implies)]
    for a in range(n):
        for b in attackers[a]:
            clauses.append([-(a + 1)] + [c + 1 for c in attackers[b]])
        if stable:
            clauses.append([a + 1] + [c + 1 for c in attackers[a]])
    return clauses


class _Dpll:
    """Model enumeration for a CNF by DPLL with unit propagation.

    Decisions try ``in`` before ``out`` so that large sets come first; each
    total assignment satisfying every clause is one model, found once.
    """

    def __init__(self, n: int, clauses: Iterable[Sequence[int]]) -> None:
        self.n = n
        self.clauses: list[list[int]] = []
        self.occurs: dict[int, list[int]] = {}
        self.units: list[int] = []
        self.unsat = False
        for clause in clauses:
            self.add(clause)

    def add(self, clause: Sequence[int]) -> None:
        lits = sorted(set(clause))
        if any(-lit in lits for lit in lits):
            return  # tautology
        if not lits:
            self.unsat = True
        elif len(lits) == 1:
            self.units.append(lits[0])
        else:
            index = len(self.clauses)
            self.clauses.append(lits)
            for lit in lits:
                self.occurs.setdefault(lit, []).append(index)

    def models(self, assumptions: Iterable[int] = ()) -> Iterator[frozenset[int]]:
        """Yield the set of true variables (0-based) of each model."""
        if self.unsat:
            return
        value = [0] * self.n
        trail: list[int] = []

        def propagate(lits: Iterable[int]) -> bool:
            queue = list(lits)
            while queue:
                lit = queue.pop()
                var, sign = abs(lit) - 1, 1 if lit > 0 else -1
                if value[var] == -sign:
                    return False
                if value[var] == sign:
                    continue
                value[var] = sign
                trail.append(var)
                for index in self.occurs.get(-lit, ()):
                    free = 0
                    unit = 0
                    for other in self.clauses[index]:
                        v = value[abs(other) - 1]
                        if v == 0:
                            free += 1
                            unit = other
                        elif (v > 0) == (other > 0):
                            break  # clause satisfied
                    else:
                        if free == 0:
                            return False
                        if free == 1:
                            queue.append(unit)
            return True

        def undo(length: int) -> None:
            while len(trail) > length:
                value[trail.pop()] = 0

        ok = propagate([*self.units, *assumptions])
        stack: list[tuple[int, int, bool]] = []  # (variable, trail length, tried out)
        while True:
            if ok:
                var = next((v for v in range(self.n) if value[v] == 0), None)
                if var is None:
                    yield frozenset(v for v in range(self.n) if value[v] > 0)
                    ok = False
                else:
                    stack.append((var, len(trail), False))
                    ok = propagate([var + 1])
                    continue
            while stack:
                var, length, tried_out = stack.pop()
                undo(length)
                if not tried_out:
                    stack.append((var, length, True))
                    ok = propagate([-(var + 1)])
                    break
            else:
                return


def _maximal_models(problem: _Problem) -> Iterator[frozenset[int]]:
    """⊆-maximal models of the admissibility CNF (PrefSAT-style, Cerutti et al. 2014)."""
    base = _clauses(problem, stable=False)
    blocking: list[list[int]] = []  # "not a subset of a maximal set found"
    universe = range(problem.n)
    while True:
        found = next(_Dpll(problem.n, base + blocking).models(), None)
        if found is None:
            return
        while True:
            grow = [[v + 1 for v in universe if v not in found]]
            solver = _Dpll(problem.n, base + blocking + grow)
            bigger = next(solver.models(v + 1 for v in found), None)
            if bigger is None:
                break
            found = bigger
        yield found
        blocking.append([v + 1 for v in universe if v not in found])


def _native(fw: AF, code: str) -> list[frozenset[str]]:
    base, kind = _CODES[code]
    problem = _problem(fw, base)
    if kind == "preferred":
        found: Iterable[frozenset[int]] = _maximal_models(problem)
    else:
        found = _Dpll(problem.n, _clauses(problem, stable=kind == "stable")).models()
    names = fw.names
    return [frozenset(names[i] for i in model) for model in found]


# -- ASP engine ------------------------------------------------------------------------

#: Encoding files (in ``reasoning/asp/``) per base notion and task kind.
_ASP_BASE = {"D": "baf_dad.lp", "S": "baf_sad.lp", "C": "baf_cad.lp"}
_ASP_KIND = {
    "admissible": ["baf_admissible.lp"],
    "preferred": ["baf_admissible.lp", "baf_preferred.lp"],
    "stable": ["baf_admissible.lp", "baf_stable.lp"],
}
_ASP_OPTIONS = {"preferred": ("--heuristic=Domain", "--enum-mode=domRec")}


def _asp(fw: AF, code: str) -> list[frozenset[str]]:
    from reasoning.asp.driver import models

    base, kind = _CODES[code]
    encodings = ["baf_closure.lp", _ASP_BASE[base], *_ASP_KIND[kind]]
    return list(models(fw, encodings, options=_ASP_OPTIONS.get(kind, ())))


# -- public entry point ------------------------------------------------------------------


def _sorted(extensions: Iterable[frozenset[str]]) -> list[frozenset[str]]:
    return sorted(set(extensions), key=lambda e: tuple(sorted(e)))


def bipolar_extensions(baf: AF, semantics: str, engine: str = "native") -> list[frozenset[str]]:
    """All extensions of ``baf`` under the bipolar ``semantics`` (see module docstring).

    ``engine`` is ``native``, ``asp`` or ``both`` (raises ``CrosscheckError``
    when the two disagree).  A plain :class:`AF` is read as a BAF without
    supports.  The result is sorted by ``tuple(sorted(extension))``.
    """
    from reasoning.semantics import CrosscheckError, UnknownSemanticsError

    if semantics not in BIPOLAR_SEMANTICS:
        raise UnknownSemanticsError(
            f"unknown bipolar semantics {semantics!r}; expected one of "
            f"{', '.join(sorted(BIPOLAR_SEMANTICS))}"
        )
    if engine == "native":
        return _sorted(_native(baf, semantics))
    if engine == "asp":
        return _sorted(_asp(baf, semantics))
    if engine == "both":
        native, asp = _sorted(_native(baf, semantics)), _sorted(_asp(baf, semantics))
        if native != asp:
            raise CrosscheckError(
                f"{semantics}: native and asp disagree on {baf!r}: "
                f"native={[sorted(e) for e in native]} asp={[sorted(e) for e in asp]}"
            )
        return native
    raise ValueError(f"unknown engine {engine!r}; expected native, asp or both")
