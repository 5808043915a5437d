"""Occlusion experiment of thesis §6.5.3.1 (Table 6.4) on the synthetic views.

Train on complete views, test on held-out complete views and on the same views
rotated at random and cut by a plane (:func:`perception.recognise.occlude`);
k-fold by object instance. Methods: ``parts_aabl`` (part segmentation → SDT-BP clean-up → AABL,
:class:`perception.recognise.Recogniser`),
``local_hdp`` (whole-object Local-HDP, chapter 4) and ``good_nn`` (GOOD +
nearest neighbour). Also prints the part mIoU (category known) on the complete
test views with and without the SDT-BP clean-up.

    python bench/occlusion.py --json bench/occlusion.json [--folds 2 --per-category 4]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

# Run as a script, this folder (holding bench/perception.py) would shadow the package.
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from perception.bow import build_dictionary  # noqa: E402
from perception.evaluate import describe  # noqa: E402
from perception.local_hdp import LocalHDP  # noqa: E402
from perception.parts import mean_iou  # noqa: E402
from perception.peers import NearestNeighbour  # noqa: E402
from perception.recognise import Recogniser, cleanup, occlude  # noqa: E402
from perception.synthetic import CATEGORIES, View, generate_dataset  # noqa: E402

METHODS = ("parts_aabl", "local_hdp", "good_nn")


def _fold(train: list[View], tests: dict[str, list[View]]) -> dict[str, dict[str, float]]:
    rec = Recogniser()
    for v in train:
        rec.teach_view(v)
    described = describe(train)
    dictionary = build_dictionary(described.spins)
    hdp, nn = LocalHDP(dictionary.size), NearestNeighbour("good")
    for x, y in zip(described.features(dictionary), described.labels, strict=True):
        hdp.teach(x, y)
        nn.teach(x, y)
    out: dict[str, dict[str, float]] = {}
    for name, views in tests.items():
        d = describe(views)
        xs = d.features(dictionary)
        truth = d.labels
        out[name] = {
            "parts_aabl": np.mean([rec.see(v.points).category == v.category for v in views]),
            "local_hdp": np.mean([hdp.ask(x)[0] == y for x, y in zip(xs, truth, strict=True)]),
            "good_nn": np.mean([nn.ask(x)[0] == y for x, y in zip(xs, truth, strict=True)]),
        }
    miou = {"raw": [], "sdtbp": []}
    for v in tests["complete"]:
        seg = rec.segmenter.segment(v.points, v.category)
        t = [v.part_names[i] for i in v.parts]
        for key, s in (("raw", seg), ("sdtbp", cleanup(v.points, seg))):
            miou[key].append(mean_iou(t, [p for _, p in s.point_parts()], v.part_names))
    out["miou"] = {k: float(np.mean(m)) for k, m in miou.items()}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", required=True)
    ap.add_argument("--folds", type=int, default=2)
    ap.add_argument("--per-category", type=int, default=4)
    ap.add_argument("--views", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    views = generate_dataset(list(CATEGORIES), a.per_category, a.views, seed=a.seed)
    rng = np.random.default_rng(a.seed)
    fold_of = {c: rng.permutation(a.per_category) % a.folds for c in CATEGORIES}
    results = []
    for k in range(a.folds):
        start = time.perf_counter()
        test = [v for v in views if fold_of[v.category][v.instance] == k]
        train = [v for v in views if fold_of[v.category][v.instance] != k]
        occluded = [
            View(occlude(v.points, rng), v.parts, v.category, v.part_names, v.instance, v.view)
            for v in test
        ]
        results.append(_fold(train, {"complete": test, "occluded": occluded}))
        print(f"fold {k}: {results[-1]} ({time.perf_counter() - start:.0f} s)", flush=True)
    summary = {
        key: {m: float(np.mean([r[key][m] for r in results])) for m in results[0][key]}
        for key in ("complete", "occluded", "miou")
    }
    summary["protocol"] = vars(a) | {"categories": len(CATEGORIES)}
    print(json.dumps(summary, indent=1))
    with open(a.json, "w") as fh:
        json.dump(summary, fh, indent=1)


if __name__ == "__main__":
    main()
