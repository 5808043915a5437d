"""The parallel kernels give the same bits on one thread and on all of numba's threads."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager

import numba
import numpy as np

from perception.good import pinpoint_descriptors
from perception.hdp import Documents, OnlineHDP, doc_e_step, to_doc
from perception.sdtbp import belief_propagation, grid_graph
from perception.spin_image import local_to_global_spin_images, spin_images


@contextmanager
def threads(n: int) -> Iterator[None]:
    before = numba.get_num_threads()
    numba.set_num_threads(n)
    try:
        yield
    finally:
        numba.set_num_threads(before)


def on_one_and_all_threads(run: Callable[[], object]) -> tuple[object, object]:
    with threads(1):
        one = run()
    with threads(numba.config.NUMBA_NUM_THREADS):
        every = run()
    return one, every


def _cloud(n: int = 400) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(7)
    points = rng.normal(size=(n, 3)) * [0.3, 0.2, 0.1]
    normals = rng.normal(size=(n, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return points, normals, rng.choice(n, 57, replace=False)


def test_spin_images_and_pinpoint_descriptors_do_not_depend_on_threads() -> None:
    points, normals, keys = _cloud()
    for run in (
        lambda: spin_images(points, normals, keys, 0.2, 8, 0.0),
        lambda: local_to_global_spin_images(points, normals, keys),
        lambda: pinpoint_descriptors(points, keys),
    ):
        one, every = on_one_and_all_threads(run)
        assert np.array_equal(one, every)


def test_document_step_does_not_depend_on_threads() -> None:
    rng = np.random.default_rng(8)
    corpus = rng.poisson(0.4, (60, 50)) * rng.integers(0, 2, (60, 50))
    models = [OnlineHDP(50, K=8, T=4, seed=i) for i in range(3)]
    for m in models:
        m.update([to_doc(d) for d in corpus[:20]], 20)
    eb = np.stack([m.elog_beta() for m in models])
    es = np.stack([m.elog_sticks() for m in models])
    docs = Documents.of([to_doc(d) for d in corpus[20:]])
    one, every = on_one_and_all_threads(lambda: doc_e_step(eb, es, docs, 1.0, 4, 40, 1e-4))
    for field in ("var_phi", "phi", "topic_counts", "bound", "iterations"):
        assert np.array_equal(getattr(one, field), getattr(every, field)), field


def test_belief_propagation_on_a_grid_does_not_depend_on_threads() -> None:
    rng = np.random.default_rng(9)
    graph = grid_graph(64, 72)  # 2,304 nodes per colour: swept in parallel on 2 threads
    data = -np.log(rng.dirichlet(np.ones(16), size=64 * 72))
    one, every = on_one_and_all_threads(
        lambda: belief_propagation(data, graph, pruning="dynamic", beta=30)
    )
    assert one.changes == every.changes
    assert np.array_equal(one.labels, every.labels)
    assert np.array_equal(one.live, every.live)


def test_kernels_run_from_several_python_threads_at_once() -> None:
    """The Streamlit app serves sessions on Python threads; the threading layer must
    let them run a parallel kernel at the same time (numba's workqueue would abort)."""
    points, normals, keys = _cloud()
    expected = local_to_global_spin_images(points, normals, keys)
    with ThreadPoolExecutor(4) as pool:
        runs = list(
            pool.map(lambda _: local_to_global_spin_images(points, normals, keys), range(16))
        )
    assert numba.threading_layer() == "omp"
    assert all(np.array_equal(run, expected) for run in runs)
