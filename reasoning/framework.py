"""Immutable argumentation framework values: Dung AFs and bipolar BAFs.

Thesis §2.2.1: an argumentation framework is a pair ``AF = <AR, R_att>`` with
``R_att ⊆ AR × AR``.  Thesis §2.2.2: a bipolar framework is a triple
``BAF = <AR, R_att, R_sup>``; support relations may carry weights (the
"supporting weights" of Fig. 2.2, Eq. 2.8/2.9).

Internally a framework is stored as integer index arrays (``src``/``dst``,
``int64``) over an ordered tuple of argument names, so that million-argument
frameworks cost a few bytes per edge and the native engine can build CSR
adjacency without touching Python objects.  ``attacks``/``supports`` as sets
of name pairs are computed lazily for small-framework convenience.

Duplicate edges are collapsed (a relation is a set); self-attacks are kept.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from functools import cached_property
from pathlib import Path

import numpy as np

Edge = tuple[str, str]


class FrameworkError(ValueError):
    """A framework value is inconsistent (unknown argument, duplicate name …)."""


def _dedup_edges(src: np.ndarray, dst: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Sort edges by (src, dst) and drop duplicates; returns int64 arrays."""
    src = np.asarray(src, dtype=np.int64)
    dst = np.asarray(dst, dtype=np.int64)
    if src.shape != dst.shape or src.ndim != 1:
        raise FrameworkError("src and dst must be 1-d arrays of equal length")
    if src.size == 0:
        return np.empty(0, np.int64), np.empty(0, np.int64)
    if src.min() < 0 or dst.min() < 0 or src.max() >= n or dst.max() >= n:
        raise FrameworkError("edge index out of range")
    key = np.sort(src * max(n, 1) + dst)  # sort + neighbour test: faster than np.unique
    key = key[np.r_[True, key[1:] != key[:-1]]]
    return key // max(n, 1), key % max(n, 1)


class AF:
    """A Dung argumentation framework ``<AR, R_att>`` (thesis §2.2.1).

    ``AF(arguments, attacks)`` takes argument names and ``(attacker, target)``
    name pairs.  Arguments named only in an attack are an error, not silently
    added: a framework is what its author declared.
    """

    def __init__(self, arguments: Iterable[str], attacks: Iterable[Edge] = ()) -> None:
        names = _argument_names(arguments)
        index = _index_of(names)
        src, dst = _edges_to_indices(attacks, index, "attack")
        self._init(names, src, dst)

    def _init(self, names: tuple[str, ...], src: np.ndarray, dst: np.ndarray) -> None:
        self.names = names
        self.src, self.dst = _dedup_edges(src, dst, len(names))

    @classmethod
    def from_indices(cls, names: Iterable[str], src: np.ndarray, dst: np.ndarray) -> AF:
        """Build from names and integer attack arrays (fast path for parsers and the KB)."""
        af = cls.__new__(cls)
        names = tuple(names)
        _index_of(names)
        AF._init(af, names, src, dst)
        return af

    # -- basic views -------------------------------------------------------------
    @property
    def arguments(self) -> tuple[str, ...]:
        return self.names

    @cached_property
    def index(self) -> dict[str, int]:
        """Name → position in :attr:`names`."""
        return {a: i for i, a in enumerate(self.names)}

    @cached_property
    def attacks(self) -> frozenset[Edge]:
        n = self.names
        return frozenset(
            (n[s], n[d]) for s, d in zip(self.src.tolist(), self.dst.tolist(), strict=True)
        )

    def __len__(self) -> int:
        return len(self.names)

    def __contains__(self, argument: object) -> bool:
        return argument in self.index

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return set(self.names) == set(other.names) and self._relations() == other._relations()

    def __hash__(self) -> int:
        return hash((frozenset(self.names), self._relations()))

    def _relations(self) -> tuple:
        return (self.attacks,)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({len(self.names)} arguments, {self.src.size} attacks)"

    def attackers(self, argument: str) -> list[str]:
        """Arguments that attack ``argument`` (``{b | b R_att a}``)."""
        i = self.index[argument]
        return [self.names[s] for s in self.src[self.dst == i].tolist()]

    def attacked_by(self, argument: str) -> list[str]:
        """Arguments that ``argument`` attacks."""
        i = self.index[argument]
        return [self.names[d] for d in self.dst[self.src == i].tolist()]

    def to_networkx(self):
        """A ``networkx.DiGraph`` view; edges carry ``kind='attack'`` (and ``'support'``)."""
        import networkx as nx

        g = nx.DiGraph()
        g.add_nodes_from(self.names)
        g.add_edges_from(self.attacks, kind="attack")
        return g

    @classmethod
    def read(cls, path: str | Path, fmt: str | None = None) -> AF:
        """Read a framework file (format from ``fmt`` or the file extension)."""
        from kb.formats import read_framework  # formats live with the KB (DESIGN.md)

        return read_framework(path, fmt)


