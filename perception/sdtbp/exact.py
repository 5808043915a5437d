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

import time

import numpy as np

from perception.sdtbp.solver import Graph, energy


def exact_convex(data: np.ndarray, graph: Graph, weight: float = 1.0) -> tuple[np.ndarray, float]:
    """Global minimiser of eq. (5.1) with linear ``V`` and convex ``D_p``; ``(labels, seconds)``.

    Raises ``ValueError`` if some ``D_p`` is not convex (the layering would be wrong).
    """
    import maxflow  # bench/test extra

    d = np.asarray(data, dtype=np.float64)
    c = np.diff(d, axis=1)
    if np.any(np.diff(c, axis=1) < -1e-9):
        raise ValueError("data costs must be convex in the label")
    n, k = d.shape
    p, q = graph.edges()
    start = time.perf_counter()
    labels = np.zeros(n, dtype=np.int64)
    for level in range(k - 1):
        ck = c[:, level]
        g = maxflow.Graph[float](n, len(p))
        nodes = g.add_nodes(n)
        g.add_edges(nodes[p], nodes[q], np.full(len(p), weight), np.full(len(p), weight))
        g.add_grid_tedges(nodes, np.maximum(-ck, 0.0), np.maximum(ck, 0.0))
        g.maxflow()
        labels += g.get_grid_segments(nodes) == 0  # source side ⇔ f_p ≥ level + 1
    return labels, time.perf_counter() - start


def optimum_energy(data: np.ndarray, graph: Graph, weight: float = 1.0) -> float:
    """Energy (5.1) of :func:`exact_convex`'s labelling."""
    labels, _ = exact_convex(data, graph, weight)
    return energy(labels, data, graph, "linear", weight)
