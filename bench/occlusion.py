"""Occlusion experiment of thesis §6.5.3.1 (Table 6.4) on the synthetic views.

Train on complete views only; test on the held-out complete views and on the
same views rotated at random and cut by a plane
(:func:`perception.recognise.occlusion_cut`). K-fold cross-validation grouped by
object instance: every (category, instance) goes to one fold (instances are
shuffled within each category and dealt round-robin over the folds, so each
fold holds about ``categories × per_category / folds`` instances from most
categories). Methods, all in the same run on the same folds:

* ``parts_aabl`` — part segmentation with the local-to-global descriptor →
  one-object interpretation + SDT-BP clean-up → part facts → AABL
  (:class:`perception.recognise.Recogniser`, thesis §6.5.3);
* ``local_hdp`` — whole-object Local-HDP over a spin-image dictionary
  (chapter 4, the thesis's Table 6.4 peer);
* ``good_nn`` — GOOD descriptor + nearest neighbour;
* ``parts_aabl_local`` — an extension beyond the thesis: ``parts_aabl`` with
  *local* spin images (support = ``LOCAL_SUPPORT`` × the view extent, as the
  whole-object Local-HDP's) instead of the local-to-global ones, so that a cut
  changes mainly the keypoints near it (``--no-extension`` skips it).

``--voxel`` sets the part recognisers' keypoint voxel (a fraction of the unit;
the default is :class:`perception.parts.PartConfig`'s, chosen on camera views).

``--scale model`` (the default) normalises every cloud to unit extent before
the rotation and cut (as ShapeNet's models are normalised as complete objects
before §6.5.3.1 cuts them; chapter 4's Table 4.1 likewise sizes Local-HDP's
descriptors in fixed lengths) and gives every method that unit for its voxel
size and spin-image support (``DescriptorConfig.unit``, ``PartConfig.unit``);
with ``--scale visible`` each method measures the visible cloud's extent,
which the cut changes too. GOOD is scale-free either way.

``--clouds complete`` runs the same protocol on whole models sampled evenly
over their surface (:func:`perception.synthetic.generate_complete`; ``--views``
is then the number of samples per instance), the kind of cloud of the thesis's
ShapeNet experiment; the default is single camera views. Whole models carry
their surface normals (:attr:`perception.synthetic.View.normals`), which every
method's spin images use and the cut rotates with the points; ``--normals
estimated`` drops them, so that every method estimates them by PCA as on camera
views (the protocol of the runs before stop 16).

Output JSON: ``{"complete": {method: accuracy}, "occluded": {method: accuracy},
"std": ..., "confusions": {set: {method: {"true → predicted": count}}},
"by_visibility": {group: {"n": clouds, method: accuracy}}, "per_fold": [...],
"protocol": {...}, "seconds": ...}`` (accuracies are means over folds). Each fold
lists its clouds with every method's prediction and, for the cut ones, the share
of each part's points the cut kept. ``by_visibility`` splits the cut clouds into
those that kept at least ``CUT_AWAY`` of every part's points and those that lost
a part (accuracy over the clouds of all folds): the thesis's argument for parts
is that "a handle like a mug" still shows when the rest is hidden (§6.5.3).
``--plots DIR`` draws the confusion matrices of the cut clouds
(``DIR/occlusion_confusion.png``).

    python bench/occlusion.py --json bench/occlusion.json [--folds 10 --per-category 6]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

# Run as a script, this folder (holding bench/perception.py) would shadow the package.
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from perception.bow import build_dictionary  # noqa: E402
from perception.evaluate import describe, draw_confusion  # noqa: E402
from perception.features import DescriptorConfig  # noqa: E402
from perception.keypoints import view_extent  # noqa: E402
from perception.local_hdp import LocalHDP  # noqa: E402
from perception.parts import PartConfig, PartSegmenter  # noqa: E402
from perception.peers import NearestNeighbour  # noqa: E402
from perception.recognise import Recogniser, occlusion_cut  # noqa: E402
from perception.synthetic import CATEGORIES, CLOUDS, View  # noqa: E402

METHODS = ("parts_aabl", "parts_aabl_local", "local_hdp", "good_nn")
LOCAL_SUPPORT = 0.25
"""Spin-image support (fraction of the extent) of the ``parts_aabl_local`` extension."""
CUT_AWAY = 0.1
"""A part is cut away when the cut keeps less than this share of its points."""


def _recognisers(
    unit: float | None, voxel: float = PartConfig.voxel, extension: bool = True
) -> dict[str, Recogniser]:
    """``parts_aabl`` and (with ``extension``) the ``parts_aabl_local`` extension,
    sizes relative to ``unit``, keypoints on a grid of ``voxel`` × ``unit``."""
    configs = {"parts_aabl": PartConfig(pinpoint=False, unit=unit, voxel=voxel)}
    if extension:
        configs["parts_aabl_local"] = PartConfig(
            pinpoint=False, spin_support=LOCAL_SUPPORT, unit=unit, voxel=voxel
        )
    return {m: Recogniser(segmenter=PartSegmenter(config=c)) for m, c in configs.items()}


def normalised(view: View) -> View:
    """The view scaled to unit extent (ShapeNet-style normalisation of the whole model)."""
    return dataclasses.replace(view, points=view.points / view_extent(view.points))


def occluded(view: View, rng: np.random.Generator) -> View:
    """The view rotated and cut (:func:`perception.recognise.occlusion_cut`); its
    part labels and normals, if any, follow the points it keeps."""
    rotation, keep = occlusion_cut(view.points, rng)
    normals = None if view.normals is None else (view.normals @ rotation)[keep]
    points = (view.points @ rotation)[keep]
    return dataclasses.replace(view, points=points, parts=view.parts[keep], normals=normals)


def part_shares(view: View, cut: View) -> dict[str, float]:
    """Share of each of ``view``'s parts' points that ``cut`` (its occluded copy) kept."""
    before = np.bincount(view.parts, minlength=len(view.part_names))
    after = np.bincount(cut.parts, minlength=len(view.part_names))
    return {
        name: round(float(after[i] / before[i]), 3)
        for i, name in enumerate(view.part_names)
        if before[i]
    }


console = Console(stderr=True)


def fold_of(views: list[View], folds: int, rng: np.random.Generator) -> dict[tuple, int]:
    """Fold of each (category, instance): shuffled per category, dealt round-robin
    over the folds continuing from one category to the next."""
    out: dict[tuple, int] = {}
    k = 0
    for cat in dict.fromkeys(v.category for v in views):
        instances = sorted({v.instance for v in views if v.category == cat})
        for inst in rng.permutation(instances):
            out[(cat, int(inst))] = k % folds
            k += 1
    return out


def run_fold(
    train: list[View],
    tests: dict[str, list[View]],
    recognisers: dict[str, Recogniser],
    step,
    unit: float | None = None,
) -> dict[str, dict[str, float]]:
    """Teach every method ``train`` (the part methods are the fresh
    ``recognisers``, :func:`_recognisers`); accuracy of each on each test set.
    ``unit``: the known length unit of every method's relative sizes (``None``:
    each cloud's visible extent)."""
    config = DescriptorConfig(unit=unit)
    for v in train:
        for rec in recognisers.values():
            rec.teach_view(v)
    step()
    described = describe(train, config)
    dictionary = build_dictionary(described.spins)
    hdp, nn = LocalHDP(dictionary.size), NearestNeighbour("good")
    for x, y in zip(described.features(dictionary), described.labels, strict=True):
        hdp.teach(x, y)
        nn.teach(x, y)
    step()
    out: dict[str, dict] = {}
    for name, views in tests.items():
        d = describe(views, config)
        predicted: dict[str, list[str]] = {m: [] for m in recognisers}
        for v in views:
            for m, rec in recognisers.items():
                predicted[m].append(rec.see(v.points, normals=v.normals).category)
            step()
        xs = d.features(dictionary)
        predicted["local_hdp"] = [hdp.ask(x)[0] for x in xs]
        predicted["good_nn"] = [nn.ask(x)[0] for x in xs]
        out[name] = {
            m: float(np.mean([p == v.category for p, v in zip(ps, views, strict=True)]))
            for m, ps in predicted.items()
        }
        out[name]["n"] = len(views)
        out[name]["clouds"] = [
            {
                "category": v.category,
                "instance": v.instance,
                "view": v.view,
                "predicted": {m: ps[i] for m, ps in predicted.items()},
            }
            for i, v in enumerate(views)
        ]
    return out


