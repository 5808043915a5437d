import numpy as np

from perception.features import Features
from perception.teacher import experiment_order, run_experiment


class Oracle:
    """Answers right once it has been taught the view's label twice."""

    def __init__(self, truth):
        self.truth, self.seen = truth, {}

    def teach(self, x, label):
        self.seen[label] = self.seen.get(label, 0) + 1

    correct = teach

    def ask(self, x):
        label = self.truth[int(x.bow[0])]
        return (label if self.seen.get(label, 0) >= 2 else None), {}


def _data(n_cat=5, per=40):
    labels = [f"c{i}" for i in range(n_cat) for _ in range(per)]
    feats = [Features(np.array([i]), np.zeros(0)) for i in range(len(labels))]
    return feats, labels


def test_protocol_learns_all_categories_with_oracle():
    feats, labels = _data()
    r = run_experiment(Oracle(labels), feats, labels, seed=0)
    assert r.stop == "lack of data" and r.lc == r.categories == 5
    assert r.aic == 3.0 and r.gca == 1.0
    assert r.qci == sum(3 * n for n in range(1, 6))  # 3n questions per stage
    assert r.curve[-1] == (r.qci, 5, 1.0)


def test_breakpoint_when_never_right():
    feats, labels = _data()

    class Wrong(Oracle):
        def ask(self, x):
            return "nothing", {}

    r = run_experiment(Wrong(labels), feats, labels, seed=1, patience=20)
    assert r.stop in ("breakpoint", "out of views") and r.lc == 0 and r.gca == 0.0


def test_same_order_for_every_method():
    _, labels = _data()
    assert experiment_order(labels, 3) == experiment_order(labels, 3)
