"""SDT-BP (thesis chapter 5): distance transform, exactness on trees, grids vs min-cut."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from perception.sdtbp import (
    EarlyStopping,
    belief_propagation,
    energy,
    graph_from_edges,
    grid_graph,
    kernels,
    knn_graph,
    message,
    solver,
)
from perception.sdtbp.exact import exact_convex
from perception.sdtbp.solver import pairwise_cost

COSTS = [("linear", 1.5, np.inf), ("truncated", 1.0, 2.5), ("potts", 2.0, np.inf)]


@st.composite
def dt_cases(draw: st.DrawFn) -> tuple:
    k = draw(st.integers(1, 12))
    h = np.array(draw(st.lists(st.integers(0, 20), min_size=k, max_size=k)), dtype=float)
    lo_p = draw(st.integers(0, k - 1))
    hi_p = draw(st.integers(lo_p, k - 1))
    lo_q = draw(st.integers(0, k - 1))
    hi_q = draw(st.integers(lo_q, k - 1))
    return h, (lo_p, hi_p), (lo_q, hi_q), draw(st.sampled_from(COSTS))


@settings(max_examples=150, deadline=None)
@given(dt_cases())
def test_distance_transform_matches_brute_force(case: tuple) -> None:
    h, (lo_p, hi_p), (lo_q, hi_q), (cost, w, t) = case
    fp = np.arange(lo_p, hi_p + 1)[:, None]
    fq = np.arange(lo_q, hi_q + 1)[None, :]
    brute = (h[lo_p : hi_p + 1, None] + pairwise_cost(fp, fq, cost, w, t)).min(axis=0)
    got = message(h, (lo_p, hi_p), (lo_q, hi_q), cost, w, t)
    np.testing.assert_allclose(got, brute, rtol=1e-6)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 10), st.data())
def test_outgoing_envelopes_match_brute_force(k: int, data: st.DataObject) -> None:
    """Four outgoing messages of a node share one interleaved pass (Algorithm 5.1)."""
    ints = st.lists(st.integers(0, 30), min_size=k, max_size=k)
    total = np.array(data.draw(ints), dtype=np.float32)
    incoming = np.array(data.draw(st.lists(ints, min_size=4, max_size=4)), dtype=np.float32)
    lo = data.draw(st.integers(0, k - 1))
    hi = data.draw(st.integers(lo, k - 1))
    envelope = data.draw(st.booleans())
    rows = np.full((4, k), np.nan, dtype=np.float32)
    lows = np.full(4, np.nan, dtype=np.float32)
    backs = np.arange(4, dtype=np.int64) * k
    kernels.outgoing_envelopes(
        total[lo : hi + 1],
        incoming.ravel(),
        backs,
        rows,
        0,
        lo,
        hi,
        np.float32(1.5),
        envelope,
        lows,
    )
    h = (total - incoming)[:, lo : hi + 1]
    f = np.arange(lo, hi + 1)
    brute = (h[:, None, :] + 1.5 * np.abs(f[:, None] - f[None, :])[None]).min(axis=2)
    np.testing.assert_allclose(rows[:, lo : hi + 1], brute if envelope else h, rtol=1e-6)
    np.testing.assert_array_equal(lows, h.min(axis=1))


def test_repacking_the_message_store_changes_nothing(monkeypatch, inpainting: tuple) -> None:
    """Packed storage is storage only: the same run with and without repacking."""
    data, graph, _ = inpainting
    calls = []
    real_repack = kernels.repack

    def counted_repack(*args):
        calls.append(len(args[1][0]))
        return real_repack(*args)

    monkeypatch.setattr(kernels, "repack", counted_repack)
    packed = belief_propagation(data, graph, pruning="dynamic", beta=30)
    assert len(calls) >= 2 and calls[1] < calls[0]  # repacked, and the store shrank
    monkeypatch.setattr(solver, "REPACK_BELOW", np.inf)  # never repack
    calls.clear()
    unpacked = belief_propagation(data, graph, pruning="dynamic", beta=30)
    assert not calls
    assert packed.changes == unpacked.changes
    assert np.array_equal(packed.labels, unpacked.labels)
    assert np.array_equal(packed.live, unpacked.live)


def brute_force_minimum(data: np.ndarray, graph, cost: str, w: float, t: float) -> float:
    n, k = data.shape
    labellings = np.array(list(itertools.product(range(k), repeat=n)))
    p, q = graph.edges()
    e = data[np.arange(n), labellings].sum(axis=1)
    e += pairwise_cost(labellings[:, p], labellings[:, q], cost, w, t).sum(axis=1)
    return float(e.min())


@pytest.mark.parametrize(("cost", "w", "t"), COSTS)
@pytest.mark.parametrize("tree", ["chain", "random_tree"])
def test_bp_is_exact_on_trees(tree: str, cost: str, w: float, t: float) -> None:
    rng = np.random.default_rng(1)
    n, k = 7, 5
    if tree == "chain":
        p, q = np.arange(n - 1), np.arange(1, n)
    else:
        q = np.arange(1, n)
        p = np.array([rng.integers(0, i) for i in q])
    graph = graph_from_edges(n, p, q)
    data = rng.random((n, k)) * 4
    result = belief_propagation(data, graph, cost, w, t, max_iter=50)
    assert result.converged
    assert result.energy == pytest.approx(brute_force_minimum(data, graph, cost, w, t), rel=1e-5)


def test_exact_convex_solver_matches_brute_force() -> None:
    rng = np.random.default_rng(2)
    graph = grid_graph(3, 3)
    centres = rng.integers(0, 4, 9)
    data = np.abs(np.arange(4)[None, :] - centres[:, None]) * rng.random((9, 1)) * 3
    labels, _ = exact_convex(data, graph, 1.0)
    assert energy(labels, data, graph) == pytest.approx(
        brute_force_minimum(data, graph, "linear", 1.0, np.inf)
    )


def test_forked_min_cuts_give_the_serial_labels(inpainting: tuple) -> None:
    data, graph, optimum = inpainting
    serial, _ = exact_convex(data, graph)
    forked, _ = exact_convex(data, graph, workers=3)
    assert np.array_equal(forked, serial)
    assert energy(forked, data, graph) == optimum


def split_sweeps(monkeypatch, blocks: int) -> list[np.ndarray]:
    """Make every independent set go through :func:`kernels.sweep_independent` in
    ``blocks`` runs, and record the node sets it is given."""
    calls: list[np.ndarray] = []
    real = kernels.sweep_independent

    def recorded(nodes: np.ndarray, n_blocks: int, *args):
        assert n_blocks == blocks
        calls.append(nodes.copy())
        return real(nodes, n_blocks, *args)

    monkeypatch.setattr(kernels, "sweep_independent", recorded)
    monkeypatch.setattr(solver, "parallel_blocks", lambda nodes: blocks)
    return calls


@pytest.mark.parametrize(("cost", "w", "t"), COSTS)
@pytest.mark.parametrize("pruning", ["none", "static", "dynamic"])
def test_parallel_colour_sweeps_give_the_serial_run(
    monkeypatch, pruning: str, cost: str, w: float, t: float
) -> None:
    """Both colours of a checkerboard, each cut into runs swept on numba's threads,
    give bit for bit the serial run: every count, label, live range and energy."""
    rng = np.random.default_rng(4)
    height, width, k = 23, 29, 12
    graph = grid_graph(height, width)
    data = -np.log(rng.dirichlet(np.ones(k), size=height * width))
    run = dict(cost=cost, weight=w, truncation=t, pruning=pruning, b_conf=6.0, beta=5)
    serial = belief_propagation(data, graph, max_iter=60, **run)
    calls = split_sweeps(monkeypatch, blocks=5)
    split = belief_propagation(data, graph, max_iter=60, **run)
    assert {len(nodes) for nodes in calls} == {334, 333}  # black squares, white squares
    assert split.changes == serial.changes
    assert split.label_ops == serial.label_ops
    assert np.array_equal(split.labels, serial.labels)
    assert np.array_equal(split.live, serial.live)
    assert split.energy == serial.energy


@pytest.fixture(scope="module")
def inpainting() -> tuple[np.ndarray, object, float]:
    """32×32, 32 grey levels: smooth blobs + salt & pepper + a hole (§5.4 in miniature)."""
    rng = np.random.default_rng(3)
    size, k = 32, 32
    yy, xx = np.mgrid[:size, :size]
    img = np.rint(15 + 10 * np.sin(xx / 5.0) * np.cos(yy / 7.0)).astype(int)
    noise = rng.random(img.shape)
    img[noise < 0.03], img[noise > 0.97] = 0, k - 1
    data = np.abs(np.arange(k)[None, :] - img.reshape(-1, 1)).astype(float)
    hole = np.zeros_like(img, dtype=bool)
    hole[10:20, 12:22] = True
    data[hole.ravel()] = 0
    graph = grid_graph(size, size)
    labels, _ = exact_convex(data, graph)
    return data, graph, energy(labels, data, graph)


def test_sdtbp_close_to_optimum_and_dtbp(inpainting: tuple) -> None:
    data, graph, optimum = inpainting
    dtbp = belief_propagation(data, graph, beta=30)
    assert optimum <= dtbp.energy <= 1.03 * optimum
    for mode, b_conf in [("static", 10.0), ("dynamic", 0.0)]:
        sdtbp = belief_propagation(data, graph, pruning=mode, b_conf=b_conf, beta=30)
        assert optimum <= sdtbp.energy <= 1.05 * optimum
        assert sdtbp.energy <= 1.02 * dtbp.energy
        assert sdtbp.label_ops < dtbp.label_ops  # pruning saves work
        assert sdtbp.pruned.max() > 0


def test_pruning_keeps_live_ranges_consistent(inpainting: tuple) -> None:
    data, graph, _ = inpainting
    result = belief_propagation(data, graph, pruning="dynamic", beta=30)
    lo, hi = result.live.T
    assert np.all((lo <= result.labels) & (result.labels <= hi))
    assert np.array_equal(result.pruned, data.shape[1] - (hi - lo + 1))
    dtbp = belief_propagation(data, graph, max_iter=5)
    assert np.all(dtbp.pruned == 0)


def test_early_stopping_rule() -> None:
    stop = EarlyStopping(beta=2)
    assert [stop.update(c) for c in [9, 5, 6, 5, 7, 4, 4, 4, 4]] == [
        False, False, False, False, True, False, False, False, True,
    ]  # fmt: skip


def test_early_stopping_triggers_in_bp() -> None:
    """With β = 0 on a frustrated Potts grid, Algorithm 5.3 stops at the first stall."""
    rng = np.random.default_rng(4)
    graph = grid_graph(12, 12)
    data = rng.random((144, 6))
    result = belief_propagation(data, graph, "potts", 0.6, beta=0, max_iter=200)
    assert result.stopped_early and not result.converged
    assert result.iterations < 200


def test_potts_on_knn_graph_smooths_labels() -> None:
    rng = np.random.default_rng(5)
    centres = np.array([[0.0, 0, 0], [3, 0, 0], [0, 3, 0]])
    truth = np.repeat(np.arange(3), 40)
    points = centres[truth] + rng.normal(scale=0.4, size=(120, 3))
    graph = knn_graph(points, 6)
    assert np.array_equal(graph.indices[graph.rev[graph.rev]], graph.indices)
    noisy = np.where(rng.random(120) < 0.25, rng.integers(0, 3, 120), truth)
    data = np.where(np.arange(3)[None, :] == noisy[:, None], 0.0, 1.0)
    result = belief_propagation(data, graph, "potts", 0.5, pruning="dynamic", beta=30)
    independent = energy(noisy, data, graph, "potts", 0.5)
    assert result.energy < independent
    assert (result.labels == truth).mean() > (noisy == truth).mean()


def test_decision_points_of_a_checkerboard_and_a_chain() -> None:
    """Black squares lead the sweep, white squares hear all first; a chain has a middle."""
    grid = grid_graph(4, 5)
    lead, after, later = grid.decision_points()
    rows, cols = np.divmod(np.arange(20), 5)
    white = (rows + cols) % 2 == 1
    assert lead == 10 and set(grid.order[:lead]) == set(np.flatnonzero(~white))
    assert np.array_equal(after, white) and len(later) == 0
    chain = graph_from_edges(4, np.array([0, 1, 2]), np.array([1, 2, 3]))
    lead, after, later = chain.decision_points()
    assert lead == 1
    assert np.array_equal(after, [False, False, False, True])
    assert list(later) == [1, 2]


def reference_bp(data, graph, cost, w, t, pruning, b_conf, beta, max_iter) -> tuple:
    """The solver's iteration written out plainly: every node sends eq. (5.2) by brute force
    in ``order``, then every node takes its label and is pruned (§5.3.1, Fig. 5.1).

    Beliefs and messages are float32 like the kernels'; on integer costs every value is
    exact, so a run must match step for step.
    """
    n, k = data.shape
    nbrs = [graph.indices[graph.indptr[p] : graph.indptr[p + 1]] for p in range(n)]
    msg = {(p, q): np.zeros(k, np.float32) for p in range(n) for q in nbrs[p]}
    lo, hi, labels = [0] * n, [k - 1] * n, [-1] * n
    stopper = EarlyStopping(beta) if beta is not None else None

    def belief(p: int) -> np.ndarray:
        return data[p].astype(np.float32) + sum((msg[q, p] for q in nbrs[p]), np.float32(0))

    changes: list[int] = []
    while len(changes) < max_iter:
        for p in graph.order:
            b = belief(p)
            fp = np.arange(lo[p], hi[p] + 1)[:, None]
            for q in nbrs[p]:
                h = (b - msg[q, p])[lo[p] : hi[p] + 1]
                fq = np.arange(lo[q], hi[q] + 1)[None, :]
                m = (h[:, None] + pairwise_cost(fp, fq, cost, w, t)).min(axis=0) - h.min()
                msg[p, q][lo[q] : hi[q] + 1] = m
        c = 0
        for p in range(n):
            b = belief(p)
            live = b[lo[p] : hi[p] + 1]
            best = lo[p] + int(np.argmin(live))
            c += labels[p] != best
            labels[p] = best
            bmin = live.min()
            bmax = float(live.max() - bmin)
            if pruning == "none" or lo[p] == hi[p] or bmax <= 0:
                continue
            conf = float(np.float32(b_conf)) if pruning == "static" else bmax / 3.0
            count = int(np.sum(live - bmin < conf))
            prune = conf + (bmax - conf) * (count - 1) / (hi[p] - lo[p])
            while b[lo[p]] - bmin > prune:
                lo[p] += 1
            while b[hi[p]] - bmin > prune:
                hi[p] -= 1
        changes.append(c)
        if c == 0 or (stopper is not None and stopper.update(c)):
            break
    return np.array(labels), np.stack([lo, hi], axis=1), changes


@st.composite
def bp_problems(draw: st.DrawFn) -> tuple:
    n = draw(st.integers(2, 9))
    k = draw(st.integers(1, 7))
    pairs = draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)), max_size=18))
    p = np.array([a for a, _ in pairs], dtype=np.int64)
    q = np.array([b for _, b in pairs], dtype=np.int64)
    order = np.array(draw(st.permutations(range(n))), dtype=np.int64)
    graph = graph_from_edges(n, p, q, order)
    ints = st.lists(st.integers(0, 12), min_size=k, max_size=k)
    data = np.array(draw(st.lists(ints, min_size=n, max_size=n)), dtype=float)
    cost, w, t = draw(
        st.sampled_from([("linear", 1.0, np.inf), ("truncated", 2.0, 3.0), ("potts", 3.0, np.inf)])
    )
    pruning = draw(st.sampled_from(["none", "static", "dynamic"]))
    beta = draw(st.sampled_from([None, 0, 2]))
    return data, graph, cost, w, t, pruning, draw(st.sampled_from([2.0, 6.0])), beta


@settings(max_examples=120, deadline=None)
@given(bp_problems(), st.integers(1, 12))
def test_solver_follows_the_reference_iteration(problem: tuple, max_iter: int) -> None:
    """The fused, packed, settled-skipping solver takes the reference's every step."""
    data, graph, cost, w, t, pruning, b_conf, beta = problem
    run = belief_propagation(data, graph, cost, w, t, pruning, b_conf, beta, max_iter)
    labels, live, changes = reference_bp(data, graph, cost, w, t, pruning, b_conf, beta, max_iter)
    assert run.changes == changes
    assert np.array_equal(run.labels, labels)
    assert np.array_equal(run.live, live)


