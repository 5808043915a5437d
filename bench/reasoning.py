"""Reasoning benchmark (issue 3): each engine beside its peer, in one run.

1. **GR** on random AFs with 10k, 100k and 1M arguments and two attacks per
   argument (attack ends drawn uniformly, seed fixed): the native engine, the
   ASP engine (``grd.lp``) and, as the peer, a straightforward pure-Python
   label propagation to the least fixpoint over a ``networkx.DiGraph``
   (:func:`networkx_grounded`; the graph is built before the clock starts).
2. **EE-PR, SE-ST, DS-PR** on random graphs from networkx generators
   (Erdős–Rényi, Barabási–Albert, Watts–Strogatz; each edge oriented at
   random, seed fixed) with 100 and 1000 arguments, and on ``k`` disjoint
   2-cycles (``2^k`` preferred extensions): native, asp, and the peer
   ``clingo_cli``, a plain ``python -m clingo`` run of the very encodings the
   ASP engine loads, on a facts file, with ``--heuristic=Domain
   --enum-mode=domRec`` for PR.  Its time is the ``Time`` clingo itself reports
   (reading, grounding, solving, printing: interpreter start-up excluded).
   DS-PR on the CLI enumerates the preferred extensions and answers NO when one
   lacks the query argument, which is the argument of the first undecided
   argument of the grounded labelling (argument 0 if none is undecided).

Every engine measurement runs in a forked child that builds its own input
first, then runs the call at least twice (at most five times while the runs
total under a second) and keeps the best; the timeout (``--gr-timeout`` for
GR, ``--timeout`` for the tasks) counts from the end of the input's
construction, and a peer with no finished run by then is reported as
``timeout``.  ``clingo_cli`` runs once (clingo reports milliseconds).  All
peers of a row must agree on the answer (GR: the extension; EE: the set of
extensions; SE: whether one exists; DS: YES/NO), else the row is flagged.

    .venv/bin/python bench/reasoning.py [--quick] [--timeout S] [--gr-timeout S] [--json FILE]

``--json FILE`` writes ``{"grounded": {"<n>": {"native": s, "asp": s,
"networkx": s}}, "tasks": {"<instance>/<task>": {"native": s, "asp": s,
"clingo_cli": s}}}`` (seconds; ``null`` for a timeout).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import re
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Hashable
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np
from rich.console import Console
from rich.table import Table

# Run as a script, this file's folder comes first on sys.path and this very file
# would shadow the ``reasoning`` package; drop the folder before importing it.
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from reasoning import AF, acceptance, extensions, grounded, some_extension  # noqa: E402
from reasoning.asp.driver import encoding_path  # noqa: E402
from reasoning.asp.engine import DOM_REC, PROGRAMS  # noqa: E402

SEED = 20230901
GR_SIZES = (10_000, 100_000, 1_000_000)
TASK_SIZES = (100, 1000)
CYCLES = (10, 14)


@dataclass(frozen=True)
class Timing:
    """Best wall time in seconds (``None``: timed out or failed) and the answer's hash."""

    seconds: float | None
    digest: int | None = None
    note: str = ""


# -- instances -----------------------------------------------------------------------


def random_af(n: int, attacks_per_argument: int = 2, seed: int = SEED) -> AF:
    """``n`` arguments ``"0"…`` and ``attacks_per_argument·n`` uniformly drawn attacks."""
    rng = np.random.default_rng(seed)
    m = attacks_per_argument * n
    return AF.from_indices([str(i) for i in range(n)], rng.integers(0, n, m), rng.integers(0, n, m))


def oriented(graph: nx.Graph, seed: int = SEED) -> AF:
    """The AF of an undirected networkx graph with each edge oriented by a coin flip."""
    rng = np.random.default_rng(seed)
    edges = np.array(list(graph.edges()), dtype=np.int64).reshape(-1, 2)
    flip = rng.random(len(edges)) < 0.5
    src = np.where(flip, edges[:, 1], edges[:, 0])
    dst = np.where(flip, edges[:, 0], edges[:, 1])
    return AF.from_indices([str(i) for i in range(graph.number_of_nodes())], src, dst)


