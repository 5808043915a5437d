"""Min-sum loopy BP with distance transforms (DT-BP) and dynamic label pruning (SDT-BP).

Thesis chapter 5: energy eq. (5.1) ``E(f) = Σ_p D_p(f_p) + Σ_(p,q) V(f_p, f_q)``,
messages eq. (5.2) computed in O(K) by the distance transform (Algorithm 5.1 / 5.4),
beliefs eq. (5.5), labels eq. (5.6), dynamic label pruning (§5.3.1–5.3.2, Algorithm
5.2, Fig. 5.1) and the early stopping criterion (Algorithm 5.3).

Readings chosen where the thesis is loose (documented here once):

* An *iteration* is one pass of the checkerboard schedule — black nodes send, then
  white nodes send with the fresh messages — followed by beliefs, label decision and
  (SDT-BP) pruning for all nodes ("SDT-BP employs the pruning procedure after the
  message computation process for all nodes").
* The decisions are made where a node's belief is at hand, which changes no step of
  the iteration above (``tests/perception/test_sdtbp.py`` runs it against a plain
  reference): a white node right after it sends (its neighbours have all sent), a
  black node just before its next send (its belief is still the one at the end of
  the iteration), unless that iteration may be the last, and any other node after
  the sweep (:meth:`Graph.decision_points`).  A node down to one live label ``a``
  sends ``V(a, ·)`` whatever it hears, so it sends once and then rests.
* Each colour of the checkerboard is an independent set: its nodes read only the
  other colour's messages and write only their own, so a sweep over it runs on
  several threads (:func:`perception.sdtbp.kernels.sweep_independent`, from
  ``PARALLEL_FROM`` nodes per thread on) and gives bit for bit the serial result.
  Other orders (the k-NN graphs) are swept serially, in order.
* Pruned labels stay pruned; a node's live labels are kept as one interval (see
  :func:`perception.sdtbp.kernels.decide_node`).  Instead of the thesis' "large
  constant 1000" for pruned labels, the passes simply skip them, which is the same
  min (Algorithm 5.4) without touching them at all.
* Pruning also shrinks memory: data costs and messages are kept only over live
  labels, and the store is repacked whenever the live labels fall below half of it
  (:func:`perception.sdtbp.kernels.repack`; storage only, the run is identical).
* Normal stopping: C = 0 (no label changed).  Early stopping (Algorithm 5.3): stop
  once C has not fallen below its running minimum for more than β iterations.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Literal

import numba
import numpy as np
from scipy.spatial import cKDTree

from perception.sdtbp import kernels

Cost = Literal["linear", "truncated", "potts"]
Pruning = Literal["none", "static", "dynamic"]

_COSTS = {"linear": kernels.LINEAR, "truncated": kernels.TRUNCATED, "potts": kernels.POTTS}
_PRUNING = {"none": kernels.NO_PRUNING, "static": kernels.STATIC, "dynamic": kernels.DYNAMIC}
# Repack the message store once the live labels fall below 1/REPACK_BELOW of it.
REPACK_BELOW = 2
# Sweep an independent set in parallel from this many nodes per thread on.
PARALLEL_FROM = 1024


@dataclass(frozen=True)
class Graph:
    """Undirected graph as symmetric CSR neighbour arrays plus a message schedule.

    ``indices[indptr[p]:indptr[p+1]]`` are the neighbours of ``p``; ``rev[e]`` is the
    CSR slot of the reverse of edge ``e``; ``order`` is the node update order.
    """

    indptr: np.ndarray
    indices: np.ndarray
    rev: np.ndarray
    order: np.ndarray

    @property
    def n_nodes(self) -> int:
        return len(self.indptr) - 1

    def edges(self) -> tuple[np.ndarray, np.ndarray]:
        """Each undirected edge once, as ``(p, q)`` arrays with ``p < q``."""
        src = np.repeat(np.arange(self.n_nodes), np.diff(self.indptr))
        keep = src < self.indices
        return src[keep], self.indices[keep]

    def decision_points(self) -> tuple[int, np.ndarray, np.ndarray]:
        """Where in a sweep each node's belief for labels and pruning is at hand.

        Returns ``(lead, after, later)``.  ``order[:lead]`` is the longest head of
        ``order`` whose nodes have no neighbour before them (the black squares of a
        checkerboard): at the start of the next sweep their belief is still the one at
        the end of this sweep.  ``after[p]``: every neighbour of ``p`` sends before it
        (the white squares), so its belief is final once it has sent.  ``later``: the
        other nodes, decided after the sweep.
        """
        n = self.n_nodes
        src = np.repeat(np.arange(n), np.diff(self.indptr))
        position = np.empty(n, dtype=np.int64)
        position[self.order] = np.arange(n)
        earlier = position[self.indices] < position[src]  # the neighbour sends first
        has_earlier = np.bincount(src[earlier], minlength=n) > 0
        has_later = np.bincount(src[~earlier], minlength=n) > 0
        starts = np.flatnonzero(has_earlier[self.order])
        lead = int(starts[0]) if len(starts) else n
        after = ~has_later & (position >= lead)
        rest = has_later & (position >= lead)
        return lead, after, self.order[rest[self.order]]


def graph_from_edges(
    n: int, p: np.ndarray, q: np.ndarray, order: np.ndarray | None = None
) -> Graph:
    """Build a :class:`Graph` from undirected edges ``(p[i], q[i])`` (duplicates removed)."""
    pairs = np.unique(np.sort(np.stack([p, q], axis=1), axis=1), axis=0)
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    src = np.concatenate([pairs[:, 0], pairs[:, 1]])
    dst = np.concatenate([pairs[:, 1], pairs[:, 0]])
    perm = np.lexsort((dst, src))
    src, dst = src[perm], dst[perm]
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.add.at(indptr, src + 1, 1)
    indptr = np.cumsum(indptr)
    keys = src * n + dst  # sorted, since (src, dst) is lexicographically sorted
    rev = np.searchsorted(keys, dst * n + src).astype(np.int64)
    if order is None:
        order = np.arange(n, dtype=np.int64)
    return Graph(indptr, dst.astype(np.int64), rev, order.astype(np.int64))


def grid_graph(height: int, width: int) -> Graph:
    """4-connected ``height × width`` grid (row-major nodes), checkerboard schedule."""
    idx = np.arange(height * width).reshape(height, width)
    p = np.concatenate([idx[:, :-1].ravel(), idx[:-1, :].ravel()])
    q = np.concatenate([idx[:, 1:].ravel(), idx[1:, :].ravel()])
    rows, cols = np.divmod(np.arange(height * width), width)
    order = np.argsort((rows + cols) % 2, kind="stable")
    return graph_from_edges(height * width, p, q, order)


def knn_graph(points: np.ndarray, k: int) -> Graph:
    """Symmetrised k-nearest-neighbour graph of a point cloud ``(N, d)``."""
    _, nn = cKDTree(points).query(points, k=k + 1)
    p = np.repeat(np.arange(len(points)), k)
    return graph_from_edges(len(points), p, nn[:, 1:].ravel())


def pairwise_cost(
    fp: np.ndarray, fq: np.ndarray, cost: Cost, weight: float, truncation: float
) -> np.ndarray:
    """``V(f_p, f_q)`` elementwise (eq. 5.3 and its truncated / Potts variants)."""
    d = np.abs(fp.astype(np.float64) - fq)
    if cost == "potts":
        return weight * (d > 0)
    v = weight * d
    return np.minimum(v, truncation) if cost == "truncated" else v


def energy(
    labels: np.ndarray,
    data: np.ndarray,
    graph: Graph,
    cost: Cost = "linear",
    weight: float = 1.0,
    truncation: float = np.inf,
) -> float:
    """Energy eq. (5.1) of a labelling."""
    p, q = graph.edges()
    unary = data[np.arange(len(labels)), labels].astype(np.float64).sum()
    return float(unary + pairwise_cost(labels[p], labels[q], cost, weight, truncation).sum())


def message(
    h: np.ndarray,
    sender: tuple[int, int],
    receiver: tuple[int, int],
    cost: Cost = "linear",
    weight: float = 1.0,
    truncation: float = np.inf,
) -> np.ndarray:
    """Distance-transformed message (unnormalised) on the receiver's live range.

    ``h`` has length K; only ``h[sender[0]:sender[1]+1]`` is read.  Returns
    ``min_{f_p ∈ sender} h(f_p) + V(f_p, f_q)`` for ``f_q`` in the receiver range.
    """
    h32 = np.ascontiguousarray(h, dtype=np.float32)
    out = np.zeros_like(h32)
    kernels.send(
        h32, sender[0], sender[1], out, receiver[0], receiver[1],
        _COSTS[cost], np.float32(weight), np.float32(truncation),
    )  # fmt: skip
    return out[receiver[0] : receiver[1] + 1]


@dataclass
class EarlyStopping:
    """Algorithm 5.3: stop when C has not beaten its minimum for more than β iterations."""

    beta: int
    min_changes: int = np.iinfo(np.int64).max
    stale: int = 0

    def update(self, changes: int) -> bool:
        """Record this iteration's C; True when the criterion says stop."""
        self.stale += 1
        if changes < self.min_changes:
            self.min_changes = changes
            self.stale = 0
        return self.stale > self.beta

    def may_stop(self) -> bool:
        """True when the next :meth:`update` can say stop (whatever C it gets)."""
        return self.stale + 1 > self.beta


