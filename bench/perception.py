"""Perception benchmark (issue 5): Local-HDP against its peers, same run, same data.

Offline 10-fold CV (folds grouped by object instance, ≤ 30 training views per
category) repeated over ``--permutations`` orderings of the data (thesis
§4.4.2; mean ± std over permutations), ten simulated-teacher experiments
(thesis §4.4.3), and the median teach / ask latency of the full view pipeline.
Prints the table (ratios against Local-HDP) and writes ``--json``;
``--plots DIR`` writes the PNGs.

    .venv/bin/python bench/perception.py --json bench/perception.json --plots bench/perception
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from rich.progress import Progress

# Run as a script, this file's folder comes first on sys.path and this very file
# would shadow the ``perception`` package; drop the folder before importing it.
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from perception.evaluate import EvalPlan, full_evaluation  # noqa: E402
from perception.segmentation import evaluate_scenes  # noqa: E402
from ui.cli_perceive import out, print_result  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--json", help="write results to this file")
    ap.add_argument("--plots", help="directory for confusion / open-ended PNGs")
    ap.add_argument("--experiments", type=int, default=10)
    ap.add_argument("--folds", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--permutations", type=int, default=10, help="orderings of the offline data (§4.4.2)"
    )
    args = ap.parse_args()
    plan = EvalPlan(
        folds=args.folds,
        experiments=args.experiments,
        seed=args.seed,
        permutations=args.permutations,
    )
    start = time.perf_counter()
    with Progress(console=out, transient=True) as progress:
        result = full_evaluation(plan, args.plots, progress)
    scenes = sorted((_HERE.parent / "data" / "pointclouds" / "mosd").glob("*.pcd"))
    result["segmentation"] = evaluate_scenes(scenes)
    result["wall_s"] = time.perf_counter() - start
    print_result(result)
    seg = result["segmentation"]["all"]
    out.print(
        f"table-top segmentation on {len(scenes)} mOSD scenes ({seg['objects']} segments, "
        f"IoU ≥ 0.5): precision {seg['precision']:.2f}, recall {seg['recall']:.2f}"
    )
    goals = result["open_ended"]["local_hdp"]
    out.print(
        f"goals: all learned in {goals['all_learned']:.0%} of experiments, "
        f"GCA {goals['gca']:.3f} (≥ 0.85), AIC {goals['aic']:.2f} (≤ 7); "
        f"whole run {result['wall_s']:.0f} s"
    )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(result, fh, indent=2)


if __name__ == "__main__":
    main()