def confusions(per_fold: list[dict], key: str, methods: list[str]) -> dict[str, dict[str, int]]:
    """Per method, the count of each ``true → predicted`` error over the folds' ``key`` clouds."""
    clouds = [c for r in per_fold for c in r[key]["clouds"]]
    out = {}
    for m in methods:
        errors = [
            f"{c['category']} → {c['predicted'][m]}"
            for c in clouds
            if c["predicted"][m] != c["category"]
        ]
        out[m] = dict(sorted(Counter(errors).items(), key=lambda pc: (-pc[1], pc[0])))
    return out


def by_visibility(per_fold: list[dict], methods: list[str]) -> dict[str, dict[str, float]]:
    """Accuracy on the cut clouds that kept every part (≥ ``CUT_AWAY`` of its points)
    and on those that lost one, over the clouds of all folds."""
    clouds = [c for r in per_fold for c in r["occluded"]["clouds"]]
    groups = {
        "every part kept": [c for c in clouds if min(c["part_shares"].values()) >= CUT_AWAY],
        "a part cut away": [c for c in clouds if min(c["part_shares"].values()) < CUT_AWAY],
    }
    return {
        group: {"n": len(cs)}
        | {
            m: round(float(np.mean([c["predicted"][m] == c["category"] for c in cs])), 4)
            for m in methods
        }
        for group, cs in groups.items()
        if cs
    }


