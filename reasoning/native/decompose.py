"""SCC-recursive enumeration of complete, preferred and stable extensions.

Two reductions let the labelling search of :mod:`.labelling` run on small
pieces of a framework instead of the whole of it:

1. **Grounded reduction.**  Every complete labelling agrees with the grounded
   labelling wherever the latter is ``IN`` or ``OUT`` (Modgil & Caminada 2009,
   §6), and an argument it leaves ``UNDEC`` has only ``OUT`` attackers outside
   the set ``U`` of such arguments.  So the complete (preferred, stable)
   labellings of ``AF`` are the grounded labelling joined with the complete
   (preferred, stable) labellings of ``AF↓U``, computed in linear time by
   :mod:`.propagation`.
2. **SCC-recursiveness** (Baroni, Giacomin & Guida, "SCC-recursiveness: a
   general schema for argumentation semantics", AIJ 168, 2005; directionality,
   Baroni & Giacomin, AIJ 171, 2007).  Process the strongly connected
   components of ``AF↓U`` in a topological order of their condensation.  A
   labelling is complete (stable) iff its restriction to each component ``S``
   is a complete (stable) labelling of ``S`` *conditioned* on the labels of the
   attackers of ``S`` outside ``S``, and preferred iff moreover each restriction
   is ``IN``-maximal among those.  The conditioned framework is an ordinary AF
   (Liao, Jin & Koons, "Dynamics of argumentation systems: a division-based
   method", AIJ 175, 2011): drop the members attacked by an outside ``IN`` (they
   are ``OUT``, and an ``OUT`` attacker constrains nobody) and give each member
   attacked by an outside ``UNDEC`` a self-attack (it may be ``OUT`` or
   ``UNDEC`` but never ``IN``, exactly like a self-attacker).

Weakly connected components do not interact, so their extensions combine by
a Cartesian product; inside one, the strongly connected components are taken
in topological order by backtracking over their conditioned labellings.  Each
list of conditioned labellings is computed once per combination of outside
labels and drawn lazily, so ``k`` disjoint 2-cycles cost ``O(2^k)`` for their
``2^k`` preferred extensions, and the first extension costs one search per
component.

Constraints (``include``/``exclude``, for DC and DS) are local to the
arguments they name and everything upstream of them: in each weak component
the upstream closure of its constrained arguments is solved as one piece, with
the constraints, before its other components (being closed under attackers it
may come first), so that constraint propagation is not traded for
backtracking across components.  SST and STG are not SCC-recursive and keep
the plain search.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from itertools import chain
from typing import Generic, TypeVar

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components

from reasoning.framework import AF
from reasoning.native import propagation
from reasoning.native.labelling import IN, OUT, UNDEC, Graph, Search, bits

DECOMPOSABLE = frozenset({"CO", "ST", "PR"})
"""Search modes whose extensions :func:`extensions` computes piecewise."""

T = TypeVar("T")

Choice = tuple[tuple[int, ...], bytes]
"""One conditioned labelling of a :class:`_Piece`: its ``IN`` members (residual
indices) and the label of each member, aligned with :attr:`_Piece.members`."""


class _Lazy(Generic[T]):
    """The items of an iterator, each drawn on first request and kept."""

    __slots__ = ("_source", "items")

    def __init__(self, source: Iterator[T]) -> None:
        self._source = source
        self.items: list[T] = []

    def has(self, k: int) -> bool:
        """Whether item ``k`` exists, drawing the items up to it."""
        items = self.items
        while len(items) <= k:
            item = next(self._source, None)
            if item is None:
                return False
            items.append(item)
        return True


def _sequences(length: int, candidates: Callable[[list[T]], _Lazy[T]]) -> Iterator[tuple[T, ...]]:
    """Depth-first, every sequence ``(c_0, …, c_{length-1})`` with each ``c_i`` an item
    of ``candidates(prefix)``, ``prefix = [c_0, …, c_{i-1}]``; ``candidates`` is
    called each time position ``i`` is entered after a new choice at ``i - 1``."""
    if length == 0:
        yield ()
        return
    prefix: list[T] = []
    lists = [candidates(prefix)]
    position = [0]
    while lists:
        if not lists[-1].has(position[-1]):  # exhausted: back up one position
            lists.pop()
            position.pop()
            if prefix:
                prefix.pop()
                position[-1] += 1
            continue
        prefix.append(lists[-1].items[position[-1]])
        if len(prefix) == length:
            yield tuple(prefix)
            prefix.pop()
            position[-1] += 1
        else:
            lists.append(candidates(prefix))
            position.append(0)


@dataclass
class _Piece:
    """Arguments solved by one labelling search: a strongly connected component of
    the residual framework, or the upstream closure of the constrained arguments
    of a weak component.  Members are residual indices; ``edges``, ``include``
    and ``exclude`` use positions in :attr:`members`."""

    members: list[int]
    edges: list[tuple[int, int]]
    outside: list[tuple[int, int]]
    """Attacks ``(attacker outside the piece, position of the target)``."""
    include: list[int]
    exclude: list[int]
    cache: dict[bytes, _Lazy[Choice]] = field(default_factory=dict)
    """Conditioned labellings by the labels of :attr:`parents`."""
    parents: list[int] = field(init=False)
    """The distinct attackers outside the piece."""

    def __post_init__(self) -> None:
        self.parents = sorted({a for a, _ in self.outside})

    def conditioned(self, mode: str, label: bytearray) -> _Lazy[Choice]:
        """The ``mode`` labellings of this piece given the current ``label`` of its
        outside attackers (computed once per combination of those labels)."""
        key = bytes(label[p] for p in self.parents)
        found = self.cache.get(key)
        if found is None:
            dead = {v for a, v in self.outside if label[a] == IN}
            blocked = {v for a, v in self.outside if label[a] == UNDEC} - dead
            found = self.cache[key] = _Lazy(self._labellings(mode, dead, blocked))
        return found

    def _labellings(self, mode: str, dead: set[int], blocked: set[int]) -> Iterator[Choice]:
        """Search the conditioned framework: ``dead`` members dropped, ``blocked``
        members self-attacking (module docstring)."""
        if dead.intersection(self.include):
            return
        keep = [v for v in range(len(self.members)) if v not in dead]
        local = {v: i for i, v in enumerate(keep)}
        edges = [(local[a], local[b]) for a, b in self.edges if a in local and b in local]
        edges += [(local[b], local[b]) for b in blocked]
        src, dst = np.array(edges, np.int64).reshape(-1, 2).T
        run = Search(Graph.from_edges(len(keep), src, dst), mode).run(
            [local[v] for v in self.include], [local[v] for v in self.exclude if v in local]
        )
        for mask in run:
            labels = bytearray([UNDEC]) * len(self.members)
            for v in dead:
                labels[v] = OUT
            inside = [keep[i] for i in bits(mask)]
            for v in inside:
                labels[v] = IN
            for a, b in self.edges:
                if labels[a] == IN:
                    labels[b] = OUT
            yield tuple(self.members[v] for v in inside), bytes(labels)


def upstream(n: int, src: np.ndarray, dst: np.ndarray, seeds: Sequence[int]) -> np.ndarray:
    """Boolean mask of ``seeds`` and every argument with an attack path to one of them
    (the least superset of ``seeds`` closed under attackers), by one breadth-first
    search over the reversed attacks from a virtual root ``n`` pointing at the seeds."""
    seeds = np.asarray(seeds, np.int64)
    if seeds.size == 0:
        return np.zeros(n, bool)
    rows = np.concatenate([dst, np.full(seeds.size, n)])
    cols = np.concatenate([src, seeds])
    graph = csr_matrix((np.ones(rows.size, np.int8), (rows, cols)), shape=(n + 1, n + 1))
    reached = np.zeros(n + 1, bool)
    reached[breadth_first_order(graph, n, directed=True, return_predecessors=False)] = True
    return reached[:n]


def restrict(fw: AF, keep: np.ndarray) -> AF:
    """``AF↓S`` for ``S`` given as a boolean mask over ``fw.names``."""
    position = np.cumsum(keep) - 1
    inside = keep[fw.src] & keep[fw.dst]
    names = [fw.names[i] for i in np.flatnonzero(keep).tolist()]
    return AF.from_indices(names, position[fw.src[inside]], position[fw.dst[inside]])


def _topological_rank(count: int, tail: np.ndarray, head: np.ndarray) -> np.ndarray:
    """Each node's position in a topological order of the DAG on ``0 … count-1`` with
    edges ``tail[k] → head[k]`` (Kahn 1962)."""
    pairs = np.unique(np.stack([tail, head], axis=1), axis=0)
    indptr = np.zeros(count + 1, np.int64)
    np.cumsum(np.bincount(pairs[:, 0], minlength=count), out=indptr[1:])
    starts, children = indptr.tolist(), pairs[:, 1].tolist()
    waiting = np.bincount(pairs[:, 1], minlength=count).tolist()
    order = [v for v in range(count) if not waiting[v]]
    for v in order:  # grows while it is read
        for w in children[starts[v] : starts[v + 1]]:
            waiting[w] -= 1
            if not waiting[w]:
                order.append(w)
    rank = np.empty(count, np.int64)
    rank[order] = np.arange(count)
    return rank


def _pieces(
    r: int, src: np.ndarray, dst: np.ndarray, include: np.ndarray, exclude: np.ndarray
) -> list[list[_Piece]]:
    """The pieces of the residual framework (``r`` arguments, attacks ``src → dst``),
    grouped by weak component, each group in a topological order."""
    if r == 0:
        return []
    graph = csr_matrix((np.ones(src.size, np.int8), (src, dst)), shape=(r, r))
    _, weak = connected_components(graph, directed=True, connection="weak")
    sccs, scc = connected_components(graph, directed=True, connection="strong")
    cross = scc[src] != scc[dst]
    rank = _topological_rank(sccs, scc[src[cross]], scc[dst[cross]])
    closed = upstream(r, src, dst, np.concatenate([include, exclude]))
    # a weak component's closure first (slot 0), then its other components by rank
    key = weak * (sccs + 1) + np.where(closed, 0, rank[scc] + 1)
    keys, piece = np.unique(key, return_inverse=True)
    order = np.argsort(piece, kind="stable")
    sizes = np.bincount(piece, minlength=keys.size)
    position = np.empty(r, np.int64)
    position[order] = np.arange(r) - np.repeat(np.cumsum(sizes) - sizes, sizes)

    def grouped(values: np.ndarray, by: np.ndarray) -> list[list]:
        """``values`` split into one list per piece ``by`` names."""
        ordered = np.argsort(by, kind="stable")
        bounds = np.cumsum(np.bincount(by, minlength=keys.size))[:-1]
        return [part.tolist() for part in np.split(values[ordered], bounds)]

    inner = piece[src] == piece[dst]
    head = position[dst]
    members = grouped(np.arange(r), piece)
    edges = grouped(np.stack([position[src], head], 1)[inner], piece[dst[inner]])
    outside = grouped(np.stack([src, head], 1)[~inner], piece[dst[~inner]])
    include_at = grouped(position[include], piece[include])
    exclude_at = grouped(position[exclude], piece[exclude])
    groups: dict[int, list[_Piece]] = {}
    for k, weak_id in enumerate((keys // (sccs + 1)).tolist()):
        groups.setdefault(weak_id, []).append(
            _Piece(
                members[k],
                [tuple(e) for e in edges[k]],
                [tuple(e) for e in outside[k]],
                include_at[k],
                exclude_at[k],
            )
        )
    return list(groups.values())


def extensions(
    fw: AF, mode: str, include: Iterable[int] = (), exclude: Iterable[int] = ()
) -> Iterator[frozenset[str]]:
    """Enumerate the ``mode``-extensions ``E`` of ``fw`` (``mode`` in
    :data:`DECOMPOSABLE`) with ``include ⊆ E`` and ``E ∩ exclude = ∅`` (indices into
    ``fw.names``; for ``PR`` see :meth:`reasoning.engine.Engine.search`), piecewise
    as the module docstring describes."""
    n = len(fw.names)
    grounded = propagation.grounded_labels(n, fw.src, fw.dst)
    include = np.fromiter(include, np.int64)
    exclude = np.fromiter(exclude, np.int64)
    if (grounded[include] == propagation.OUT).any() or (grounded[exclude] == propagation.IN).any():
        return
    residual = np.flatnonzero(grounded == propagation.UNDEC)
    at = np.full(n, -1, np.int64)
    at[residual] = np.arange(residual.size)
    kept = (at[fw.src] >= 0) & (at[fw.dst] >= 0)
    groups = _pieces(
        residual.size,
        at[fw.src[kept]],
        at[fw.dst[kept]],
        at[include][at[include] >= 0],
        at[exclude][at[exclude] >= 0],
    )
    label = bytearray(residual.size)

    def solve(pieces: list[_Piece]) -> Iterator[tuple[int, ...]]:
        """The ``IN`` members of the extensions of one weak component."""

        def candidates(prefix: list[Choice]) -> _Lazy[Choice]:
            if prefix:  # fix the labels of the piece just chosen
                for v, value in zip(pieces[len(prefix) - 1].members, prefix[-1][1], strict=True):
                    label[v] = value
            return pieces[len(prefix)].conditioned(mode, label)

        for choices in _sequences(len(pieces), candidates):
            yield tuple(chain.from_iterable(inside for inside, _ in choices))

    factors = [_Lazy(solve(pieces)) for pieces in groups]
    if not all(f.has(0) for f in factors):  # some component has none: so has fw
        return
    names = fw.names
    base = [names[i] for i in np.flatnonzero(grounded == propagation.IN).tolist()]
    residual_names = [names[i] for i in residual.tolist()]
    for parts in _sequences(len(factors), lambda prefix: factors[len(prefix)]):
        yield frozenset(chain(base, (residual_names[v] for part in parts for v in part)))
