"""Does Local-HDP's offline ranking depend on the data draw? (issue 5, §4.4.2 protocol)

``bench/perception.py`` measures every method on one synthetic data set (seed 1)
over permutations of its order; the spread over permutations says nothing about
another draw of objects.  This bench repeats the same offline protocol (11
instances × 3 views per category, 10-fold CV grouped by instance, 90-word
dictionary per fold) on independent draws — data seeds never used for tuning
(validation used 11) or by the main bench (1, 2, 7, 99) — and prints, per draw,
each method's accuracy and its difference to Local-HDP on the same folds.

    .venv/bin/python bench/perception_seeds.py --json bench/perception_seeds.json
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from rich.progress import Progress
from rich.table import Table

_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from perception.evaluate import EvalPlan, describe, offline_cv  # noqa: E402
from perception.synthetic import generate_dataset  # noqa: E402
from ui.cli_perceive import out  # noqa: E402

REFERENCE = "local_hdp"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", help="write results to this file")
    ap.add_argument("--seeds", type=int, nargs="+", default=[20, 21, 22, 23, 24])
    ap.add_argument("--methods", nargs="+", default=[REFERENCE, "bow_nn"])
    ap.add_argument("--permutations", type=int, default=1)
    args = ap.parse_args()
    methods = [REFERENCE] + [m for m in args.methods if m != REFERENCE]
    plan = EvalPlan()
    start = time.perf_counter()
    accuracy: dict[int, dict[str, float]] = {}
    with Progress(console=out, transient=True) as progress:
        for seed in args.seeds:
            views = generate_dataset(None, plan.offline_per_category, plan.offline_views, seed)
            result = offline_cv(
                describe(views, progress=progress),
                methods=methods,
                folds=plan.folds,
                dictionary_size=plan.dictionary_size,
                seed=seed,
                progress=progress,
                permutations=args.permutations,
            )
            accuracy[seed] = result.accuracy

    table = Table(title=f"Offline accuracy on {len(args.seeds)} independent data draws")
    table.add_column("data seed", justify="right")
    for m in methods:
        table.add_column(m, justify="right")
    for m in methods[1:]:
        table.add_column(f"{REFERENCE} − {m}", justify="right")
    for seed, acc in accuracy.items():
        table.add_row(
            str(seed),
            *(f"{acc[m]:.3f}" for m in methods),
            *(f"{acc[REFERENCE] - acc[m]:+.3f}" for m in methods[1:]),
        )
    summary = {}
    for m in methods:
        values = np.array([acc[m] for acc in accuracy.values()])
        diff = np.array([acc[REFERENCE] - acc[m] for acc in accuracy.values()])
        summary[m] = {
            "mean": float(values.mean()),
            "std": float(values.std()),
            "diff_mean": float(diff.mean()),
            "diff_std": float(diff.std()),
            "reference_ahead": int((diff > 0).sum()),
        }
    table.add_row(
        "mean ± std",
        *(f"{summary[m]['mean']:.3f} ± {summary[m]['std']:.3f}" for m in methods),
        *(f"{summary[m]['diff_mean']:+.3f} ± {summary[m]['diff_std']:.3f}" for m in methods[1:]),
    )
    out.print(table)
    wall = time.perf_counter() - start
    for m in methods[1:]:
        out.print(
            f"{REFERENCE} ahead of {m} on {summary[m]['reference_ahead']} of "
            f"{len(args.seeds)} draws; whole run {wall:.0f} s"
        )
    if args.json:
        document = {
            "accuracy": {str(s): a for s, a in accuracy.items()},
            "summary": summary,
            "permutations": args.permutations,
            "wall_s": wall,
        }
        Path(args.json).write_text(json.dumps(document, indent=2) + "\n")


if __name__ == "__main__":
    main()