def plot_confusions(per_fold: list[dict], methods: list[str], categories: list[str], path: Path):
    """One confusion matrix of the cut clouds per method, two to a row (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    clouds = [c for r in per_fold for c in r["occluded"]["clouds"]]
    answered = all(p is not None for c in clouds for p in c["predicted"].values())
    extra = [] if answered else ["(no answer)"]
    index = {c: i for i, c in enumerate(categories)} | {None: len(categories)}
    cols = min(len(methods), 2)
    rows = -(-len(methods) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6.5 * cols, 6 * rows), squeeze=False)
    for ax in axes.flat[len(methods) :]:
        ax.set_axis_off()
    for ax, m in zip(axes.flat, methods, strict=False):
        confusion = np.zeros((len(categories), len(categories) + len(extra)), dtype=int)
        for c in clouds:
            confusion[index[c["category"]], index[c["predicted"][m]]] += 1
        accuracy = np.trace(confusion) / max(confusion.sum(), 1)
        title = f"{m}, cut clouds of all folds (pooled accuracy {accuracy:.3f})"
        draw_confusion(ax, confusion, categories, title, extra)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def summary_table(summary: dict, methods: list[str]) -> Table:
    """Accuracies (mean ± std over folds), the gap to the whole-object peer under the
    cut, the split by visible parts and each method's most common errors on cut clouds."""
    t = Table(title="Occlusion (thesis Table 6.4): trained on complete clouds")
    groups = list(summary["by_visibility"])
    columns = ("method", "complete", "occluded", "− local_hdp", *groups, "top errors, cut")
    for col in columns:
        t.add_column(col, justify="left" if col in ("method", columns[-1]) else "right")
    for m in methods:
        acc = [
            f"{summary[k][m]:.3f} ± {summary['std'][k][m]:.3f}" for k in ("complete", "occluded")
        ]
        gap = 100 * (summary["occluded"][m] - summary["occluded"]["local_hdp"])
        split = [f"{summary['by_visibility'][g][m]:.3f}" for g in groups]
        errors = list(summary["confusions"]["occluded"][m].items())[:3]
        top = ", ".join(f"{pair} {n}" for pair, n in errors)
        t.add_row(m, *acc, f"{gap:+.1f}", *split, top)
    counts = [f"n = {summary['by_visibility'][g]['n']}" for g in groups]
    t.add_row("clouds", "", "", "", *counts, "", style="dim")
    return t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", required=True)
    ap.add_argument("--folds", type=int, default=10)
    ap.add_argument("--per-category", type=int, default=6)
    ap.add_argument("--views", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--categories", default=",".join(CATEGORIES))
    ap.add_argument(
        "--clouds",
        choices=tuple(CLOUDS),
        default="views",
        help="single camera views, or whole models sampled evenly (ShapeNet-style, §6.5)",
    )
    ap.add_argument(
        "--scale",
        choices=("visible", "model"),
        default="model",
        help="size descriptors by each visible cloud's extent, or normalise the complete "
        "clouds to unit extent before the cut and use that unit (ShapeNet-style)",
    )
    ap.add_argument(
        "--normals",
        choices=("surface", "estimated"),
        default="surface",
        help="whole models: use their surface normals, or drop them and estimate by PCA",
    )
    ap.add_argument(
        "--voxel",
        type=float,
        default=PartConfig.voxel,
        help="keypoint voxel of the part recognisers, a fraction of the unit",
    )
    ap.add_argument(
        "--no-extension",
        dest="extension",
        action="store_false",
        help="skip parts_aabl_local (an extension beyond the thesis)",
    )
    ap.add_argument("--plots", help="directory for the confusion matrices (PNG)")
    a = ap.parse_args()
    start = time.perf_counter()
    categories = a.categories.split(",")
    views = CLOUDS[a.clouds](categories, a.per_category, a.views, seed=a.seed)
    if a.normals == "estimated":
        views = [dataclasses.replace(v, normals=None) for v in views]
    unit = None
    if a.scale == "model":
        views, unit = [normalised(v) for v in views], 1.0
    rng = np.random.default_rng(a.seed)
    folds = fold_of(views, a.folds, rng)
    per_fold = []
    columns = (
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total}"),
        TimeElapsedColumn(),
    )
    total = 2 * a.folds + 2 * len(views)  # two teaching steps per fold, two tests per view
    with Progress(*columns, console=console) as progress:
        task = progress.add_task("occlusion", total=total)
        for k in range(a.folds):
            t0 = time.perf_counter()
            progress.update(task, description=f"fold {k + 1}/{a.folds}")
            test = [v for v in views if folds[(v.category, v.instance)] == k]
            train = [v for v in views if folds[(v.category, v.instance)] != k]
            tests = {"complete": test, "occluded": [occluded(v, rng) for v in test]}
            recognisers = _recognisers(unit, a.voxel, a.extension)
            r = run_fold(train, tests, recognisers, lambda: progress.advance(task), unit)
            for cloud, v, cut in zip(r["occluded"]["clouds"], test, tests["occluded"], strict=True):
                cloud["part_shares"] = part_shares(v, cut)
            r["seconds"] = round(time.perf_counter() - t0, 1)
            per_fold.append(r)
            methods = [m for m in METHODS if m in r["complete"]]
            acc = "  ".join(
                f"{s}: " + " ".join(f"{m} {r[s][m]:.2f}" for m in methods)
                for s in ("complete", "occluded")
            )
            progress.console.print(f"fold {k + 1}: {acc} ({r['seconds']:.0f} s)")
    summary: dict = {
        key: {m: round(float(np.mean([r[key][m] for r in per_fold])), 4) for m in methods}
        for key in ("complete", "occluded")
    }
    summary["std"] = {
        key: {m: round(float(np.std([r[key][m] for r in per_fold])), 4) for m in methods}
        for key in ("complete", "occluded")
    }
    summary["confusions"] = {key: confusions(per_fold, key, methods) for key in tests}
    summary["by_visibility"] = by_visibility(per_fold, methods)
    summary["per_fold"] = per_fold
    summary["protocol"] = vars(a) | {"categories": len(categories), "views_total": len(views)}
    summary["seconds"] = round(time.perf_counter() - start, 1)
    Console(width=160).print(summary_table(summary, methods))
    print(f"{summary['seconds']:.0f} s; written to {a.json}")
    with open(a.json, "w") as fh:
        json.dump(summary, fh, indent=1)
    if a.plots is not None:
        plots = Path(a.plots)
        plots.mkdir(parents=True, exist_ok=True)
        plot_confusions(per_fold, methods, categories, plots / "occlusion_confusion.png")


if __name__ == "__main__":
    main()
