"""Learners benchmark (issue 4): AABL beside ABL and river's Hoeffding tree, one run.

1. **Run-time** (thesis Table 3.2): 10 runs × 200 attempts of scenarios 1, 2
   and 3 — guessing, the episode and learning, streams drawn beforehand — for
   AABL, ABL and the Hoeffding tree peer, with the ratios.
2. **Model memory** (thesis Table 3.3): ``tracemalloc`` bytes held by one
   learner after a 200-attempt run (its model state), and the peak while it ran.
3. **Per instance**: AABL's learn + predict time per instance against the
   Hoeffding tree on the same streams (the ratio HT / AABL).
4. **Scaling** (thesis Fig. 3.6): time of 10 × 200 and model size (nodes)
   against the number of locations of a scenario-1-like task, up to 24.  ABL
   stops at the first size where its 10 runs exceed ``--abl-budget`` seconds
   (its work per step is 2^N combinations, §3.4.3).

    .venv/bin/python bench/learners.py [--json FILE] [--plot FILE.png] [--abl-budget S]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import tracemalloc
from pathlib import Path

from rich.console import Console
from rich.table import Table

_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from learners.evaluate import METHODS, Task, run_once  # noqa: E402

RUNS, ATTEMPTS = 10, 200
out = Console()


def timed(method: str, task: Task, streams: list) -> float:
    """Seconds for all runs of ``method`` on prebuilt ``streams``."""
    total = 0.0
    for run, stream in enumerate(streams):
        learner = METHODS[method](task.seed + run)
        t0 = time.perf_counter()
        run_once(learner, stream, task.behaviours(stream))
        total += time.perf_counter() - t0
    return total


def model_memory(method: str, task: Task, stream: list) -> tuple[float, float]:
    """(MB held by the learner after one run, MB peak during it) by tracemalloc."""
    tracemalloc.start()
    base = tracemalloc.get_traced_memory()[0]
    learner = METHODS[method](task.seed)
    run_once(learner, stream, task.behaviours(stream))
    current, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    del learner
    return (current - base) / 2**20, (peak - base) / 2**20


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path)
    ap.add_argument("--plot", type=Path)
    ap.add_argument("--abl-budget", type=float, default=60.0)
    ap.add_argument("--locations", default="6,8,10,12,14,16,20,24")
    args = ap.parse_args()
    result: dict = {"runtime": {}, "memory": {}, "per_instance": {}, "scaling": {}}

    table = Table(title=f"Run-time, {RUNS} runs × {ATTEMPTS} attempts (s)")
    for col in (
        "scenario",
        "aabl",
        "abl",
        "ht",
        "abl/aabl",
        "ht/aabl",
        "thesis aabl",
        "thesis abl",
    ):
        table.add_column(col, justify="right")
    thesis = {"1": (0.42, 84.76), "2": (3.16, 3318.68), "3": (13.56, 87088.60)}
    mem_table = Table(title="Model memory after one 200-attempt run (MB, tracemalloc)")
    for col in (
        "scenario",
        "aabl held",
        "aabl peak",
        "abl held",
        "abl peak",
        "thesis aabl",
        "thesis abl",
    ):
        mem_table.add_column(col, justify="right")
    thesis_mb = {"1": (0.9, 20.4), "2": (1.3, 161.1), "3": (1.7, 392.73)}
    for name in ("1", "2", "3"):
        task = Task(name, RUNS, ATTEMPTS, seed=7)
        streams = [task.stream(r) for r in range(RUNS)]
        secs = {m: timed(m, task, streams) for m in ("aabl", "abl", "ht")}
        result["runtime"][name] = secs
        result["per_instance"][name] = {m: s / (RUNS * ATTEMPTS) for m, s in secs.items()}
        table.add_row(
            name,
            f"{secs['aabl']:.3f}",
            f"{secs['abl']:.2f}",
            f"{secs['ht']:.3f}",
            f"{secs['abl'] / secs['aabl']:.0f}×",
            f"{secs['ht'] / secs['aabl']:.2f}×",
            f"{thesis[name][0]}",
            f"{thesis[name][1]}",
        )
        mem = {m: model_memory(m, task, streams[0]) for m in ("aabl", "abl")}
        result["memory"][name] = mem
        mem_table.add_row(
            name,
            *(f"{v:.3f}" for m in ("aabl", "abl") for v in mem[m]),
            f"{thesis_mb[name][0]}",
            f"{thesis_mb[name][1]}",
        )
    out.print(table)
    out.print(mem_table)

    scale = Table(title=f"Scaling with locations (location 5 relevant), {RUNS} × {ATTEMPTS}")
    for col in ("N", "aabl s", "abl s", "aabl nodes", "abl nodes"):
        scale.add_column(col, justify="right")
    abl_alive = True
    for n in (int(v) for v in args.locations.split(",")):
        task = Task(f"locations:{n}", RUNS, ATTEMPTS, seed=7)
        streams = [task.stream(r) for r in range(RUNS)]
        row = {"aabl": timed("aabl", task, streams), "abl": None}
        sizes = {}
        for m in ("aabl", "abl"):
            if m == "abl" and not abl_alive:
                continue
            learner = METHODS[m](task.seed)
            run_once(learner, streams[0], task.behaviours(streams[0]))
            sizes[m] = learner.size()["nodes"]
        if abl_alive:
            row["abl"] = timed("abl", task, streams)
            abl_alive = row["abl"] <= args.abl_budget
        row["nodes"] = sizes
        result["scaling"][n] = row
        scale.add_row(
            str(n),
            f"{row['aabl']:.3f}",
            "not run" if row["abl"] is None else f"{row['abl']:.2f}",
            str(sizes["aabl"]),
            str(sizes.get("abl", "-")),
        )
    out.print(scale)
    if args.json:
        args.json.write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
    if args.plot:
        plot_scaling(result["scaling"], args.plot)


def plot_scaling(scaling: dict, path: Path) -> None:
    """Run-time against the number of locations (thesis Fig. 3.6), log scale."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    ns = sorted(scaling, key=int)
    ax.plot(ns, [scaling[n]["aabl"] for n in ns], "o-", label="AABL")
    abl = [n for n in ns if scaling[n]["abl"] is not None]
    ax.plot(abl, [scaling[n]["abl"] for n in abl], "s-", label="ABL")
    ax.set_yscale("log")
    ax.set_xlabel("locations")
    ax.set_ylabel(f"seconds for {RUNS} runs × {ATTEMPTS} attempts")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