def two_cycles(k: int) -> AF:
    """``k`` disjoint 2-cycles ``2i ↔ 2i+1``: ``2^k`` preferred and stable extensions."""
    even = np.arange(0, 2 * k, 2)
    return AF.from_indices(
        [str(i) for i in range(2 * k)],
        np.concatenate([even, even + 1]),
        np.concatenate([even + 1, even]),
    )


def task_instances(quick: bool) -> dict[str, AF]:
    """The EE/SE/DS instances, by name."""
    sizes = TASK_SIZES[:1] if quick else TASK_SIZES
    out: dict[str, AF] = {}
    for n in sizes:
        out[f"er-{n}"] = oriented(nx.gnp_random_graph(n, 3.0 / n, seed=SEED))
        out[f"ba-{n}"] = oriented(nx.barabasi_albert_graph(n, 2, seed=SEED))
        out[f"ws-{n}"] = oriented(nx.watts_strogatz_graph(n, 4, 0.1, seed=SEED))
    for k in CYCLES[:1] if quick else CYCLES:
        out[f"2cycles-{k}"] = two_cycles(k)
    return out


def query_argument(fw: AF) -> str:
    """The first argument the grounded labelling leaves undecided (else the first one)."""
    inside = grounded(fw)
    index = fw.index
    decided = np.zeros(len(fw), dtype=bool)
    members = np.fromiter((index[a] for a in inside), dtype=np.int64, count=len(inside))
    decided[members] = True
    decided[fw.dst[np.isin(fw.src, members)]] = True
    undecided = np.flatnonzero(~decided)
    return fw.names[int(undecided[0]) if undecided.size else 0]


# -- peers ---------------------------------------------------------------------------


def networkx_grounded(graph: nx.DiGraph) -> set[int]:
    """The grounded extension by label propagation in pure Python over ``graph``:
    an argument is IN once all its attackers are OUT, OUT once an attacker is IN
    (the least fixpoint of the characteristic function, Dung 1995, Def. 20)."""
    live_attackers = dict(graph.in_degree())
    queue = [a for a, k in live_attackers.items() if k == 0]
    inside: set[int] = set()
    out: set[int] = set()
    while queue:
        a = queue.pop()
        inside.add(a)
        for b in graph.successors(a):
            if b in out:
                continue
            out.add(b)
            for c in graph.successors(b):
                live_attackers[c] -= 1
                if live_attackers[c] == 0 and c not in out:
                    queue.append(c)
    return inside


def clingo_cli(fw: AF, task: str, query: str, timeout: float) -> Timing:
    """Run ``python -m clingo`` on the ASP engine's encodings for ``task`` and a facts file."""
    semantics = task.split("-")[1]
    options = list(DOM_REC) if semantics == "PR" else []
    models = "1" if task == "SE-ST" else "0"
    with tempfile.TemporaryDirectory() as tmp:
        facts = Path(tmp, "facts.lp")
        attacks = zip(fw.src.tolist(), fw.dst.tolist(), strict=True)
        facts.write_text(
            "".join(f"arg({i}).\n" for i in range(len(fw)))
            + "".join(f"att({i},{j}).\n" for i, j in attacks)
            + "#show in/1.\n"
        )
        cmd = [
            sys.executable,
            "-m",
            "clingo",
            *(str(encoding_path(e)) for e in PROGRAMS[semantics]),
            str(facts),
            *options,
            "-n",
            models,
        ]
        try:
            run = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return Timing(None, note="timeout")
    found = re.search(r"^Time\s*:\s*([\d.]+)s", run.stdout, re.M)
    if found is None:
        return Timing(None, note=f"clingo failed: {run.stderr.strip()[:80]}")
    lines = run.stdout.splitlines()
    answers = [
        frozenset(fw.names[int(i)] for i in re.findall(r"in\((\d+)\)", lines[k + 1]))
        for k, line in enumerate(lines)
        if line.startswith("Answer:")
    ]
    if task == "SE-ST":
        answer: Hashable = bool(answers)
    elif task == "DS-PR":
        answer = all(query in e for e in answers)
    else:
        answer = frozenset(answers)
    return Timing(float(found[1]), hash(answer))


