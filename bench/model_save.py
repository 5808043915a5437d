"""Saving a Local-HDP model into a KB that holds many perception facts.

Every save of a perception model reads the model's own facts from the KB to
write only what changed and to keep the blobs the KB names
(:mod:`perception.model_facts`): the facts of a few predicates, by the index on
``facts.predicate`` (KB schema version 3). The peer, measured in the same run,
is what a save read before: every live fact, answers and parts of every object
ever seen included. For each size the KB gets that many facts of a recognised
object (``has_part``, ``like``, ``recognised_as``), then a three-category model
is taught one more view and saved (timed), three times (median).

    .venv/bin/python bench/model_save.py [--sizes 10000,100000,300000] [--json FILE]

``--json FILE`` writes ``{"<n>": {"save_ms": x, "by_predicate_ms": y, "all_facts_ms": z}}``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

from rich.console import Console
from rich.progress import track
from rich.table import Table

_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from kb.store import KnowledgeBase  # noqa: E402
from perception.agent import MODEL_FACTS, PerceptionAgent  # noqa: E402
from perception.bow import build_dictionary  # noqa: E402
from perception.features import view_spin_images  # noqa: E402
from perception.synthetic import generate_dataset  # noqa: E402

CATEGORIES = ["mug", "bottle", "plate"]
PREDICATES = ("has_part", "like", "recognised_as")


def millis(run, repeat: int = 3) -> float:
    """Median wall time of ``run()`` in milliseconds."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return round(1000 * statistics.median(times), 2)


def measure(n: int, views: list, agent: PerceptionAgent, where: Path) -> dict[str, float]:
    """Fill a fresh KB with ``n`` object facts, then time saves and the two reads."""
    with KnowledgeBase(f"sqlite:///{where / f'kb{n}.db'}") as kb:
        with kb.transaction(source="perception", note="bench facts") as tx:
            for i in track(range(n), description=f"{n:,} facts", transient=True):
                tx.add_fact(f"object:{i // 3}", PREDICATES[i % 3], CATEGORIES[i % 3])
        model = where / f"model{n}"
        agent.save(model, kb)
        saves = []
        for view in [v for v in views if v.instance == 0]:  # one more view of each category
            agent.teach(view.points, view.category)
            saves.append(millis(lambda: agent.save(model, kb), repeat=1))
        return {
            "save_ms": statistics.median(saves),
            "by_predicate_ms": millis(
                lambda: [kb.facts(predicate=p, retracted=True) for p in MODEL_FACTS]
            ),
            "all_facts_ms": millis(kb.facts),
        }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", default="10000,100000,300000")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    views = generate_dataset(CATEGORIES, per_category=2, views=1, seed=0)
    dictionary = build_dictionary([view_spin_images(v.points) for v in views], 30, seed=0)
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for n in (int(s) for s in args.sizes.split(",")):
            agent = PerceptionAgent.new(dictionary)
            for view in views:
                agent.teach(view.points, view.category)
            results[str(n)] = measure(n, views, agent, Path(tmp))
    table = Table(title="saving a Local-HDP model into a KB of n perception facts (SQLite)")
    for col in ("facts", "save (ms)", "model's facts by predicate (ms)",
                "every live fact, as before (ms)", "ratio"):  # fmt: skip
        table.add_column(col, justify="right")
    for n, r in results.items():
        ratio = r["all_facts_ms"] / max(r["by_predicate_ms"], 1e-3)
        table.add_row(f"{int(n):,}", f"{r['save_ms']:.1f}", f"{r['by_predicate_ms']:.2f}",
                      f"{r['all_facts_ms']:.1f}", f"{ratio:.0f}×")  # fmt: skip
    Console().print(table)
    if args.json is not None:
        args.json.write_text(json.dumps(results, indent=1) + "\n")


if __name__ == "__main__":
    main()
