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

import numpy as np
from numba import prange

from perception.jit import njit

LINEAR = 0
TRUNCATED = 1
POTTS = 2

NO_PRUNING = 0
STATIC = 1
DYNAMIC = 2


@njit(cache=True, inline="always")
def outgoing_envelopes(
    total: np.ndarray,
    msg: np.ndarray,
    backs: np.ndarray,
    h: np.ndarray,
    j0: int,
    a: int,
    b: int,
    weight: float,
    envelope: bool,
    lows: np.ndarray,
) -> None:
    """Rows ``j0 … j0+3`` of ``h``: ``h_pq`` of eq. (5.2) and its lower envelope, four at once.

    ``total`` is the belief of ``p`` over its live range ``[a, b]`` (``total[0]`` is label
    ``a``) and ``backs[j]`` the offset in ``msg`` of ``m_qp`` for the ``j``-th neighbour
    ``q``, so ``h_pq(f) = total(f) − m_qp(f)`` = ``D_p(f) + Σ_{s≠q} m_sp(f)``.  With
    ``envelope`` (linear and truncated-linear costs) the row is then overwritten in place
    by ``min_{g ∈ [a, b]} h_pq(g) + weight·|f − g|``: the forward and backward passes of
    the Felzenszwalb–Huttenlocher distance transform (Algorithm 5.1), restricted to the
    sender's live range (Algorithm 5.4).  The four recurrences run interleaved with their
    running values in registers, so the CPU overlaps them; the arithmetic is the
    thesis's ``min(h(f), env(f ∓ 1) + s)``, one message at a time or four.
    ``lows[j] = min_f h_pq(f)``, which is also the minimum of the envelope (the forward
    pass only ever raises values).  Rows beyond the node's degree get throw-away work.
    """
    h0, h1, h2, h3 = h[j0], h[j0 + 1], h[j0 + 2], h[j0 + 3]
    size = b - a + 1
    m0 = msg[backs[j0] + a : backs[j0] + a + size]
    m1 = msg[backs[j0 + 1] + a : backs[j0 + 1] + a + size]
    m2 = msg[backs[j0 + 2] + a : backs[j0 + 2] + a + size]
    m3 = msg[backs[j0 + 3] + a : backs[j0 + 3] + a + size]
    x = total[0]
    r0, r1, r2, r3 = x - m0[0], x - m1[0], x - m2[0], x - m3[0]
    l0, l1, l2, l3 = r0, r1, r2, r3
    h0[a], h1[a], h2[a], h3[a] = r0, r1, r2, r3
    # h_pq, and with the envelope its forward pass: r = min(h(f), r + s)
    step = weight if envelope else np.float32(np.inf)
    for i in range(1, size):
        x = total[i]
        r0 = min(x - m0[i], r0 + step)
        r1 = min(x - m1[i], r1 + step)
        r2 = min(x - m2[i], r2 + step)
        r3 = min(x - m3[i], r3 + step)
        l0, l1, l2, l3 = min(l0, r0), min(l1, r1), min(l2, r2), min(l3, r3)
        h0[a + i], h1[a + i], h2[a + i], h3[a + i] = r0, r1, r2, r3
    if envelope:  # backward pass
        for f in range(b - 1, a - 1, -1):
            r0 = min(h0[f], r0 + weight)
            r1 = min(h1[f], r1 + weight)
            r2 = min(h2[f], r2 + weight)
            r3 = min(h3[f], r3 + weight)
            h0[f], h1[f], h2[f], h3[f] = r0, r1, r2, r3
    lows[j0], lows[j0 + 1], lows[j0 + 2], lows[j0 + 3] = l0, l1, l2, l3


