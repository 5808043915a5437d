"""Grounded semantics in ``O(|A| + |R|)`` by counter-based label propagation.

The grounded labelling (Caminada 2006; Modgil & Caminada 2009, Alg. 6.1) is the
least fixed point of: label ``IN`` every argument whose attackers are all
``OUT``; label ``OUT`` every argument with an ``IN`` attacker.  Each argument
keeps a counter of attackers not yet ``OUT``; an argument whose counter falls
to zero becomes ``IN``.  The propagation runs in waves over CSR arrays: each
wave takes the arguments that just became ``IN``, labels their targets
``OUT``, and decrements the counters of the targets of the new ``OUT``
arguments, with vectorised numpy operations while the frontier is wide and a
plain worklist over the same CSR arrays when it is narrow.  Every edge is
touched at most twice, so the total work is linear either way.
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


SEQUENTIAL = 256
"""Frontiers smaller than this are propagated by a plain worklist (:func:`_few`):
below it a vectorised wave costs more in numpy call overhead than the loop."""


def _many(
    frontier: np.ndarray, label: np.ndarray, pending: np.ndarray, csr: tuple[np.ndarray, ...]
) -> np.ndarray:
    """One vectorised wave: ``frontier`` becomes ``IN``, its ``UNDEC`` targets ``OUT``,
    and the arguments whose last attacker not yet ``OUT`` just fell form the next
    frontier."""
    indptr, indices = csr
    label[frontier] = IN
    hit = _successors(indptr, indices, frontier)
    new_out = np.unique(hit[label[hit] == UNDEC])
    label[new_out] = OUT
    relieved, times = np.unique(_successors(indptr, indices, new_out), return_counts=True)
    pending[relieved] -= times
    return relieved[(pending[relieved] == 0) & (label[relieved] == UNDEC)]


def _few(frontier: list[int], label: memoryview, pending: memoryview, csr: tuple) -> list[int]:
    """The same wave as :func:`_many`, one argument and one edge at a time, over
    memoryviews of the same arrays (Python ints, no copies).  No argument of the
    next frontier can turn ``OUT`` later in the wave: all its attackers are ``OUT``."""
    indptr, indices = csr
    following: list[int] = []
    for x in frontier:
        label[x] = IN
    for x in frontier:
        for y in indices[indptr[x] : indptr[x + 1]]:
            if label[y] == UNDEC:
                label[y] = OUT
                for z in indices[indptr[y] : indptr[y + 1]]:
                    pending[z] -= 1
                    if not pending[z] and label[z] == UNDEC:
                        following.append(z)
    return following


def grounded_labels(n: int, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """The grounded labelling as an ``int8`` array of ``UNDEC``/``IN``/``OUT`` per argument.

    Wave by wave: a wide frontier by :func:`_many`, a narrow one by :func:`_few`,
    so that deep, thin structures (long chains) cost ``O(1)`` Python steps per
    argument rather than a dozen numpy calls each.
    """
    label = np.zeros(n, np.int8)
    if n == 0:
        return label
    order = np.argsort(src, kind="stable")
    indices = dst[order]  # targets, grouped by attacker (CSR of R)
    indptr = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(src, minlength=n), out=indptr[1:])
    pending = np.bincount(dst, minlength=n).astype(np.int64)  # attackers not yet OUT
    arrays = (indptr, indices)
    views = (memoryview(indptr), memoryview(indices))
    label_view, pending_view = memoryview(label), memoryview(pending)

    frontier: np.ndarray | list[int] = np.flatnonzero(pending == 0)
    while len(frontier):
        if len(frontier) < SEQUENTIAL:
            frontier = _few(list(frontier), label_view, pending_view, views)
        else:
            frontier = _many(np.asarray(frontier), label, pending, arrays)
    return label


def grounded(fw: AF) -> frozenset[str]:
    """The grounded extension of ``fw``: the least fixed point of the characteristic
    function ``F_AF(S) = {a | a is acceptable w.r.t. S}`` (Dung 1995, Def. 20;
    thesis §2.2.1)."""
    label = grounded_labels(len(fw.names), fw.src, fw.dst)
    names = fw.names
    return frozenset(names[i] for i in np.flatnonzero(label == IN).tolist())