class BAF(AF):
    """A bipolar argumentation framework ``<AR, R_att, R_sup>`` (thesis §2.2.2).

    ``support_weights`` maps a support edge to its weight (Fig. 2.2; default 1.0)
    and ``argument_weights`` maps an argument to its weight (default 1.0).
    """

    def __init__(
        self,
        arguments: Iterable[str],
        attacks: Iterable[Edge] = (),
        supports: Iterable[Edge] = (),
        support_weights: Mapping[Edge, float] | None = None,
        argument_weights: Mapping[str, float] | None = None,
    ) -> None:
        super().__init__(arguments, attacks)
        ssrc, sdst = _edges_to_indices(supports, self.index, "support")
        self._init_supports(ssrc, sdst, support_weights, argument_weights)

    def _init_supports(self, ssrc, sdst, support_weights, argument_weights) -> None:
        self.sup_src, self.sup_dst = _dedup_edges(ssrc, sdst, len(self.names))
        sw = dict(support_weights or {})
        for a, b in sw:
            if a not in self.index or b not in self.index:
                raise FrameworkError(f"support weight for unknown edge ({a!r}, {b!r})")
        self.support_weights: dict[Edge, float] = {e: float(w) for e, w in sw.items()}
        aw = dict(argument_weights or {})
        for a in aw:
            if a not in self.index:
                raise FrameworkError(f"weight for unknown argument {a!r}")
        self.argument_weights: dict[str, float] = {a: float(w) for a, w in aw.items()}

    @classmethod
    def from_indices(  # type: ignore[override]
        cls,
        names: Iterable[str],
        src: np.ndarray,
        dst: np.ndarray,
        sup_src: np.ndarray | None = None,
        sup_dst: np.ndarray | None = None,
        support_weights: Mapping[Edge, float] | None = None,
        argument_weights: Mapping[str, float] | None = None,
    ) -> BAF:
        baf = cls.__new__(cls)
        names = tuple(names)
        _index_of(names)
        AF._init(baf, names, src, dst)
        empty = np.empty(0, np.int64)
        baf._init_supports(
            empty if sup_src is None else sup_src,
            empty if sup_dst is None else sup_dst,
            support_weights,
            argument_weights,
        )
        return baf

    @cached_property
    def supports(self) -> frozenset[Edge]:
        n = self.names
        return frozenset(
            (n[s], n[d]) for s, d in zip(self.sup_src.tolist(), self.sup_dst.tolist(), strict=True)
        )

    def support_weight(self, edge: Edge) -> float:
        """Weight of a support edge (1.0 when none was given)."""
        return self.support_weights.get(edge, 1.0)

    def argument_weight(self, argument: str) -> float:
        return self.argument_weights.get(argument, 1.0)

    def _relations(self) -> tuple:
        return (self.attacks, self.supports)

    def __repr__(self) -> str:
        return (
            f"BAF({len(self.names)} arguments, {self.src.size} attacks, "
            f"{self.sup_src.size} supports)"
        )

    def as_af(self) -> AF:
        """The attack-only AF underneath (supports dropped)."""
        return AF.from_indices(self.names, self.src, self.dst)

    def to_networkx(self):
        g = super().to_networkx()
        for a, b in self.supports:
            if g.has_edge(a, b):  # both attack and support: keep both kinds
                g.edges[a, b]["kind"] = "attack+support"
            else:
                g.add_edge(a, b, kind="support", weight=self.support_weight((a, b)))
        return g


def check_framework(fw: object) -> None:
    """Refuse (:class:`FrameworkError`) a value that is not an :class:`AF` or :class:`BAF`."""
    if not isinstance(fw, AF):
        raise FrameworkError(f"an AF or BAF is expected, not {type(fw).__name__}")


def _argument_names(arguments: object) -> tuple[str, ...]:
    """The argument names of a constructor call, refused (:class:`FrameworkError`)
    unless ``arguments`` is an iterable of strings (a str is one of one-letter names,
    the shorthand ``AF("abc", …)``)."""
    if not isinstance(arguments, Iterable):
        raise FrameworkError(
            f"arguments must be an iterable of names, not {type(arguments).__name__}"
        )
    names = tuple(arguments)
    for a in names:
        if not isinstance(a, str):
            raise FrameworkError(f"argument names must be strings, not {type(a).__name__}")
    return names


def _pair(edge: object, kind: str) -> tuple[object, object]:
    """``edge`` as an ``(a, b)`` pair, refused (:class:`FrameworkError`) otherwise."""
    if isinstance(edge, str) or not isinstance(edge, Iterable):
        raise FrameworkError(f"{kind}s must be pairs of names, not {edge!r}")
    pair = tuple(edge)
    if len(pair) != 2:
        raise FrameworkError(f"{kind}s must be pairs of names, not {edge!r}")
    return pair[0], pair[1]


def _index_of(names: tuple[str, ...]) -> dict[str, int]:
    index = {a: i for i, a in enumerate(names)}
    if len(index) != len(names):
        seen: set[str] = set()
        dup = next(a for a in names if a in seen or seen.add(a))  # type: ignore[func-returns-value]
        raise FrameworkError(f"duplicate argument {dup!r}")
    return index


def _edges_to_indices(
    edges: Iterable[Edge], index: Mapping[str, int], kind: str
) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(edges, str) or not isinstance(edges, Iterable):
        raise FrameworkError(f"{kind}s must be an iterable of pairs, not {type(edges).__name__}")
    src: list[int] = []
    dst: list[int] = []
    for edge in edges:
        a, b = _pair(edge, kind)
        try:
            src.append(index[str(a)])
            dst.append(index[str(b)])
        except KeyError as exc:
            raise FrameworkError(f"{kind} ({a!r}, {b!r}) names unknown argument {exc}") from None
    return np.asarray(src, dtype=np.int64), np.asarray(dst, dtype=np.int64)