@njit(cache=True, inline="always")
def write_message(
    row: np.ndarray,
    a: int,
    b: int,
    low: float,
    shift: float,
    out: np.ndarray,
    lo_q: int,
    hi_q: int,
    cost: int,
    weight: float,
    truncation: float,
) -> None:
    """``out[f − lo_q] = m_pq(f) − shift`` for the receiver's live ``f ∈ [lo_q, hi_q]`` (eq. 5.4).

    ``row`` holds the lower envelope of ``h_pq`` on the sender's live range ``[a, b]``
    (:func:`outgoing_envelopes`; plain ``h_pq`` for POTTS) and ``low = min h_pq``.
    Receiver labels outside the sender's live range are reached by the linear extension
    of the envelope from its nearest end.  ``V`` is ``weight·|f_p − f_q|`` (LINEAR,
    eq. 5.3), ``min(weight·|f_p − f_q|, truncation)`` (TRUNCATED) or
    ``weight·[f_p ≠ f_q]`` (POTTS); the last two cap the message at ``low + truncation``
    and ``low + weight``.
    """
    cap = np.float32(np.inf)
    if cost != LINEAR:
        cap = low + (weight if cost == POTTS else truncation)
    left_end = min(hi_q, a - 1)
    mid_lo = max(lo_q, a)
    mid_hi = min(hi_q, b)
    right_start = max(lo_q, b + 1)
    edge_left = cap if cost == POTTS else row[a]
    edge_right = cap if cost == POTTS else row[b]
    slope = np.float32(0.0) if cost == POTTS else weight
    for f in range(lo_q, left_end + 1):  # receiver labels below the sender's range
        out[f - lo_q] = min(edge_left + slope * np.float32(a - f), cap) - shift
    if mid_lo <= mid_hi:
        source = row[mid_lo : mid_hi + 1]
        target = out[mid_lo - lo_q : mid_hi - lo_q + 1]
        for i in range(len(source)):
            target[i] = min(source[i], cap) - shift
    for f in range(right_start, hi_q + 1):  # and above it
        out[f - lo_q] = min(edge_right + slope * np.float32(f - b), cap) - shift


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
    k = h.shape[0]
    rows = np.empty((4, k), dtype=np.float32)
    lows = np.empty(4, dtype=np.float32)
    no_messages = np.zeros(k, dtype=np.float32)
    backs = np.zeros(4, dtype=np.int64)
    outgoing_envelopes(
        h[lo_p : hi_p + 1], no_messages, backs, rows, 0, lo_p, hi_p, weight, cost != POTTS, lows
    )
    write_message(
        rows[0], lo_p, hi_p, lows[0], np.float32(0.0), out[lo_q : hi_q + 1], lo_q, hi_q,
        cost, weight, truncation,
    )  # fmt: skip


@njit(cache=True, inline="always")
def belief_sum(
    indptr: np.ndarray, rev: np.ndarray, store: tuple, p: int, a: int, b: int, out: np.ndarray
) -> None:
    """``out[f] = D_p(f) + Σ_q m_qp(f)`` for ``f ∈ [a, b]``: the belief of eq. (5.5)."""
    data, doff, msg, moff, start = store
    live = out[a : b + 1]
    own = data[doff[p] - start[p] + a : doff[p] - start[p] + b + 1]
    for i in range(len(live)):
        live[i] = own[i]
    for e in range(indptr[p], indptr[p + 1]):
        first = moff[rev[e]] - start[p] + a
        incoming = msg[first : first + len(live)]
        for i in range(len(live)):
            live[i] += incoming[i]


@njit(cache=True, inline="always")
def send_settled(
    p: int,
    a: int,
    links: tuple,
    store: tuple,
    lo: np.ndarray,
    hi: np.ndarray,
    row: np.ndarray,
    cost: int,
    weight: float,
    truncation: float,
) -> int:
    """Write ``m_pq(f) = V(a, f)`` to every neighbour ``q`` of ``p``, whose one live label is ``a``.

    That is eq. (5.2) with a single live sender label, normalised (see :func:`sweep`);
    ``row`` is scratch space.  Returns the label operations (the receivers' ranges).
    """
    indptr, indices, _ = links
    _, _, msg, moff, start = store
    row[a] = 0.0
    zero = np.float32(0.0)
    ops = 0
    for e in range(indptr[p], indptr[p + 1]):
        q = indices[e]
        base = moff[e] - start[q]
        out = msg[base + lo[q] : base + hi[q] + 1]
        write_message(row, a, a, zero, zero, out, lo[q], hi[q], cost, weight, truncation)
        ops += hi[q] - lo[q] + 1
    return ops