@pytest.mark.parametrize(("cost", "w", "t"), COSTS)
def test_a_settled_node_sends_its_pairwise_cost(cost: str, w: float, t: float) -> None:
    """One live label ``a`` left: the normalised message of eq. (5.2) is ``V(a, ·)``."""
    graph = graph_from_edges(2, np.array([0]), np.array([1]))
    k, a = 9, 3
    store = (
        np.zeros(2 * k, np.float32), np.arange(2) * k, np.full(2 * k, np.nan, np.float32),
        np.arange(2) * k, np.zeros(2, np.int64),
    )  # fmt: skip
    lo, hi = np.array([a, 1]), np.array([a, 7])
    ops = kernels.send_settled(
        0, a, (graph.indptr, graph.indices, graph.rev), store, lo, hi, np.empty(k, np.float32),
        solver._COSTS[cost], np.float32(w), np.float32(t),
    )  # fmt: skip
    f = np.arange(1, 8)
    expected = pairwise_cost(np.full(7, a), f, cost, w, t)
    np.testing.assert_array_equal(store[2][1:8], expected.astype(np.float32))
    assert ops == 7


@settings(max_examples=60, deadline=None)
@given(bp_problems())
def test_only_independent_sets_are_swept_in_parallel(problem: tuple) -> None:
    """Whatever the graph and order, a node set swept in parallel holds no edge, and
    the run is the serial one."""
    data, graph, cost, w, t, pruning, b_conf, beta = problem
    serial = belief_propagation(data, graph, cost, w, t, pruning, b_conf, beta, 12)
    with pytest.MonkeyPatch.context() as monkeypatch:
        calls = split_sweeps(monkeypatch, blocks=3)
        split = belief_propagation(data, graph, cost, w, t, pruning, b_conf, beta, 12)
    for nodes in calls:
        inside = np.zeros(graph.n_nodes, dtype=bool)
        inside[nodes] = True
        p, q = graph.edges()
        assert not np.any(inside[p] & inside[q])
    assert split.changes == serial.changes
    assert np.array_equal(split.labels, serial.labels)
    assert np.array_equal(split.live, serial.live)
