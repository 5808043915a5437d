"""Large frameworks through the KB (issue 8): import, snapshot, grounded, export.

A random AF with ``--arguments`` arguments and two attacks per argument
(uniform ends, seed fixed; 1M / 2M by default) is written as an ICCMA'23
file, then, on each backend (``sqlite``, and ``postgresql`` on a throw-away
server from :mod:`kb.pgserver`), in a fresh child process:

1. ``import``: :func:`kb.formats.read_framework` (the ICCMA numpy reader) and
   :meth:`KnowledgeBase.import_framework` into an empty KB, one transaction;
2. ``snapshot``: :meth:`KnowledgeBase.snapshot` back to an AF;
3. ``grounded``: :func:`reasoning.grounded` on it;
4. ``export``: a fresh :meth:`KnowledgeBase.snapshot` written by the array-based ICCMA
   writer :func:`kb.formats.iccma.write_framework` to a file.

Each step reports wall seconds and the child's peak resident memory while it
ran (``VmRSS`` sampled every 5 ms; the process holds earlier steps' results
too).  The snapshot and the exported file are checked against the generated
framework.

    .venv/bin/python bench/scale.py [--arguments N] [--backends sqlite,postgresql] [--json FILE]

``--json FILE`` writes ``{backend: {step: {"seconds": x, "peak_rss_mb": y}}}``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.table import Table

_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from kb import formats  # noqa: E402
from kb.formats import iccma  # noqa: E402
from kb.pgserver import PostgresServer, chosen_backends, find_bindir  # noqa: E402
from kb.store import KnowledgeBase  # noqa: E402
from reasoning import AF, grounded  # noqa: E402

STEPS = ("import", "snapshot", "grounded", "export")
SEED = 20230901


def random_iccma(n: int, path: Path) -> AF:
    """Write a random AF with ``n`` arguments and ``2n`` attacks; returns it."""
    rng = np.random.default_rng(SEED)
    src, dst = rng.integers(0, n, 2 * n), rng.integers(0, n, 2 * n)
    lines = np.char.add(np.char.add((src + 1).astype(str), " "), (dst + 1).astype(str))
    path.write_text(f"p af {n}\n" + "\n".join(lines.tolist()) + "\n")
    return AF.from_indices([str(i) for i in range(1, n + 1)], src, dst)


def _rss_mb() -> float:
    with open("/proc/self/status", encoding="ascii") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def measured(fn: Callable[[], Any]) -> tuple[Any, dict[str, float]]:
    """``fn()`` and its ``{"seconds", "peak_rss_mb"}``."""
    peak = [_rss_mb()]
    done = threading.Event()

    def sample() -> None:
        while not done.wait(0.005):
            peak[0] = max(peak[0], _rss_mb())

    sampler = threading.Thread(target=sample, daemon=True)
    sampler.start()
    start = time.perf_counter()
    result = fn()
    seconds = time.perf_counter() - start
    done.set()
    sampler.join()
    peak[0] = max(peak[0], _rss_mb())
    return result, {"seconds": round(seconds, 3), "peak_rss_mb": round(peak[0], 1)}


def round_trip(url: str, source: Path, out: Path, expected: AF) -> dict[str, dict[str, float]]:
    """The four steps on the KB at ``url`` (run in a fresh child process)."""
    kb = KnowledgeBase(url)
    results = {}

    def import_() -> None:
        kb.import_framework(formats.read_framework(source, "i23"), "big")

    def export() -> None:
        out.write_text(iccma.write_framework(kb.snapshot("big")))

    _, results["import"] = measured(import_)
    af, results["snapshot"] = measured(lambda: kb.snapshot("big"))
    extension, results["grounded"] = measured(lambda: grounded(af))
    _, results["export"] = measured(export)
    assert af == expected, "snapshot differs from the imported framework"
    assert formats.read_framework(out, "i23") == expected, "export differs"
    assert extension == grounded(expected)
    kb.close()
    return results


def run_backend(url: str, source: Path, out: Path, expected: AF) -> dict[str, dict[str, float]]:
    with mp.get_context("fork").Pool(1) as pool:
        return pool.apply(round_trip, (url, source, out, expected))


def table(results: dict[str, dict[str, dict[str, float]]], n: int) -> Table:
    t = Table(title=f"KB round trip, {n:,} arguments / {2 * n:,} attacks (seconds, peak RSS MB)")
    t.add_column("step")
    for backend in results:
        t.add_column(f"{backend} s", justify="right")
        t.add_column(f"{backend} MB", justify="right")
    for step in (*STEPS, "total"):
        row = [step]
        for steps in results.values():
            if step == "total":
                row += [f"{sum(v['seconds'] for v in steps.values()):.1f}",
                        f"{max(v['peak_rss_mb'] for v in steps.values()):.0f}"]  # fmt: skip
            else:
                row += [f"{steps[step]['seconds']:.2f}", f"{steps[step]['peak_rss_mb']:.0f}"]
        t.add_row(*row)
    return t


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--arguments",
        type=int,
        default=1_000_000,
        help="arguments of the framework (default: %(default)s)",
    )
    parser.add_argument(
        "--backends",
        default="sqlite,postgresql",
        help="comma-separated, of sqlite, postgresql (default: %(default)s)",
    )
    parser.add_argument("--json", type=Path)
    opts = parser.parse_args()
    try:
        backends = chosen_backends(opts.backends)
    except ValueError as exc:
        parser.error(str(exc))
    if opts.arguments < 1:
        parser.error("--arguments must be 1 or more")
    results: dict[str, dict[str, dict[str, float]]] = {}
    with tempfile.TemporaryDirectory(prefix="seewhy-scale-") as tmp:
        source, out = Path(tmp) / "big.af", Path(tmp) / "export.af"
        expected = random_iccma(opts.arguments, source)
        for backend in backends:
            if backend == "sqlite":
                results[backend] = run_backend(f"sqlite:///{tmp}/kb.db", source, out, expected)
                continue
            bindir = find_bindir()
            if bindir is None:
                print("postgresql: server binaries not found, skipped", file=sys.stderr)
                continue
            server = PostgresServer(bindir).start()
            try:
                results[backend] = run_backend(server.admin_url(), source, out, expected)
            finally:
                server.stop()
    console = Console()
    console.print(table(results, opts.arguments))
    for backend, steps in results.items():
        peak = max(v["peak_rss_mb"] for v in steps.values())
        console.print(
            f"{backend}: {peak * 2**20 / opts.arguments:.0f} bytes of peak RSS per argument"
        )
    if opts.json:
        opts.json.write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