@njit(cache=True, inline="always")
def send_all(
    p: int,
    a: int,
    b: int,
    total: np.ndarray,
    links: tuple,
    store: tuple,
    lo: np.ndarray,
    hi: np.ndarray,
    scratch: tuple,
    cost: int,
    weight: float,
    truncation: float,
) -> int:
    """Eq. (5.2) from ``p`` (live range ``[a, b]``, belief ``total``) to all its neighbours.

    ``scratch`` is ``(h, backs, lows)``, space with a multiple of four rows.  Each
    message is normalised by ``min h_pq`` (see :func:`sweep`).  Returns the label
    operations: per message two passes over ``[a, b]`` and one over the receiver's range.
    """
    indptr, indices, rev = links
    _, _, msg, moff, start = store
    h, backs, lows = scratch
    first = indptr[p]
    m = indptr[p + 1] - first
    if m == 0:
        return 0
    for j in range(len(backs)):
        backs[j] = moff[rev[first + min(j, m - 1)]] - start[p]
    for j0 in range(0, m, 4):
        outgoing_envelopes(total[a : b + 1], msg, backs, h, j0, a, b, weight, cost != POTTS, lows)
    ops = 0
    for j in range(m):
        q = indices[first + j]
        base = moff[first + j] - start[q]
        out = msg[base + lo[q] : base + hi[q] + 1]
        write_message(h[j], a, b, lows[j], lows[j], out, lo[q], hi[q], cost, weight, truncation)
        ops += 2 * (b - a + 1) + (hi[q] - lo[q] + 1)
    return ops


@njit(cache=True)
def sweep(
    nodes: np.ndarray,
    links: tuple,
    store: tuple,
    lo: np.ndarray,
    hi: np.ndarray,
    settled: np.ndarray,
    decision: tuple,
    decide_first: bool,
    cost: int,
    weight: float,
    truncation: float,
) -> tuple:
    """Every node of ``nodes``, in this order, sends eq. (5.2) to all its neighbours.

    Messages are updated in place, so later nodes already read the new messages of
    earlier ones; with black squares then white squares this is the checkerboard
    schedule of Felzenszwalb–Huttenlocher.  Each message ``m_pq`` is normalised by
    ``min h_pq``, its minimum over all labels when nothing is pruned (messages are
    defined up to a constant; this one costs no extra pass).

    A node pruned down to one live label ``a`` sends ``min_{f_p ∈ {a}} h_pq(f_p) +
    V(f_p, f_q) = h_pq(a) + V(a, f_q)``, which normalised is ``V(a, f_q)`` whatever its
    incoming messages: it is written once, exactly, and ``settled[p]`` marks it as sent
    (:func:`send_settled`).

    Labels and pruning (:func:`decide_node`) reuse the belief a node sums to send.
    ``decision`` is ``(after, labels, mode, b_conf_static)``.  With ``decide_first``,
    every node is labelled and pruned just before it sends: its belief then is the one
    at the end of the previous iteration (the nodes that lead the order, whose
    neighbours all send after them).  Otherwise the nodes with ``after[p]`` are labelled
    and pruned right after they send: their neighbours have all sent before them, so
    their belief is final for this iteration.  Returns the number of label operations
    (per node: the belief sum, and per message the two passes over the sender's live
    range plus one over the receiver's; a settled message: the receiver's range, once)
    and the label changes of the nodes decided here.
    """
    indptr, _, rev = links
    k = hi.max() + 1
    degree = max(1, (indptr[1:] - indptr[:-1]).max())
    rows = (degree + 3) // 4 * 4  # outgoing_envelopes fills rows four at a time
    total = np.empty(k, dtype=np.float32)
    scratch = (
        np.empty((rows, k), dtype=np.float32),
        np.empty(rows, dtype=np.int64),
        np.empty(rows, dtype=np.float32),
    )  # (h, backs, lows) of send_all
    after = decision[0]
    ops = 0
    changes = 0
    for p in nodes:
        if lo[p] != hi[p]:
            belief_sum(indptr, rev, store, p, lo[p], hi[p], total)
            ops += (indptr[p + 1] - indptr[p] + 1) * (hi[p] - lo[p] + 1)
        if decide_first:
            changes += decide_node(total, p, lo, hi, decision)
        a = lo[p]
        b = hi[p]
        if a < b:
            ops += send_all(p, a, b, total, links, store, lo, hi, scratch, cost, weight, truncation)
        elif not settled[p]:
            ops += send_settled(p, a, links, store, lo, hi, scratch[0][0], cost, weight, truncation)
            settled[p] = True
        if after[p] and not decide_first:
            changes += decide_node(total, p, lo, hi, decision)
    return ops, changes


