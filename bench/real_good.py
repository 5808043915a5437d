"""Local-HDP on the real GOOD clouds, as ``seewhy perceive teach`` / ``ask`` run it (issue 5).

Each of the seven real object scans in ``data/pointclouds/good`` is one category.
Per draw (seed), every object gets ``--taught`` (3) taught and 3 asked views
(:func:`perception.real_views.rotated_crops`: a random rotation, then a random
half-space keeping ``--keep`` (0.8) to 100 % of the points); every category is
taught before any view is asked. Methods, on the same views:

* ``local_hdp_synthetic`` — the command line's agent: Local-HDP over a dictionary
  of synthetic views (:func:`perception.agent.synthetic_dictionary`), fixed
  before anything is taught (what :class:`perception.agent.PerceptionAgent`
  computes, without its describing each view once per method);
* ``local_hdp_taught`` — Local-HDP over a dictionary of the taught views
  themselves (the thesis's §4.3.3 pool is the training data), same size;
* ``bow_nn`` — the same bags of words as ``local_hdp_synthetic``, nearest
  neighbour (χ²): the peer that leads offline on the synthetic set;
* ``good_nn`` — GOOD + nearest neighbour (χ²).

For the two Local-HDP methods, "evidence agrees" is the share of asked views
whose keypoint evidence (:mod:`perception.word_evidence`: each keypoint's word,
likelier under the answer's model or under the runner-up's) sides with the
answer, i.e. how often the picture ``perceive ask --png`` draws tells the same
story as the bound that decided.

    .venv/bin/python bench/real_good.py --json bench/real_good.json
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.progress import Progress
from rich.table import Table

_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from perception.agent import synthetic_dictionary  # noqa: E402
from perception.bow import Dictionary, build_dictionary  # noqa: E402
from perception.features import Features, view_good, view_spin_images  # noqa: E402
from perception.local_hdp import LocalHDP  # noqa: E402
from perception.peers import NearestNeighbour  # noqa: E402
from perception.real_views import read_scans, rotated_crops  # noqa: E402
from perception.word_evidence import weigh  # noqa: E402

GOOD = _HERE.parent / "data" / "pointclouds" / "good"
REFERENCE = "local_hdp_synthetic"
out = Console(width=120)


def one_draw(clouds: dict[str, np.ndarray], seed: int, args, synthetic: Dictionary) -> dict:
    """Accuracy of every method on one draw of taught and asked views (each view's
    spin images and GOOD descriptor computed once, then encoded per dictionary)."""
    rng = np.random.default_rng(seed)
    keep = (args.keep, 1.0)
    taught = {n: rotated_crops(p, rng, args.taught, keep) for n, p in clouds.items()}
    asked = {n: rotated_crops(p, rng, 3, keep) for n, p in clouds.items()}
    described = {
        stage: [(n, view_spin_images(v), view_good(v)) for n, vs in views.items() for v in vs]
        for stage, views in (("taught", taught), ("asked", asked))
    }
    own = build_dictionary([s for _, s, _ in described["taught"]], args.dictionary_size,
                           fraction=1.0)  # fmt: skip
    dictionaries = {"synthetic": synthetic, "taught": own}
    methods = {  # name: (learner, the dictionary of its bag of words)
        REFERENCE: (LocalHDP(synthetic.size), "synthetic"),
        "local_hdp_taught": (LocalHDP(own.size), "taught"),
        "bow_nn": (NearestNeighbour("bow"), "synthetic"),
        "good_nn": (NearestNeighbour("good"), "synthetic"),
    }
    answers: dict[str, list[tuple[str, str]]] = {m: [] for m in methods}
    agrees: dict[str, list[bool]] = {  # does the keypoint evidence side with the answer?
        m: [] for m, (learner, _) in methods.items() if isinstance(learner, LocalHDP)
    }
    for stage in ("taught", "asked"):
        for name, spins, good in described[stage]:
            words = {d: dictionary.assign(spins) for d, dictionary in dictionaries.items()}
            for method, (learner, vocabulary) in methods.items():
                x = Features(dictionaries[vocabulary].count(words[vocabulary]), good)
                if stage == "taught":
                    learner.teach(x, name)
                    continue
                label, scores = learner.ask(x)
                answers[method].append((name, label))
                if method in agrees:
                    ev = weigh(learner, scores, words[vocabulary], np.zeros((len(spins), 3)))
                    agrees[method].append(ev.per_keypoint >= 0)
    return {
        m: {
            "accuracy": float(np.mean([t == a for t, a in pairs])),
            "errors": [f"{t} → {a}" for t, a in pairs if t != a],
        }
        | ({"evidence_agrees": float(np.mean(agrees[m]))} if m in agrees else {})
        for m, pairs in answers.items()
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", help="write results to this file")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    ap.add_argument("--dictionary-size", type=int, default=90)
    ap.add_argument("--taught", type=int, default=3, help="taught views per object")
    ap.add_argument("--keep", type=float, default=0.8, help="least share a crop keeps")
    args = ap.parse_args()
    clouds = read_scans(GOOD)
    synthetic = synthetic_dictionary(args.dictionary_size)
    draws = {}
    with Progress(console=out, transient=True) as progress:
        task = progress.add_task("draws", total=len(args.seeds))
        for seed in args.seeds:
            draws[seed] = one_draw(clouds, seed, args, synthetic)
            progress.advance(task)
    methods = list(draws[args.seeds[0]])
    summary = {}
    for m in methods:
        acc = np.array([draws[s][m]["accuracy"] for s in args.seeds])
        summary[m] = {"accuracy": float(acc.mean()), "std": float(acc.std())}
        if "evidence_agrees" in draws[args.seeds[0]][m]:
            agree = [draws[s][m]["evidence_agrees"] for s in args.seeds]
            summary[m]["evidence_agrees"] = float(np.mean(agree))
    table = Table(
        title=f"{len(clouds)} real GOOD objects, {args.taught} taught + 3 asked views each "
        f"(crops keep ≥ {args.keep:.0%}), {len(args.seeds)} draws, "
        f"{args.dictionary_size}-word dictionaries"
    )
    for col in ("method", "accuracy", "worst draw", "best draw", "vs " + REFERENCE,
                "evidence agrees"):  # fmt: skip
        table.add_column(col, justify="right")
    ref = summary[REFERENCE]["accuracy"]
    for m in methods:
        acc = [draws[s][m]["accuracy"] for s in args.seeds]
        table.add_row(
            m,
            f"{summary[m]['accuracy']:.3f} ± {summary[m]['std']:.3f}",
            f"{min(acc):.3f}",
            f"{max(acc):.3f}",
            f"{summary[m]['accuracy'] / ref:.2f}×",
            f"{summary[m]['evidence_agrees']:.3f}" if "evidence_agrees" in summary[m] else "",
        )
    out.print(table)
    for m in methods:
        errors = Counter(e for s in args.seeds for e in draws[s][m]["errors"])
        listed = ", ".join(f"{e} ×{n}" for e, n in errors.most_common()) or "none"
        out.print(f"{m} errors: {listed}")
    if args.json:
        setup = {"taught": args.taught, "keep": args.keep, "words": args.dictionary_size}
        doc = {"objects": sorted(clouds), "setup": setup, "summary": summary, "draws": draws}
        Path(args.json).write_text(json.dumps(doc, indent=2) + "\n")


if __name__ == "__main__":
    main()