# -- timing --------------------------------------------------------------------------


def _child(conn, setup: Callable[[], Any], fn: Callable[[Any], Hashable]) -> None:
    """Build the input, say so, then time ``fn`` on it: at least 2 runs (so one-time
    caches weigh the same at every size), at most 5 while they total under a second.
    Each run sends its time and the answer's hash (a forked child shares the
    parent's hash seed)."""
    data = setup()
    conn.send("ready")
    total, runs = 0.0, 0
    while runs < 2 or (total < 1.0 and runs < 5):
        start = time.perf_counter()
        answer = fn(data)
        elapsed = time.perf_counter() - start
        conn.send((elapsed, hash(answer)))
        total, runs = total + elapsed, runs + 1


def timed(setup: Callable[[], Any], fn: Callable[[Any], Hashable], timeout: float) -> Timing:
    """Best time of ``fn(setup())`` in a forked child; ``timeout`` counts from the end of
    ``setup``.  A child that is still repeating at the timeout keeps its best run."""
    ctx = mp.get_context("fork")
    receive, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_child, args=(send, setup, fn))
    child.start()
    send.close()
    runs: list[tuple[float, int]] = []
    try:
        receive.recv()  # "ready": the input is built
        deadline = time.monotonic() + timeout
        while receive.poll(max(0.0, deadline - time.monotonic())):
            runs.append(receive.recv())
    except EOFError:  # the child finished (or died: then no run came back)
        pass
    finally:
        child.kill()
        child.join()
    if not runs:
        return Timing(None, note="timeout" if child.exitcode == -9 else "crashed")
    best, digest = min(runs)
    return Timing(best, digest)


def _random_graph(n: int) -> tuple[nx.DiGraph, tuple[str, ...]]:
    """The networkx graph of :func:`random_af` (integer nodes) and the argument names."""
    fw = random_af(n)
    graph = nx.DiGraph()
    graph.add_nodes_from(range(n))
    graph.add_edges_from(zip(fw.src.tolist(), fw.dst.tolist(), strict=True))
    return graph, fw.names


def _networkx_names(data: tuple[nx.DiGraph, tuple[str, ...]]) -> frozenset[str]:
    graph, names = data
    return frozenset(names[i] for i in networkx_grounded(graph))


def bench_grounded(sizes: tuple[int, ...], timeout: float) -> dict[int, dict[str, Timing]]:
    """GR: native vs asp vs networkx on :func:`random_af` of each size (each peer's
    child builds its own input, so no peer pays for another's memory)."""
    return {
        n: {
            "native": timed(partial(random_af, n), partial(_gr, engine="native"), timeout),
            "asp": timed(partial(random_af, n), partial(_gr, engine="asp"), timeout),
            "networkx": timed(partial(_random_graph, n), _networkx_names, timeout),
        }
        for n in sizes
    }


def _gr(fw: AF, engine: str) -> frozenset[str] | None:
    return some_extension(fw, "GR", engine)


TASKS = ("EE-PR", "SE-ST", "DS-PR")


def _engine_call(fw: AF, task: str, query: str, engine: str) -> Hashable:
    """One engine's answer to ``task`` (what the peers must agree on)."""
    if task == "EE-PR":
        return frozenset(extensions(fw, "PR", engine))
    if task == "SE-ST":
        return some_extension(fw, "ST", engine) is not None
    return acceptance(fw, query, "PR", "skeptical", engine).accepted


def _same(fw: AF) -> AF:
    return fw