@njit(cache=True, parallel=True)
def sweep_independent(nodes: np.ndarray, blocks: int, *state: object) -> tuple:
    """:func:`sweep` over an *independent* set of nodes, ``blocks`` runs of it in parallel.

    ``state`` is the rest of :func:`sweep`'s arguments.  No two of ``nodes`` may be
    neighbours (a colour of the checkerboard).  A node then reads only messages its
    neighbours wrote before this sweep and writes only its own messages, range and
    label, so the order within the set changes nothing: the result is bit for bit
    :func:`sweep`'s, whatever the number of threads.
    """
    links, store, lo, hi, settled, decision, decide_first, cost, weight, truncation = state
    bounds = np.linspace(0, len(nodes), blocks + 1).astype(np.int64)
    ops = np.zeros(blocks, dtype=np.int64)
    changes = np.zeros(blocks, dtype=np.int64)
    for i in prange(blocks):
        ops[i], changes[i] = sweep(
            nodes[bounds[i] : bounds[i + 1]], links, store, lo, hi, settled, decision,
            decide_first, cost, weight, truncation,
        )  # fmt: skip
    return ops.sum(), changes.sum()


@njit(cache=True, inline="always")
def belief_bounds(live: np.ndarray) -> tuple:
    """``(min, max)`` of a belief row in one pass."""
    low = live[0]
    top = live[0]
    for i in range(1, len(live)):
        low = min(low, live[i])
        top = max(top, live[i])
    return low, top


