"""Offline and open-ended evaluation of Local-HDP and its peers (thesis §4.4).

* :func:`offline_cv` — k-fold cross-validation repeated over permutations of
  the data (§4.4.2), folds grouped by object instance (no view of a test
  object is ever taught), one dictionary per fold from half of that fold's
  training views (§4.3.3); accuracy per method (mean and per permutation) and
  Local-HDP's confusion matrix.
* :func:`open_ended` — repeated simulated-teacher experiments
  (:mod:`perception.teacher`) with one shared dictionary built from a disjoint
  set of views; the same category / view order for every method.
* :func:`plot_confusion`, :func:`plot_open_ended` — the PNGs (Fig. 4.6 style);
  :func:`draw_confusion` draws one matrix on given axes.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from rich.progress import Progress

from learners.plots import pyplot
from perception.bow import Dictionary, build_dictionary
from perception.features import DescriptorConfig, Features, view_good, view_spin_images
from perception.local_hdp import LocalHDP
from perception.peers import LocalLDA, NearestNeighbour, SharedHDP
from perception.synthetic import View
from perception.teacher import ExperimentResult, Learner, run_experiment

METHODS: dict[str, Callable[[int], Learner]] = {
    "local_hdp": lambda v: LocalHDP(v),
    "bow_nn": lambda v: NearestNeighbour("bow"),
    "good_nn": lambda v: NearestNeighbour("good"),
    "shared_hdp": lambda v: SharedHDP(v),
    "local_lda": lambda v: LocalLDA(v),
}


@dataclass(frozen=True)
class Described:
    """Spin images and GOOD vectors of a list of views, with their labels."""

    spins: list[np.ndarray]
    goods: list[np.ndarray]
    labels: list[str]
    groups: list[int]

    def features(self, dictionary: Dictionary) -> list[Features]:
        return [
            Features(dictionary.encode(s), g) for s, g in zip(self.spins, self.goods, strict=True)
        ]


def describe(
    views: Sequence[View],
    config: DescriptorConfig | None = None,
    progress: Progress | None = None,
) -> Described:
    """Run the feature layer on every view (with a progress bar when given)."""
    config = config or DescriptorConfig()
    task = progress.add_task("descriptors", total=len(views)) if progress else None
    spins, goods = [], []
    for v in views:
        spins.append(view_spin_images(v.points, config, v.normals))
        goods.append(view_good(v.points, config))
        if progress is not None:
            progress.advance(task)
    cats = sorted({v.category for v in views})
    groups = [cats.index(v.category) * 100000 + v.instance for v in views]
    return Described(spins, goods, [v.category for v in views], groups)


def _folds(groups: Sequence[int], k: int, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    uniq = np.array(sorted(set(groups)))
    fold_of = {g: i % k for i, g in enumerate(uniq[rng.permutation(len(uniq))])}
    g = np.array([fold_of[x] for x in groups])
    return [np.flatnonzero(g == f) for f in range(k)]


@dataclass
class OfflineResult:
    """Accuracy per method (mean over permutations), each permutation's accuracy,
    and Local-HDP's confusion matrix summed over permutations."""

    accuracy: dict[str, float]
    confusion: np.ndarray
    categories: list[str]
    per_permutation: dict[str, list[float]]

    @property
    def std(self) -> dict[str, float]:
        """Population standard deviation of each method's accuracy over permutations."""
        return {m: float(np.std(a)) for m, a in self.per_permutation.items()}


