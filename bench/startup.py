"""How long a ``seewhy`` command takes before it does any work.

Each command runs ``--rounds`` times as a fresh process (the fastest run is kept,
as the host is shared). The commands do almost nothing (``--help``, and listing
an empty KB's frameworks), so their time is the interpreter plus the imports.
The peer, measured in the same rounds, is the bare interpreter (``python -c
pass``), which no command can beat; the ratio is the command's time over it.

    .venv/bin/python bench/startup.py [--rounds 5] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

PEER = "python -c pass"


def commands(kb_url: str) -> dict[str, list[str]]:
    """Name → argv of every process timed, the peer first."""
    seewhy = [sys.executable, "-m", "ui.cli"]
    return {
        PEER: [sys.executable, "-c", "pass"],
        "seewhy --help": [*seewhy, "--help"],
        "seewhy kb list": [*seewhy, "kb", "list", "--kb", kb_url],
        "seewhy perceive --help": [*seewhy, "perceive", "--help"],
    }


def fastest(argv: list[str], rounds: int) -> float:
    """The fastest of ``rounds`` runs of ``argv``, in seconds (a failure raises)."""
    best = float("inf")
    for _ in range(rounds):
        start = time.perf_counter()
        subprocess.run(argv, check=True, capture_output=True)
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--json", help="write {command: {seconds, ratio}} to this file")
    args = ap.parse_args()
    if args.rounds < 1:
        ap.error("--rounds must be 1 or more")
    with tempfile.TemporaryDirectory() as tmp:
        kb_url = f"sqlite:///{Path(tmp) / 'kb.db'}"
        init = [sys.executable, "-m", "ui.cli", "kb", "init", "--kb", kb_url]
        subprocess.run(init, check=True, capture_output=True)  # `kb list` reads a KB
        argvs = commands(kb_url)
        timed = {name: fastest(argv, args.rounds) for name, argv in argvs.items()}
    table = Table(title=f"start-up, fastest of {args.rounds} runs")
    for col in ("command", "seconds", f"× {PEER}"):
        table.add_column(col, justify="right")
    for name, seconds in timed.items():
        table.add_row(name, f"{seconds:.3f}", f"{seconds / timed[PEER]:.1f}×")
    Console().print(table)
    if args.json:
        doc = {n: {"seconds": s, "ratio": s / timed[PEER]} for n, s in timed.items()}
        Path(args.json).write_text(json.dumps(doc, indent=2) + "\n")


if __name__ == "__main__":
    main()
