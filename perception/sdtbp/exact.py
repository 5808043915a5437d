"""Exact minimiser of the convex (linear-smoothness) energy by min-cuts per level.

For convex data costs ``D_p`` and ``V = s·|f_p − f_q|`` the energy (5.1) splits over
threshold levels (Ishikawa / Hochbaum layering):
``E(f) = Σ_p D_p(0) + Σ_{k=1}^{K-1} [Σ_p c_k(p)·[f_p ≥ k] + s·Σ_(p,q) |[f_p ≥ k] − [f_q ≥ k]|]``
with ``c_k(p) = D_p(k) − D_p(k−1)`` non-decreasing in ``k``.  Each level is a binary
problem solved exactly by one min-cut (PyMaxflow); taking the *minimal* source set at
every level (what is reachable from the source in the residual graph) makes the level
sets nested, so ``f_p = Σ_k [f_p ≥ k]`` is a global optimum.
"""

from __future__ import annotations

import multiprocessing as mp
import time
from multiprocessing.connection import Connection

import numpy as np

from perception.sdtbp.solver import Graph, energy


def exact_convex(
    data: np.ndarray, graph: Graph, weight: float = 1.0, workers: int = 1
) -> tuple[np.ndarray, float]:
    """Global minimiser of eq. (5.1) with linear ``V`` and convex ``D_p``; ``(labels, seconds)``.

    The levels are independent cuts.  ``workers > 1`` deals them out to that many
    forked processes (PyMaxflow holds the GIL, so threads would not run at once); the
    seconds then include forking them and collecting their counts.  Raises
    ``ValueError`` if some ``D_p`` is not convex (the layering would be wrong).
    """
    d = np.asarray(data, dtype=np.float64)
    c = np.diff(d, axis=1)
    if np.any(np.diff(c, axis=1) < -1e-9):
        raise ValueError("data costs must be convex in the label")
    p, q = graph.edges()
    start = time.perf_counter()
    if workers <= 1:
        labels = levels_above(c, p, q, weight, range(c.shape[1]))
    else:
        labels = forked_levels(c, p, q, weight, workers)
    return labels, time.perf_counter() - start


def levels_above(
    c: np.ndarray, p: np.ndarray, q: np.ndarray, weight: float, levels: range
) -> np.ndarray:
    """``Σ_{k ∈ levels} [f_p ≥ k + 1]`` per node, one min-cut per level (``c[:, k] = c_{k+1}``)."""
    import maxflow  # bench/test extra

    n = c.shape[0]
    count = np.zeros(n, dtype=np.int64)
    for level in levels:
        ck = c[:, level]
        g = maxflow.Graph[float](n, len(p))
        nodes = g.add_nodes(n)
        g.add_edges(nodes[p], nodes[q], np.full(len(p), weight), np.full(len(p), weight))
        g.add_grid_tedges(nodes, np.maximum(-ck, 0.0), np.maximum(ck, 0.0))
        g.maxflow()
        count += g.get_grid_segments(nodes) == 0  # source side ⇔ f_p ≥ level + 1
    return count


def forked_levels(
    c: np.ndarray, p: np.ndarray, q: np.ndarray, weight: float, workers: int
) -> np.ndarray:
    """:func:`levels_above` over all levels, worker ``i`` cutting levels ``i, i + workers, …``.

    The children inherit the problem through ``fork`` (nothing is pickled on the way
    in) and send back their counts.
    """
    ctx = mp.get_context("fork")
    jobs = []
    for i in range(workers):
        receive, send = ctx.Pipe(duplex=False)
        levels = range(i, c.shape[1], workers)
        child = ctx.Process(target=_cut_levels, args=(send, c, p, q, weight, levels))
        child.start()
        send.close()
        jobs.append((child, receive))
    total = np.zeros(c.shape[0], dtype=np.int64)
    for child, receive in jobs:
        total += receive.recv()
        child.join()
    return total


def _cut_levels(
    send: Connection, c: np.ndarray, p: np.ndarray, q: np.ndarray, weight: float, levels: range
) -> None:
    """A forked worker of :func:`forked_levels`."""
    send.send(levels_above(c, p, q, weight, levels))
    send.close()


def optimum_energy(data: np.ndarray, graph: Graph, weight: float = 1.0) -> float:
    """Energy (5.1) of :func:`exact_convex`'s labelling."""
    labels, _ = exact_convex(data, graph, weight)
    return energy(labels, data, graph, "linear", weight)