def offline_cv(
    data: Described,
    methods: Sequence[str] = tuple(METHODS),
    folds: int = 10,
    dictionary_size: int = 90,
    seed: int = 0,
    progress: Progress | None = None,
    permutations: int = 10,
) -> OfflineResult:
    """k-fold cross-validation, repeated over ``permutations`` orderings of the data.

    Thesis §4.4.2: online variational inference is stochastic, so "the order of
    the data instances has been permuted 10 times and for each permutation,
    10-fold cross-validation has been used", results averaged. Permutation p
    draws a fresh instance-grouped split and teaching order from ``seed + p``;
    fold f of it builds its dictionary with seed ``seed + 1000 p + f`` (p = 0 is
    the single-permutation protocol). Every method is taught in the same order
    and tested on the same folds; each learner is taught once per fold.
    """
    cats = sorted(set(data.labels))
    confusion = np.zeros((len(cats), len(cats)), dtype=int)
    per_perm: dict[str, list[float]] = {m: [] for m in methods}
    task = progress.add_task("offline folds", total=folds * permutations) if progress else None
    n = len(data.labels)
    for p in range(permutations):
        right = dict.fromkeys(methods, 0)
        rng = np.random.default_rng(seed + p)
        for f, test in enumerate(_folds(data.groups, folds, seed + p)):
            train = np.setdiff1d(np.arange(n), test)
            dic_seed = seed + 1000 * p + f
            dic = build_dictionary([data.spins[i] for i in train], dictionary_size, seed=dic_seed)
            feats = data.features(dic)
            order = train[rng.permutation(len(train))]
            for name in methods:
                learner = METHODS[name](dic.size)
                for i in order:
                    learner.teach(feats[i], data.labels[i])
                for i in test:
                    guess = learner.ask(feats[i])[0]
                    right[name] += guess == data.labels[i]
                    if name == "local_hdp":
                        confusion[cats.index(data.labels[i]), cats.index(guess)] += 1
            if progress is not None:
                progress.advance(task)
        for m in methods:
            per_perm[m].append(right[m] / n)
    mean = {m: float(np.mean(a)) for m, a in per_perm.items()}
    return OfflineResult(mean, confusion, cats, per_perm)


def open_ended(
    data: Described,
    dictionary: Dictionary,
    methods: Sequence[str] = tuple(METHODS),
    experiments: int = 10,
    seed: int = 0,
    progress: Progress | None = None,
) -> dict[str, list[ExperimentResult]]:
    """``experiments`` simulated-teacher runs per method (experiment e uses order seed + e)."""
    feats = data.features(dictionary)
    out: dict[str, list[ExperimentResult]] = {m: [] for m in methods}
    for name in methods:
        task = progress.add_task(f"open-ended {name}", total=experiments) if progress else None
        for e in range(experiments):
            learner = METHODS[name](dictionary.size)
            out[name].append(run_experiment(learner, feats, data.labels, seed + e))
            if progress is not None:
                progress.advance(task)
    return out


def summarise(results: dict[str, list[ExperimentResult]]) -> dict[str, dict[str, float]]:
    """Means over experiments, as Table 4.4."""
    return {
        m: {
            "lc": float(np.mean([r.lc for r in rs])),
            "categories": float(np.mean([r.categories for r in rs])),
            "gca": float(np.mean([r.gca for r in rs])),
            "aic": float(np.mean([r.aic for r in rs])),
            "qci": float(np.mean([r.qci for r in rs])),
            "all_learned": float(np.mean([r.lc == r.categories for r in rs])),
        }
        for m, rs in results.items()
    }


def draw_confusion(
    ax, confusion: np.ndarray, categories: Sequence[str], title: str, answers: Sequence[str] = ()
) -> None:
    """A confusion matrix (rows true, columns predicted) with its counts, on ``ax``;
    ``answers`` names extra columns beyond the categories (e.g. no answer)."""
    ax.imshow(confusion, cmap="Blues")
    columns = [*categories, *answers]
    ax.set_xticks(range(len(columns)), columns, rotation=60, ha="right")
    ax.set_yticks(range(len(categories)), categories)
    dark = confusion.max() / 2
    for (r, c), v in np.ndenumerate(confusion):
        if v:
            colour = "white" if v > dark else "black"
            ax.text(c, r, str(v), ha="center", va="center", fontsize=7, color=colour)
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")
    ax.set_title(title, fontsize=9)


