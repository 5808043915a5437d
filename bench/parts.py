"""Part segmentation benchmark of thesis §6.5.1–6.5.2 on the synthetic views.

* Offline (Table 6.2 style): 2-fold cross-validation by object instance; every
  test view is segmented with its category known; mIoU per category (ShapeNet
  convention) raw and after the SDT-BP clean-up
  (:func:`perception.recognise.cleanup`), per-part IoU, time per object.
* Open-ended (Table 6.3 style): :func:`perception.part_teacher.run_part_experiment`,
  10 experiments with different category/view orders (τ = 0.75, window 3n),
  on a pool of 10 instances × 10 views per category (so that the teacher's
  100-iteration breakpoint, not the pool, ends a failing experiment); every
  prediction's mIoU is also measured after the SDT-BP clean-up (the teacher
  still judges the raw one); again with the frame-search extension, reported apart.
* The same offline protocol with ``PartConfig(frame_search=True)`` (an
  extension beyond the thesis, see :mod:`perception.parts`), reported apart.
* The Local-LDA peer (Table 6.3a, :class:`perception.part_peers.LocalLDAParts`)
  on the same folds and, open-ended, the same category/view orders.
* Learning curve (Fig. 6.10 style): offline mIoU against the number n of
  training views per category, n ∈ {1, 2, 4, max}.
* Fig. 6.9 style renderings: segmented test views coloured by predicted part,
  wrongly labelled points in red.

The offline and curve data are seed ``--seed`` (0), the open-ended data seed
``--oe-seed`` (2); parameters were chosen on seed 1 only. ``--clouds complete``
runs everything on whole models sampled evenly over their surface
(:func:`perception.synthetic.generate_complete`, the kind of cloud of the
thesis's ShapeNet experiments; ``--views`` / ``--oe-views`` then count samples
per instance) instead of single camera views; those carry their surface
normals, which ``--normals estimated`` drops (PCA estimates instead, the
protocol before stop 16). ``--voxel`` sets the keypoint voxel (fraction of the
extent) of every configuration.

    python bench/parts.py --json bench/parts.json --plots bench/parts_plots
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

# Run as a script, this folder (holding bench/perception.py) would shadow the package.
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.progress import Progress  # noqa: E402
from rich.table import Table  # noqa: E402

from perception.part_peers import LocalLDAParts  # noqa: E402
from perception.part_teacher import run_part_experiment, summarise  # noqa: E402
from perception.parts import PartConfig, PartSegmenter, mean_iou, part_iou  # noqa: E402
from perception.recognise import cleanup  # noqa: E402
from perception.render import Drawn, render_segmentations  # noqa: E402
from perception.synthetic import CATEGORIES, CLOUDS, View  # noqa: E402

console = Console(width=110)
DEFAULT = PartConfig()


def _truth(view: View) -> list[str]:
    return [view.part_names[i] for i in view.parts]


def _folds(views: list[View], per_category: int, folds: int, seed: int) -> list[tuple[list, list]]:
    rng = np.random.default_rng(seed)
    fold_of = {c: rng.permutation(per_category) % folds for c in CATEGORIES}
    return [
        (
            [v for v in views if fold_of[v.category][v.instance] != k],
            [v for v in views if fold_of[v.category][v.instance] == k],
        )
        for k in range(folds)
    ]


def _train(views: list[View], config: PartConfig = DEFAULT, kind=PartSegmenter) -> PartSegmenter:
    seg = kind(config)
    for v in views:
        seg.teach_view(v)
    return seg


def offline(
    splits, progress: Progress, config: PartConfig = DEFAULT, kind=PartSegmenter
) -> tuple[dict, list]:
    """Per-category and per-part IoU, raw and cleaned, and seconds per object."""
    raw: dict[str, list[float]] = {}
    clean: dict[str, list[float]] = {}
    parts: dict[str, list[float]] = {}
    t_seg, t_clean, t_teach, n_teach = [], [], 0.0, 0
    shown: list = []
    name = "offline 2-fold" + _variant(config, kind)
    task = progress.add_task(name, total=sum(len(te) for _, te in splits))
    for train, test in splits:
        start = time.perf_counter()
        seg = _train(train, config, kind)
        t_teach += time.perf_counter() - start
        n_teach += len(train)
        for v in test:
            start = time.perf_counter()
            s = seg.segment(v.points, v.category, v.normals)
            t_seg.append(time.perf_counter() - start)
            start = time.perf_counter()
            c = cleanup(v.points, s)
            t_clean.append(time.perf_counter() - start)
            truth = _truth(v)
            pred = [p for _, p in s.point_parts()]
            iou = part_iou(truth, pred, v.part_names)
            raw.setdefault(v.category, []).append(float(np.mean(list(iou.values()))))
            ciou = part_iou(truth, [p for _, p in c.point_parts()], v.part_names)
            clean.setdefault(v.category, []).append(float(np.mean(list(ciou.values()))))
            for p, x in iou.items():
                parts.setdefault(f"{v.category}/{p}", []).append(x)
            if v.view == 0 and all(u.category != v.category for u, _ in shown):
                shown.append((v, pred))
            progress.advance(task)
    per_cat = {c: {"raw": float(np.mean(raw[c])), "cleanup": float(np.mean(clean[c]))} for c in raw}
    out = {
        "miou": float(np.mean([x["raw"] for x in per_cat.values()])),
        "miou_cleanup": float(np.mean([x["cleanup"] for x in per_cat.values()])),
        "per_category": per_cat,
        "per_part": {p: float(np.mean(x)) for p, x in parts.items()},
        "seconds_per_object": {
            "teach": t_teach / max(n_teach, 1),
            "segment": float(np.mean(t_seg)),
            "cleanup": float(np.mean(t_clean)),
        },
        "test_views": len(t_seg),
    }
    return out, shown


def curve(
    splits, sizes: list[int], seed: int, progress: Progress, config: PartConfig = DEFAULT
) -> dict[str, float]:
    """Offline mIoU (mean over categories) with n training views per category."""
    rng = np.random.default_rng(seed)
    out = {}
    task = progress.add_task("learning curve", total=len(sizes) * len(splits))
    for n in sizes:
        per_cat: dict[str, list[float]] = {}
        for train, test in splits:
            by_cat: dict[str, list[View]] = {}
            for v in train:
                by_cat.setdefault(v.category, []).append(v)
            chosen = [
                vs[i] for vs in by_cat.values() for i in rng.permutation(len(vs))[: n or None]
            ]
            seg = _train(chosen, config)
            for v in test:
                s = seg.segment(v.points, v.category, v.normals)
                iou = part_iou(_truth(v), [p for _, p in s.point_parts()], v.part_names)
                per_cat.setdefault(v.category, []).append(float(np.mean(list(iou.values()))))
            progress.advance(task)
        out["max" if n == 0 else str(n)] = float(np.mean([np.mean(x) for x in per_cat.values()]))
    return out


def _variant(config: PartConfig, kind) -> str:
    return (" (frame search)" if config.frame_search else "") + (
        " (Local-LDA)" if kind is LocalLDAParts else ""
    )


def open_ended(
    views: list[View],
    experiments: int,
    patience: int,
    progress: Progress,
    config=DEFAULT,
    kind=PartSegmenter,
):
    name = "open-ended" + _variant(config, kind)
    task = progress.add_task(name, total=experiments)
    results = []
    for e in range(experiments):
        start = time.perf_counter()
        res = run_part_experiment(kind(config), views, seed=e, patience=patience, clean=cleanup)
        results.append((res, time.perf_counter() - start))
        progress.advance(task)
    return results


def _render(shown, directory: Path) -> list[str]:
    """Fig. 6.9 style: each object coloured by predicted part, wrong points red."""
    objects = []
    for v, pred in sorted(shown, key=lambda item: item[0].category):
        truth = _truth(v)
        miou = mean_iou(truth, pred, v.part_names)
        objects.append(Drawn(v.points, pred, truth, f"{v.category}: mIoU {miou:.2f}"))
    return [str(render_segmentations(objects, directory / "parts_segmented.png"))]


def _plot_curve(points: dict[str, float], directory: Path) -> str:
    fig, ax = plt.subplots(figsize=(5, 3.5))
    xs = list(points)
    ax.plot(xs, [points[x] for x in xs], "o-", label="Local-HDP parts (synthetic)")
    ax.set_xlabel("training views per category (n)")
    ax.set_ylabel("mIoU")
    ax.set_ylim(0, 1)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    path = directory / "parts_curve.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)


def _oe_table(oe, note: str) -> dict:
    title = f"Open-ended part segmentation, τ = 0.75, window 3n ({len(oe)} experiments{note})"
    t = Table(title=title)
    columns = ("Exp#", "#CI", "corrections", "#LP", "#LC", "AIP", "mIoU", "+ SDT-BP", "stop", "s")
    for col in columns:
        t.add_column(col, justify="right")
    for i, (r, sec_e) in enumerate(oe, 1):
        t.add_row(
            str(i),
            str(r.ci),
            str(r.corrections),
            str(r.lp),
            f"{r.lc}/{r.categories}",
            f"{r.aip:.2f}",
            f"{r.miou:.3f}",
            f"{r.miou_cleanup:.3f}",
            r.stop,
            f"{sec_e:.0f}",
        )
    summ = summarise([r for r, _ in oe])
    for key, fmt in (("mean", "Avg"), ("std", "±std")):
        t.add_row(
            fmt,
            f"{summ['ci'][key]:.0f}",
            f"{summ['corrections'][key]:.0f}",
            f"{summ['lp'][key]:.2f}",
            f"{summ['lc'][key]:.2f}",
            f"{summ['aip'][key]:.2f}",
            f"{summ['miou'][key]:.3f}",
            f"{summ['miou_cleanup'][key]:.3f}",
            "",
            "",
            style="bold",
        )
    console.print(t)
    return summ


def _oe_json(summ: dict, runs: list) -> dict:
    """The JSON of an open-ended summary: means, standard deviations, experiments."""
    keys = ("ci", "lp", "aip", "miou", "miou_cleanup", "corrections", "lc")
    return {k: summ[k]["mean"] for k in keys} | {
        "std": {k: v["std"] for k, v in summ.items()},
        "experiments": [r.summary() for r, _ in runs],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", required=True)
    ap.add_argument("--plots", required=True)
    ap.add_argument("--per-category", type=int, default=6)
    ap.add_argument("--views", type=int, default=2)
    ap.add_argument("--folds", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--experiments", type=int, default=10)
    ap.add_argument("--oe-per-category", type=int, default=10)
    ap.add_argument("--oe-views", type=int, default=10)
    ap.add_argument("--oe-seed", type=int, default=2)
    ap.add_argument("--patience", type=int, default=100)
    ap.add_argument("--clouds", choices=tuple(CLOUDS), default="views")
    ap.add_argument("--voxel", type=float, default=DEFAULT.voxel)
    ap.add_argument(
        "--no-extension",
        dest="extension",
        action="store_false",
        help="skip the frame-search runs (an extension beyond the thesis)",
    )
    ap.add_argument(
        "--normals",
        choices=("surface", "estimated"),
        default="surface",
        help="whole models: use their surface normals, or drop them and estimate by PCA",
    )
    a = ap.parse_args()
    base = PartConfig(voxel=a.voxel)
    search = PartConfig(voxel=a.voxel, frame_search=True)
    make = CLOUDS[a.clouds]
    plots = Path(a.plots)
    plots.mkdir(parents=True, exist_ok=True)
    wall = time.perf_counter()
    views = make(list(CATEGORIES), a.per_category, a.views, seed=a.seed)
    oe_views = make(list(CATEGORIES), a.oe_per_category, a.oe_views, seed=a.oe_seed)
    if a.normals == "estimated":
        views = [dataclasses.replace(v, normals=None) for v in views]
        oe_views = [dataclasses.replace(v, normals=None) for v in oe_views]
    splits = _folds(views, a.per_category, a.folds, a.seed)
    with Progress(console=console, transient=True) as progress:
        off, shown = offline(splits, progress, base)
        ext = offline(splits, progress, search)[0] if a.extension else None
        lda = offline(splits, progress, base, LocalLDAParts)[0]
        oe = open_ended(oe_views, a.experiments, a.patience, progress, base)
        oe_lda = open_ended(oe_views, a.experiments, a.patience, progress, base, LocalLDAParts)
        oe_ext = (
            open_ended(oe_views, a.experiments, a.patience, progress, search)
            if a.extension
            else None
        )
        cur = curve(splits, [1, 2, 4, 0], a.seed, progress, base)
    files = [*_render(shown, plots), _plot_curve(cur, plots)]

    t = Table(title="Offline part segmentation, 2-fold, category known (Table 6.2 style)")
    cols = ("category", "parts", "mIoU raw", "mIoU SDT-BP", "Local-LDA raw")
    cols += ("frame search raw", "f.s. SDT-BP") if ext else ()
    for col in cols:
        t.add_column(col, justify="left" if col in ("category", "parts") else "right")
    for c, x in off["per_category"].items():
        names = next(v.part_names for v in views if v.category == c)
        y = [ext["per_category"][c][k] for k in ("raw", "cleanup")] if ext else []
        row = (x["raw"], x["cleanup"], lda["per_category"][c]["raw"], *y)
        t.add_row(c, " ".join(names), *(f"{v:.3f}" for v in row))
    y = [ext["miou"], ext["miou_cleanup"]] if ext else []
    row = (off["miou"], off["miou_cleanup"], lda["miou"], *y)
    t.add_row("mean", "", *(f"{v:.3f}" for v in row), style="bold")
    console.print(t)
    sec = off["seconds_per_object"]
    console.print(
        f"time per object: teach {sec['teach'] * 1e3:.0f} ms, segment {sec['segment'] * 1e3:.0f}"
        f" ms, SDT-BP clean-up {sec['cleanup'] * 1e3:.0f} ms ({off['test_views']} test views)"
    )
    t = Table(title="Per-part IoU (raw), worst first")
    t.add_column("part")
    t.add_column("IoU", justify="right")
    if ext:
        t.add_column("frame search", justify="right")
    for p, x in sorted(off["per_part"].items(), key=lambda kv: kv[1])[:12]:
        t.add_row(p, f"{x:.3f}", *([f"{ext['per_part'][p]:.3f}"] if ext else []))
    console.print(t)

    summ = _oe_table(oe, "")
    summ_lda = _oe_table(oe_lda, ", Local-LDA peer (Table 6.3a)")
    summ_ext = _oe_table(oe_ext, ", frame search (extension)") if oe_ext else None

    t = Table(title="Learning curve: offline mIoU vs training views per category (Fig. 6.10 style)")
    for n in cur:
        t.add_column(f"n={n}", justify="right")
    t.add_row(*(f"{x:.3f}" for x in cur.values()))
    console.print(t)
    elapsed = time.perf_counter() - wall
    console.print(f"plots: {', '.join(files)}; wall time {elapsed:.0f} s")

    out = {
        "offline": {k: off[k] for k in ("miou", "miou_cleanup", "per_category", "per_part")}
        | {"seconds_per_object": off["seconds_per_object"]},
        "offline_frame_search": {
            k: ext[k] for k in ("miou", "miou_cleanup", "per_category", "per_part")
        }
        if ext
        else None,
        "offline_local_lda": {k: lda[k] for k in ("miou", "miou_cleanup", "per_category")},
        "open_ended": _oe_json(summ, oe),
        "open_ended_local_lda": _oe_json(summ_lda, oe_lda),
        "open_ended_frame_search": _oe_json(summ_ext, oe_ext) if oe_ext else None,
        "curve": cur,
        "plots": files,
        "seconds": elapsed,
        "protocol": vars(a) | {"categories": len(CATEGORIES)},
    }
    Path(a.json).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
