"""Compiled (numba) inner loops of DT-BP / SDT-BP (thesis chapter 5).

Every node ``p`` owns a *live label range* ``[lo[p], hi[p]]``.  DT-BP keeps the full
range ``[0, K-1]`` for ever; SDT-BP shrinks it by dynamic label pruning (§5.3.1), and
every loop below runs over live ranges only, so pruning saves work (§5.3.4).

Messages are stored per directed edge in CSR order: ``msg[e]`` is the message
``m_pq`` from ``p`` to ``q = indices[e]`` for ``e`` in ``indptr[p]:indptr[p+1]``;
``rev[e]`` is the slot of the reverse edge ``q → p``.  Only the entries of ``msg[e]``
inside the receiver's live range are meaningful; ranges only shrink, so entries
written once stay valid.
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
    env: np.ndarray,
) -> int:
    """Write ``m(f_q) = min_{f_p in [lo_p, hi_p]} h(f_p) + V(f_p, f_q)`` into ``out[lo_q:hi_q+1]``.

    Eq. (5.4) with the Felzenszwalb–Huttenlocher distance transform (Algorithm 5.1)
    restricted to the sender's live range (Algorithm 5.4): the forward/backward passes
    run over ``[lo_p, hi_p]`` only; receiver labels outside that range are reached by
    the linear extension of the lower envelope from its nearest end.  Cost
    ``O(hi_p - lo_p + hi_q - lo_q)``.  ``V`` is ``weight·|f_p − f_q|`` (LINEAR, eq. 5.3),
    ``min(weight·|f_p − f_q|, truncation)`` (TRUNCATED) or ``weight·[f_p ≠ f_q]`` (POTTS).
    ``env`` is a scratch buffer of length ≥ K.  Returns the number of label operations.
    """
    hmin = np.inf
    for f in range(lo_p, hi_p + 1):
        if h[f] < hmin:
            hmin = h[f]
    if cost == POTTS:
        cap = hmin + weight
        for f in range(lo_q, hi_q + 1):
            v = cap
            if lo_p <= f <= hi_p and h[f] < v:
                v = h[f]
            out[f] = v
        return (hi_p - lo_p + 1) + (hi_q - lo_q + 1)
    env[lo_p] = h[lo_p]
    for f in range(lo_p + 1, hi_p + 1):  # forward pass
        env[f] = min(h[f], env[f - 1] + weight)
    for f in range(hi_p - 1, lo_p - 1, -1):  # backward pass
        env[f] = min(env[f], env[f + 1] + weight)
    cap = hmin + truncation
    for f in range(lo_q, hi_q + 1):
        if f < lo_p:
            v = env[lo_p] + weight * (lo_p - f)
        elif f > hi_p:
            v = env[hi_p] + weight * (f - hi_p)
        else:
            v = env[f]
        if cost == TRUNCATED and v > cap:
            v = cap
        out[f] = v
    return 2 * (hi_p - lo_p + 1) + (hi_q - lo_q + 1)


@njit(cache=True)
def sweep(
    order: np.ndarray,
    indptr: np.ndarray,
    indices: np.ndarray,
    rev: np.ndarray,
    data: np.ndarray,
    msg: np.ndarray,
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
    minimum 0 over the receiver's live range.  Returns the number of label operations.
    """
    k = data.shape[1]
    total = np.empty(k, dtype=np.float32)
    h = np.empty(k, dtype=np.float32)
    env = np.empty(k, dtype=np.float32)
    ops = 0
    for p in order:
        a = lo[p]
        b = hi[p]
        for f in range(a, b + 1):
            total[f] = data[p, f]
        for e in range(indptr[p], indptr[p + 1]):
            incoming = msg[rev[e]]
            for f in range(a, b + 1):
                total[f] += incoming[f]
        for e in range(indptr[p], indptr[p + 1]):
            q = indices[e]
            back = msg[rev[e]]
            for f in range(a, b + 1):
                h[f] = total[f] - back[f]
            out = msg[e]
            ops += send(h, a, b, out, lo[q], hi[q], cost, weight, truncation, env)
            m = np.inf
            for f in range(lo[q], hi[q] + 1):
                if out[f] < m:
                    m = out[f]
            for f in range(lo[q], hi[q] + 1):
                out[f] -= m
        ops += (indptr[p + 1] - indptr[p] + 1) * (b - a + 1)
    return ops


@njit(cache=True)
def decide_and_prune(
    indptr: np.ndarray,
    rev: np.ndarray,
    data: np.ndarray,
    msg: np.ndarray,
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
    k = data.shape[1]
    belief = np.empty(k, dtype=np.float32)
    changes = 0
    for p in range(data.shape[0]):
        a = lo[p]
        b = hi[p]
        for f in range(a, b + 1):
            belief[f] = data[p, f]
        for e in range(indptr[p], indptr[p + 1]):
            incoming = msg[rev[e]]
            for f in range(a, b + 1):
                belief[f] += incoming[f]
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
