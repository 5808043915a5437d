"""Compiled (numba) inner loops of DT-BP / SDT-BP (thesis chapter 5).

Every node ``p`` owns a *live label range* ``[lo[p], hi[p]]``.  DT-BP keeps the full
range ``[0, K-1]`` for ever; SDT-BP shrinks it by dynamic label pruning (§5.3.1), and
every loop below runs over live ranges only, so pruning saves work (§5.3.4).

Storage is *packed*: only the labels a node may still take are kept.  Data costs
and messages live in flat float32 arrays.  Node ``p`` keeps ``D_p(f)`` at
``data[doff[p] + f − start[p]]``.  The message ``m_pq`` of directed edge ``e``
(``p → q = indices[e]``, CSR order, ``rev[e]`` the slot of ``q → p``) keeps
``m_pq(f)`` at ``msg[moff[e] + f − start[q]]``: a message is stored over its
*receiver's* labels.  ``start[p]`` is ``lo[p]`` at the last :func:`repack`.  Ranges
only shrink, so stored entries stay valid.  Repacking after heavy pruning keeps the
live entries contiguous and small enough to stay in cache.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

if "NUMBA_CACHE_DIR" not in os.environ and not os.access(Path(__file__).parent, os.W_OK):
    os.environ["NUMBA_CACHE_DIR"] = os.path.join(tempfile.gettempdir(), "seewhy-numba")

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

LINEAR = 0
TRUNCATED = 1
POTTS = 2

NO_PRUNING = 0
STATIC = 1
DYNAMIC = 2


@njit(cache=True)
def lower_envelopes(
    h: np.ndarray, lo_p: int, hi_p: int, m: int, weight: float, env: np.ndarray
) -> None:
    """``env[f, j] = min_{g in [lo_p, hi_p]} h[g, j] + weight·|f − g|`` for ``f`` in that range.

    The forward and backward passes of the Felzenszwalb–Huttenlocher distance
    transform for the linear cost (Algorithm 5.1), restricted to the sender's live
    range (Algorithm 5.4), run for the first ``m`` columns at once.  Each pass is a
    recurrence along the labels; interleaving the independent recurrences of a node's
    ``m`` outgoing messages lets the CPU overlap them (same arithmetic, same result as
    one message at a time).
    """
    for j in range(m):
        env[lo_p, j] = h[lo_p, j]
    for f in range(lo_p + 1, hi_p + 1):  # forward pass
        for j in range(m):
            env[f, j] = min(h[f, j], env[f - 1, j] + weight)
    for f in range(hi_p - 1, lo_p - 1, -1):  # backward pass
        for j in range(m):
            env[f, j] = min(env[f, j], env[f + 1, j] + weight)


@njit(cache=True)
def write_message(
    h: np.ndarray,
    env: np.ndarray,
    j: int,
    lo_p: int,
    hi_p: int,
    out: np.ndarray,
    base: int,
    lo_q: int,
    hi_q: int,
    cost: int,
    weight: float,
    truncation: float,
) -> float:
    """Write message column ``j`` (eq. 5.4) into ``out[base + f]`` for live ``f``; return its min.

    ``env`` holds :func:`lower_envelopes` of ``h`` (unused for POTTS).  Receiver labels
    outside the sender's live range are reached by the linear extension of the lower
    envelope from its nearest end.  ``V`` is ``weight·|f_p − f_q|`` (LINEAR, eq. 5.3),
    ``min(weight·|f_p − f_q|, truncation)`` (TRUNCATED) or ``weight·[f_p ≠ f_q]`` (POTTS).
    """
    cap = np.float32(np.inf)
    if cost != LINEAR:
        for f in range(lo_p, hi_p + 1):
            cap = min(cap, h[f, j])
        cap += weight if cost == POTTS else truncation
    # receiver labels below, inside and above the sender's live range
    left_end = min(hi_q, lo_p - 1)
    mid_lo = max(lo_q, lo_p)
    mid_hi = min(hi_q, hi_p)
    right_start = max(lo_q, hi_p + 1)
    edge_left = cap if cost == POTTS else env[lo_p, j]
    edge_right = cap if cost == POTTS else env[hi_p, j]
    slope = np.float32(0.0) if cost == POTTS else weight
    low = np.float32(np.inf)
    for f in range(lo_q, left_end + 1):
        v = min(edge_left + slope * np.float32(lo_p - f), cap)
        out[base + f] = v
        low = min(low, v)
    source = h if cost == POTTS else env
    for f in range(mid_lo, mid_hi + 1):
        v = min(source[f, j], cap)
        out[base + f] = v
        low = min(low, v)
    for f in range(right_start, hi_q + 1):
        v = min(edge_right + slope * np.float32(f - hi_p), cap)
        out[base + f] = v
        low = min(low, v)
    return low


@njit(cache=True)
def send(
    h: np.ndarray,
    lo_p: int,
    hi_p: int,
    out: np.ndarray,
    lo_q: int,
    hi_q: int,
    cost: int,
    weight: float,
    truncation: float,
) -> None:
    """One message ``m(f_q) = min_{f_p in [lo_p, hi_p]} h(f_p) + V(f_p, f_q)`` into ``out``.

    ``h`` is a vector of length K; cost ``O(hi_p − lo_p + hi_q − lo_q)`` (Algorithm 5.4).
    """
    column = h.reshape((h.shape[0], 1))
    env = np.empty_like(column)
    if cost != POTTS:
        lower_envelopes(column, lo_p, hi_p, 1, weight, env)
    write_message(column, env, 0, lo_p, hi_p, out, 0, lo_q, hi_q, cost, weight, truncation)


@njit(cache=True)
def belief_sum(
    indptr: np.ndarray, rev: np.ndarray, store: tuple, p: int, a: int, b: int, out: np.ndarray
) -> None:
    """``out[f] = D_p(f) + Σ_q m_qp(f)`` for ``f ∈ [a, b]``: the belief of eq. (5.5)."""
    data, doff, msg, moff, start = store
    own = doff[p] - start[p]
    for f in range(a, b + 1):
        out[f] = data[own + f]
    for e in range(indptr[p], indptr[p + 1]):
        incoming = moff[rev[e]] - start[p]
        for f in range(a, b + 1):
            out[f] += msg[incoming + f]


@njit(cache=True)
def sweep(
    order: np.ndarray,
    indptr: np.ndarray,
    indices: np.ndarray,
    rev: np.ndarray,
    store: tuple,
    lo: np.ndarray,
    hi: np.ndarray,
    cost: int,
    weight: float,
    truncation: float,
) -> int:
    """One BP iteration: every node in ``order`` sends eq. (5.2) to all its neighbours.

    Messages are updated in place, so later nodes already read the new messages of
    earlier ones; with ``order`` = black squares then white squares this is the
    checkerboard schedule of Felzenszwalb–Huttenlocher.  Each message is normalised to
    minimum 0 over the receiver's live range.  Returns the number of label operations
    (per node: the belief sum, and per message the two passes over the sender's live
    range plus one over the receiver's).
    """
    _, _, msg, moff, start = store
    k = hi.max() + 1
    degree = max(1, (indptr[1:] - indptr[:-1]).max())
    total = np.empty(k, dtype=np.float32)
    h = np.empty((k, degree), dtype=np.float32)
    env = np.empty_like(h)
    ops = 0
    for p in order:
        a = lo[p]
        b = hi[p]
        first = indptr[p]
        m = indptr[p + 1] - first
        belief_sum(indptr, rev, store, p, a, b, total)
        for j in range(m):
            back = moff[rev[first + j]] - start[p]
            for f in range(a, b + 1):
                h[f, j] = total[f] - msg[back + f]
        if cost != POTTS:
            lower_envelopes(h, a, b, m, weight, env)
        for j in range(m):
            q = indices[first + j]
            base = moff[first + j] - start[q]
            low = write_message(h, env, j, a, b, msg, base, lo[q], hi[q], cost, weight, truncation)
            for f in range(base + lo[q], base + hi[q] + 1):
                msg[f] -= low
            ops += 2 * (b - a + 1) + (hi[q] - lo[q] + 1)
        ops += (m + 1) * (b - a + 1)
    return ops


@njit(cache=True)
def decide_and_prune(
    indptr: np.ndarray,
    rev: np.ndarray,
    store: tuple,
    lo: np.ndarray,
    hi: np.ndarray,
    labels: np.ndarray,
    mode: int,
    b_conf_static: float,
) -> int:
    """Beliefs (eq. 5.5), labels (eq. 5.6), label changes C and dynamic label pruning.

    For every node: ``b_q`` over the live range, ``f_q* = argmin b_q``; C counts nodes
    whose label changed (pruned labels are never considered, §5.3.4).  With pruning
    (§5.3.1): relative beliefs ``b_rel = b − min b``, ``B_max = max b_rel``,
    ``B_conf`` = ``b_conf_static`` (STATIC) or ``B_max / 3`` (DYNAMIC, §5.3.2),
    ``count`` = #live labels with ``b_rel < B_conf`` (Algorithm 5.2), and the linear
    map of Fig. 5.1 from ``count ∈ [1, K_np]`` to ``B_prune ∈ [B_conf, B_max]``:
    ``B_prune = B_conf + (B_max − B_conf)(count − 1)/(K_np − 1)``.  Labels with
    ``b_rel > B_prune`` are pruned; the new live range is the hull of the kept labels
    (exact when the beliefs are convex, as for linear costs with L1 data; otherwise it
    keeps a few interior labels the thesis would prune).  Returns C.
    """
    n = len(indptr) - 1
    belief = np.empty(hi.max() + 1, dtype=np.float32)
    changes = 0
    for p in range(n):
        a = lo[p]
        b = hi[p]
        belief_sum(indptr, rev, store, p, a, b, belief)
        best = a
        for f in range(a + 1, b + 1):
            if belief[f] < belief[best]:
                best = f
        if labels[p] != best:
            changes += 1
            labels[p] = best
        if mode == NO_PRUNING or a == b:
            continue
        bmin = belief[best]
        bmax = 0.0
        for f in range(a, b + 1):
            bmax = max(bmax, belief[f] - bmin)
        if bmax <= 0.0:
            continue
        b_conf = b_conf_static if mode == STATIC else bmax / 3.0
        count = 0
        for f in range(a, b + 1):
            if belief[f] - bmin < b_conf:
                count += 1
        b_prune = b_conf + (bmax - b_conf) * (count - 1) / (b - a)
        while belief[a] - bmin > b_prune:
            a += 1
        while belief[b] - bmin > b_prune:
            b -= 1
        lo[p] = a
        hi[p] = b
    return changes


@njit(cache=True)
def repack(indices: np.ndarray, store: tuple, lo: np.ndarray, hi: np.ndarray) -> tuple:
    """Copy the live entries into a fresh packed ``store`` ``(data, doff, msg, moff, start)``.

    Node ``p`` keeps ``hi[p] − lo[p] + 1`` data entries and so does every message it
    receives; the new ``start`` is ``lo``.  Pure storage: no value changes.
    """
    data, doff, msg, moff, start = store
    n = len(lo)
    new_doff = np.empty(n, dtype=np.int64)
    size = 0
    for p in range(n):
        new_doff[p] = size
        size += hi[p] - lo[p] + 1
    new_data = np.empty(size, dtype=np.float32)
    for p in range(n):
        for f in range(lo[p], hi[p] + 1):
            new_data[new_doff[p] + f - lo[p]] = data[doff[p] + f - start[p]]
    new_moff = np.empty(len(indices), dtype=np.int64)
    size = 0
    for e in range(len(indices)):
        new_moff[e] = size
        size += hi[indices[e]] - lo[indices[e]] + 1
    new_msg = np.empty(size, dtype=np.float32)
    for e in range(len(indices)):
        q = indices[e]
        for f in range(lo[q], hi[q] + 1):
            new_msg[new_moff[e] + f - lo[q]] = msg[moff[e] + f - start[q]]
    return new_data, new_doff, new_msg, new_moff, lo.copy()