@njit(cache=True, inline="always")
def decide_node(
    belief: np.ndarray,
    p: int,
    lo: np.ndarray,
    hi: np.ndarray,
    decision: tuple,
) -> int:
    """Label (eq. 5.6) and dynamic label pruning (§5.3.1) of node ``p``; 1 if its label changed.

    ``decision`` is ``(after, labels, mode, b_conf_static)`` (see :func:`sweep`).
    ``belief[lo[p] : hi[p] + 1]`` is ``b_p`` (eq. 5.5) over the live range; a node down
    to one live label needs no belief (that label is its label, nothing is left to
    prune) and ``belief`` is not read.  The label is
    ``f_p* = argmin b_p`` (the lowest such label; pruned labels are never considered,
    §5.3.4).  With pruning: relative beliefs ``b_rel = b − min b``,
    ``B_max = max b_rel``, ``B_conf`` = ``b_conf_static`` (STATIC) or ``B_max / 3``
    (DYNAMIC, §5.3.2), ``count`` = #live labels with ``b_rel < B_conf`` (Algorithm 5.2),
    and the linear map of Fig. 5.1 from ``count ∈ [1, K_np]`` to
    ``B_prune ∈ [B_conf, B_max]``: ``B_prune = B_conf + (B_max − B_conf)(count − 1)/(K_np − 1)``.
    Labels with ``b_rel > B_prune`` are pruned; the new live range is the hull of the
    kept labels (exact when the beliefs are convex, as for linear costs with L1 data;
    otherwise it keeps a few interior labels the thesis would prune).
    """
    _, labels, mode, b_conf_static = decision
    a = lo[p]
    b = hi[p]
    if a == b:
        changed = labels[p] != a
        labels[p] = a
        return changed
    live = belief[a : b + 1]
    bmin, top = belief_bounds(live)
    best = a
    while belief[best] != bmin:
        best += 1
    changed = labels[p] != best
    labels[p] = best
    if mode == NO_PRUNING:
        return changed
    bmax = top - bmin  # = max b_rel: x ↦ x − bmin is monotone in floating point
    if bmax <= 0.0:
        return changed
    b_conf = b_conf_static if mode == STATIC else bmax / 3.0
    count = 0
    for i in range(len(live)):
        count += live[i] - bmin < b_conf
    b_prune = b_conf + (bmax - b_conf) * (count - 1) / (b - a)
    while belief[a] - bmin > b_prune:
        a += 1
    while belief[b] - bmin > b_prune:
        b -= 1
    lo[p] = a
    hi[p] = b
    return changed


@njit(cache=True)
def decide_and_prune(
    nodes: np.ndarray,
    links: tuple,
    store: tuple,
    lo: np.ndarray,
    hi: np.ndarray,
    decision: tuple,
) -> int:
    """Beliefs (eq. 5.5), labels (eq. 5.6) and pruning of ``nodes`` outside a sweep.

    ``decision`` is ``(after, labels, mode, b_conf_static)``; each node goes through
    :func:`decide_node`.  Returns their label changes.
    """
    indptr, _, rev = links
    belief = np.empty(hi.max() + 1, dtype=np.float32)
    changes = 0
    for p in nodes:
        if lo[p] != hi[p]:
            belief_sum(indptr, rev, store, p, lo[p], hi[p], belief)
        changes += decide_node(belief, p, lo, hi, decision)
    return changes


@njit(cache=True)
def copy_run(source: np.ndarray, first: int, target: np.ndarray, at: int, size: int) -> None:
    """``target[at : at + size] = source[first : first + size]``, as a plain loop.

    numba's slice assignment makes ``repack`` 1.3–1.6× slower here (it guards against
    overlapping operands, which these never are).
    """
    src = source[first : first + size]
    dst = target[at : at + size]
    for i in range(size):
        dst[i] = src[i]


@njit(cache=True)
def repack(indices: np.ndarray, store: tuple, lo: np.ndarray, hi: np.ndarray) -> tuple:
    """Copy the live entries into a fresh packed ``store`` ``(data, doff, msg, moff, start)``.

    Node ``p`` keeps ``hi[p] − lo[p] + 1`` data entries and so does every message it
    receives; the new ``start`` is ``lo``.  Pure storage: no value changes.
    """
    data, doff, msg, moff, start = store
    n = len(lo)
    width = hi - lo + 1
    new_doff = np.empty(n, dtype=np.int64)
    size = 0
    for p in range(n):
        new_doff[p] = size
        size += width[p]
    new_data = np.empty(size, dtype=np.float32)
    for p in range(n):
        copy_run(data, doff[p] + lo[p] - start[p], new_data, new_doff[p], width[p])
    new_moff = np.empty(len(indices), dtype=np.int64)
    size = 0
    for e in range(len(indices)):
        new_moff[e] = size
        size += width[indices[e]]
    new_msg = np.empty(size, dtype=np.float32)
    for e in range(len(indices)):
        q = indices[e]
        copy_run(msg, moff[e] + lo[q] - start[q], new_msg, new_moff[e], width[q])
    return new_data, new_doff, new_msg, new_moff, lo.copy()
