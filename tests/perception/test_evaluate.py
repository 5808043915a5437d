"""Offline cross-validation repeated over permutations of the data (thesis §4.4.2)."""

import numpy as np
import pytest

import perception.evaluate as ev
from perception.synthetic import generate_dataset


@pytest.fixture(scope="module")
def tiny():
    views = generate_dataset(["mug", "bowl", "knife"], per_category=3, views=2, seed=5)
    return ev.describe(views)


class Spy:
    """Records which views (by GOOD vector) it is taught, in order, and asked."""

    log: list[tuple[str, list[bytes], list[bytes]]] = []

    def __init__(self, name: str):
        self.taught: list[bytes] = []
        self.asked: list[bytes] = []
        Spy.log.append((name, self.taught, self.asked))

    def teach(self, x, label):
        self.taught.append(x.good.tobytes())

    def correct(self, x, label):
        self.teach(x, label)

    def ask(self, x):
        self.asked.append(x.good.tobytes())
        return "mug", {}


def test_offline_cv_averages_permutations(tiny, monkeypatch):
    Spy.log = []
    monkeypatch.setitem(ev.METHODS, "spy_a", lambda v: Spy("spy_a"))
    monkeypatch.setitem(ev.METHODS, "spy_b", lambda v: Spy("spy_b"))
    methods = ("local_hdp", "bow_nn", "spy_a", "spy_b")
    res = ev.offline_cv(tiny, methods, folds=3, dictionary_size=15, seed=0, permutations=2)

    n = len(tiny.labels)
    for m in methods:
        assert len(res.per_permutation[m]) == 2
        assert res.accuracy[m] == pytest.approx(np.mean(res.per_permutation[m]))
        assert res.std[m] == pytest.approx(np.std(res.per_permutation[m]))
    assert res.confusion.sum() == 2 * n  # Local-HDP's confusion summed over permutations
    assert res.per_permutation["spy_a"] == [tiny.labels.count("mug") / n] * 2

    # 2 permutations × 3 folds, one spy_a and one spy_b learner per fold, same data for both
    a = [(t, s) for name, t, s in Spy.log if name == "spy_a"]
    b = [(t, s) for name, t, s in Spy.log if name == "spy_b"]
    assert len(a) == 6 and a == b
    everyone = {g.tobytes() for g in tiny.goods}
    assert len(everyone) == n
    splits = []
    for p in range(2):
        folds = a[3 * p : 3 * p + 3]
        tested = [s for _, s in folds]
        assert sorted(x for s in tested for x in s) == sorted(everyone)  # each view tested once
        for taught, asked in folds:
            assert set(taught) == everyone - set(asked) and len(taught) == n - len(asked)
        splits.append(({frozenset(s) for s in tested}, [t for t, _ in folds]))
    # a fresh split and a fresh teaching order in each permutation
    assert splits[0][0] != splits[1][0]
    assert splits[0][1] != splits[1][1]

    # permutation p is the single-permutation protocol with seed + p (up to the dictionary seed)
    one = ev.offline_cv(tiny, ("spy_a",), folds=3, dictionary_size=15, seed=1, permutations=1)
    assert one.per_permutation["spy_a"] == res.per_permutation["spy_a"][1:]
    assert [(t, s) for name, t, s in Spy.log[-3:]] == a[3:]
