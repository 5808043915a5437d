"""Grounded semantics in ``O(|A| + |R|)`` by counter-based label propagation.

The grounded labelling (Caminada 2006; Modgil & Caminada 2009, Alg. 6.1) is the
least fixed point of: label ``IN`` every argument whose attackers are all
``OUT``; label ``OUT`` every argument with an ``IN`` attacker.  Each argument
keeps a counter of attackers not yet ``OUT``; an argument whose counter falls
to zero becomes ``IN``.  The propagation runs in waves over CSR arrays: each
wave takes the arguments that just became ``IN``, labels their targets
``OUT``, and decrements the counters of the targets of the new ``OUT``
arguments, all with vectorised numpy operations.  Every edge is touched at
most twice, so the total work is linear; the Python overhead is one loop
iteration per wave (the depth of the propagation, not the number of arguments).
"""

from __future__ import annotations

import numpy as np

from reasoning.framework import AF

UNDEC, IN, OUT = 0, 1, 2


def _successors(indptr: np.ndarray, indices: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """Concatenated CSR rows ``indices[indptr[v]:indptr[v+1]]`` for all ``v`` in ``nodes``."""
    starts = indptr[nodes]
    lengths = indptr[nodes + 1] - starts
    total = int(lengths.sum())
    if total == 0:
        return np.empty(0, np.int64)
    # position k of the output reads indices[starts[row(k)] + (k - first(row(k)))]
    offsets = np.repeat(starts - (np.cumsum(lengths) - lengths), lengths)
    return indices[offsets + np.arange(total)]


def grounded_labels(n: int, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """The grounded labelling as an ``int8`` array of ``UNDEC``/``IN``/``OUT`` per argument."""
    label = np.zeros(n, np.int8)
    if n == 0:
        return label
    order = np.argsort(src, kind="stable")
    indices = dst[order]  # targets, grouped by attacker (CSR of R)
    indptr = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(src, minlength=n), out=indptr[1:])
    pending = np.bincount(dst, minlength=n).astype(np.int64)  # attackers not yet OUT

    frontier = np.flatnonzero(pending == 0)
    while frontier.size:
        label[frontier] = IN
        hit = _successors(indptr, indices, frontier)
        new_out = np.unique(hit[label[hit] == UNDEC])
        label[new_out] = OUT
        relieved, times = np.unique(_successors(indptr, indices, new_out), return_counts=True)
        pending[relieved] -= times
        frontier = relieved[(pending[relieved] == 0) & (label[relieved] == UNDEC)]
    return label


def grounded(fw: AF) -> frozenset[str]:
    """The grounded extension of ``fw``: the least fixed point of the characteristic
    function ``F_AF(S) = {a | a is acceptable w.r.t. S}`` (Dung 1995, Def. 20;
    thesis §2.2.1)."""
    label = grounded_labels(len(fw.names), fw.src, fw.dst)
    names = fw.names
    return frozenset(names[i] for i in np.flatnonzero(label == IN).tolist())