def plot_confusion(result: OfflineResult, path: str) -> None:
    """Local-HDP's offline confusion matrix, summed over the permutations (PNG)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 6))
    perms = len(result.per_permutation["local_hdp"])
    draw_confusion(
        ax,
        result.confusion,
        result.categories,
        f"Local-HDP offline confusion, {perms} permutation(s) summed "
        f"(mean accuracy {result.accuracy['local_hdp']:.3f})",
    )
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_open_ended(results: dict[str, list[ExperimentResult]], path: str) -> None:
    """Fig. 4.6: per method, learned categories vs questions and GCA vs learned categories."""
    plt = pyplot()
    fig, axes = plt.subplots(len(results), 2, figsize=(10, 2.6 * len(results)), squeeze=False)
    for row, (name, runs) in zip(axes, results.items(), strict=True):
        for e, r in enumerate(runs):
            q, lc, acc = np.array(r.curve).T
            row[0].plot(q, lc, lw=1, label=f"exp {e + 1}")
            row[1].plot(lc, acc, lw=1)
        row[0].set_title(f"{name}: learned categories vs question/correction iterations")
        row[0].set_xlabel("#QCI")
        row[0].set_ylabel("#LC")
        row[1].set_title(f"{name}: global accuracy vs learned categories")
        row[1].set_xlabel("#LC")
        row[1].set_ylabel("GCA")
        row[1].set_ylim(0, 1)
    axes[0, 0].legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def latency(dictionary: Dictionary, seed: int = 7, repeats: int = 3) -> dict[str, float]:
    """Median wall time (ms) of the full teach and ask paths of
    :class:`perception.agent.PerceptionAgent` (feature layer + Local-HDP) on
    synthetic views of about 2,000 points, with every category already taught
    three views (so ask scores all categories)."""
    import time

    from perception.agent import PerceptionAgent
    from perception.synthetic import generate_dataset

    views = generate_dataset(per_category=1, views=3 + repeats, seed=seed, target_points=2700)
    agent = PerceptionAgent.new(dictionary)
    teach_ms, ask_ms = [], []
    for v in views:
        t = time.perf_counter()
        if v.view < 3:
            agent.teach(v.points, v.category)
            teach_ms.append(1000 * (time.perf_counter() - t))
        else:
            agent.ask(v.points)
            ask_ms.append(1000 * (time.perf_counter() - t))
    return {
        "teach": float(np.median(teach_ms)),
        "ask": float(np.median(ask_ms)),
        "points": float(np.mean([len(v.points) for v in views])),
    }


@dataclass(frozen=True)
class EvalPlan:
    """Sizes of a full evaluation (the bench defaults; tests use small ones)."""

    offline_per_category: int = 11
    offline_views: int = 3
    open_per_category: int = 6
    open_views: int = 8
    folds: int = 10
    experiments: int = 10
    dictionary_size: int = 90
    seed: int = 0
    permutations: int = 10


def full_evaluation(
    plan: EvalPlan, out_dir: str | None = None, progress: Progress | None = None
) -> dict:
    """Offline CV, open-ended runs and latency; the ``--json`` document of the issue
    (``offline``, ``open_ended``, ``latency_ms``); PNGs go to ``out_dir`` when given."""
    from perception.synthetic import generate_dataset

    s = plan.seed
    offline_views = generate_dataset(None, plan.offline_per_category, plan.offline_views, s + 1)
    off = offline_cv(
        describe(offline_views, progress=progress),
        folds=plan.folds,
        dictionary_size=plan.dictionary_size,
        seed=s,
        progress=progress,
        permutations=plan.permutations,
    )
    dict_views = generate_dataset(None, 3, 3, s + 99)
    dic = build_dictionary(describe(dict_views, progress=progress).spins, plan.dictionary_size, s)
    open_data = describe(
        generate_dataset(None, plan.open_per_category, plan.open_views, s + 2), progress=progress
    )
    runs = open_ended(open_data, dic, experiments=plan.experiments, seed=s, progress=progress)
    if out_dir is not None:
        from pathlib import Path

        Path(out_dir).mkdir(parents=True, exist_ok=True)
        plot_confusion(off, f"{out_dir}/confusion_local_hdp.png")
        plot_open_ended(runs, f"{out_dir}/open_ended.png")
    return {
        "offline": {
            m: {"accuracy": a, "std": off.std[m], "per_permutation": off.per_permutation[m]}
            for m, a in off.accuracy.items()
        },
        "open_ended": summarise(runs),
        "experiments": {m: [r.summary() for r in rs] for m, rs in runs.items()},
        "latency_ms": latency(dic, seed=s + 7),
        "plan": plan.__dict__,
    }