def bench_tasks(instances: dict[str, AF], timeout: float) -> dict[str, dict[str, Timing]]:
    """EE-PR, SE-ST, DS-PR: native vs asp vs clingo_cli on each instance."""
    rows: dict[str, dict[str, Timing]] = {}
    for name, fw in instances.items():
        query = query_argument(fw)
        for task in TASKS:
            rows[f"{name}/{task}"] = {
                engine: timed(
                    partial(_same, fw),
                    partial(_engine_call, task=task, query=query, engine=engine),
                    timeout,
                )
                for engine in ("native", "asp")
            }
            rows[f"{name}/{task}"]["clingo_cli"] = clingo_cli(fw, task, query, timeout)
    return rows


# -- report --------------------------------------------------------------------------


def _seconds(t: Timing) -> str:
    return f"{t.seconds:.4f}" if t.seconds is not None else t.note


def _ratio(a: Timing, b: Timing) -> str:
    if a.seconds is None or b.seconds is None or b.seconds == 0:
        return "–"
    return f"{a.seconds / b.seconds:.3g}×"


def _agree(timings: dict[str, Timing]) -> str:
    digests = {t.digest for t in timings.values() if t.seconds is not None}
    return "yes" if len(digests) <= 1 else "[bold red]NO[/]"


def render(grounded_rows, task_rows, gr_timeout: float, timeout: float) -> list[Table]:
    """Two rich tables with the ratios the issue's goals are stated in."""
    gr = Table(title=f"GR on random AFs, 2 attacks/argument (seconds, timeout {gr_timeout:g}s)")
    for column in ("n", "native", "asp", "networkx", "asp/native", "networkx/native", "agree"):
        gr.add_column(column, justify="right")
    for n, t in grounded_rows.items():
        gr.add_row(
            f"{n:,}",
            *(_seconds(t[k]) for k in ("native", "asp", "networkx")),
            _ratio(t["asp"], t["native"]),
            _ratio(t["networkx"], t["native"]),
            _agree(t),
        )
    tasks = Table(title=f"EE-PR / SE-ST / DS-PR (seconds, timeout {timeout:g}s)")
    for column in ("instance/task", "native", "asp", "clingo_cli"):
        tasks.add_column(column, justify="right")
    for column in ("native/asp", "asp/clingo_cli", "agree"):
        tasks.add_column(column, justify="right")
    for key, t in task_rows.items():
        tasks.add_row(
            key,
            *(_seconds(t[k]) for k in ("native", "asp", "clingo_cli")),
            _ratio(t["native"], t["asp"]),
            _ratio(t["asp"], t["clingo_cli"]),
            _agree(t),
        )
    return [gr, tasks]


def to_json(grounded_rows, task_rows) -> dict:
    """The issue's JSON shape: seconds per peer, ``None`` where it timed out."""
    return {
        "grounded": {
            str(n): {k: t.seconds for k, t in row.items()} for n, row in grounded_rows.items()
        },
        "tasks": {key: {k: t.seconds for k, t in row.items()} for key, row in task_rows.items()},
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", type=Path, help="write the results to this file")
    parser.add_argument("--quick", action="store_true", help="smallest sizes only (seconds)")
    parser.add_argument("--timeout", type=float, default=30.0, help="per task measurement (s)")
    parser.add_argument("--gr-timeout", type=float, default=120.0, help="per GR measurement (s)")
    args = parser.parse_args(argv)
    sizes = GR_SIZES[:1] if args.quick else GR_SIZES
    grounded_rows = bench_grounded(sizes, args.gr_timeout)
    task_rows = bench_tasks(task_instances(args.quick), args.timeout)
    console = Console()
    console.width = max(console.width, 120)  # the tables stay legible when piped
    for table in render(grounded_rows, task_rows, args.gr_timeout, args.timeout):
        console.print(table)
    if args.json:
        args.json.write_text(json.dumps(to_json(grounded_rows, task_rows), indent=2) + "\n")


if __name__ == "__main__":
    main()