def parallel_blocks(nodes: int) -> int:
    """Runs to split an independent set of ``nodes`` into, one per thread or 1 (serial).

    A set of fewer than ``PARALLEL_FROM`` nodes per thread stays serial: starting the
    threads would cost more than it saves.
    """
    threads = numba.get_num_threads()
    if threads > 1 and nodes >= PARALLEL_FROM * threads:
        return threads
    return 1


@dataclass
class BPResult:
    """Outcome of :func:`belief_propagation`."""

    labels: np.ndarray
    energy: float
    iterations: int
    seconds: float
    converged: bool
    stopped_early: bool
    label_ops: int
    live: np.ndarray = field(repr=False)
    n_labels: int
    changes: list[int] = field(default_factory=list, repr=False)

    @property
    def pruned(self) -> np.ndarray:
        """Number of pruned labels per node (the pruning map of Fig. 5.3)."""
        return self.n_labels - (self.live[:, 1] - self.live[:, 0] + 1)


def belief_propagation(
    data: np.ndarray,
    graph: Graph,
    cost: Cost = "linear",
    weight: float = 1.0,
    truncation: float = np.inf,
    pruning: Pruning = "none",
    b_conf: float = 80.0,
    beta: int | None = None,
    max_iter: int = 400,
) -> BPResult:
    """DT-BP (``pruning="none"``) or SDT-BP (``"static"`` B_conf or ``"dynamic"`` B_max/3).

    ``data`` is the ``(N, K)`` data cost ``D_p(f_p)``.  Runs until no label changes
    (normal stopping), the early stopping rule with ``beta`` fires (Algorithm 5.3;
    ``None`` disables it) or ``max_iter`` iterations.  Seconds exclude compilation.
    """
    data32 = np.ascontiguousarray(data, dtype=np.float32)
    n, k = data32.shape
    edges = len(graph.indices)
    store = (
        data32.ravel(),
        np.arange(n, dtype=np.int64) * k,
        np.zeros(edges * k, dtype=np.float32),
        np.arange(edges, dtype=np.int64) * k,
        np.zeros(n, dtype=np.int64),
    )  # packed (data, doff, msg, moff, start): see perception.sdtbp.kernels
    lo = np.zeros(n, dtype=np.int64)
    hi = np.full(n, k - 1, dtype=np.int64)
    labels = np.full(n, -1, dtype=np.int64)
    settled = np.zeros(n, dtype=np.bool_)  # one live label left and its messages sent
    stopper = EarlyStopping(beta) if beta is not None else None
    lead, after, later = graph.decision_points()
    head, tail = graph.order[:lead], graph.order[lead:]
    decision = (after, labels, _PRUNING[pruning], np.float32(b_conf))
    links = (graph.indptr, graph.indices, graph.rev)
    args = (_COSTS[cost], np.float32(weight), np.float32(truncation))
    changes: list[int] = []
    ops = 0
    converged = stopped_early = False
    start = time.perf_counter()

    head_blocks = parallel_blocks(len(head))
    # Nodes whose neighbours all send before them cannot be neighbours of each other.
    tail_blocks = parallel_blocks(len(tail)) if after[tail].all() else 1

    def send(nodes: np.ndarray, blocks: int, decide_first: bool) -> int:
        nonlocal ops
        state = (links, store, lo, hi, settled, decision, decide_first, *args)
        if blocks > 1:
            swept, c = kernels.sweep_independent(nodes, blocks, *state)
        else:
            swept, c = kernels.sweep(nodes, *state)
        ops += swept
        return int(c)

    pending = send(head, head_blocks, False) + send(tail, tail_blocks, False)
    while True:
        pending += kernels.decide_and_prune(later, links, store, lo, hi, decision)
        # The head's labels and pruning finish the iteration, fused with its next sends
        # unless this iteration may be the last one.
        may_stop = (
            pending == 0
            or len(changes) + 1 >= max_iter
            or (stopper is not None and stopper.may_stop())
        )
        if may_stop:
            c = pending + kernels.decide_and_prune(head, links, store, lo, hi, decision)
        else:
            c = pending + send(head, head_blocks, True)
        changes.append(c)
        if c == 0:
            converged = True
            break
        if stopper is not None and stopper.update(c):
            stopped_early = True
            break
        if len(changes) >= max_iter:
            break
        if (hi - lo + 1).sum() * REPACK_BELOW < len(store[0]):
            store = kernels.repack(graph.indices, store, lo, hi)
        pending = send(head, head_blocks, False) if may_stop else 0
        pending += send(tail, tail_blocks, False)
    seconds = time.perf_counter() - start
    return BPResult(
        labels=labels,
        energy=energy(labels, data32, graph, cost, weight, truncation),
        iterations=len(changes),
        seconds=seconds,
        converged=converged,
        stopped_early=stopped_early,
        label_ops=ops,
        live=np.stack([lo, hi], axis=1),
        changes=changes,
        n_labels=k,
    )


def warm_up() -> None:
    """Compile (or load from cache) the numba kernels on a tiny problem."""
    g = grid_graph(2, 2)
    belief_propagation(np.zeros((4, 3)), g, pruning="dynamic", max_iter=1)
