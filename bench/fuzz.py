"""Fuzz every parser (issue 8): only FormatError, no hang, no partial import.

For each readable format, ``--inputs`` inputs (100k by default) of three kinds:

- **structured** (hypothesis): random documents written by the format's own
  writer, then a few random byte edits (insert, delete, replace, truncate);
- **mutated**: the same edits on a fixed valid file, drawn with ``random``;
- **random bytes**: junk of random length, sometimes behind a valid header.

Each input is parsed under a per-input time limit (``--limit`` seconds,
``SIGALRM``).  Any exception other than :class:`kb.formats.FormatError`, or
running past the limit, is a finding.  Every ``--import-every``-th input also
goes through the KB: it is imported into a KB that already holds the
framework (so names clash), and a refused import must leave the KB's content
unchanged (row counts and revision).

    .venv/bin/python bench/fuzz.py [--inputs N] [--formats i23,apx,...] [--json FILE]

``--json FILE`` writes ``{format: {"inputs": n, "format_errors": n, "parsed": n,
"findings": n, "seconds": s}}``; the exit code is 1 when there is a finding.
"""

from __future__ import annotations

import argparse
import json
import random
import signal
import sys
import tempfile
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rich.console import Console
from rich.table import Table

_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from kb import formats  # noqa: E402
from kb.errors import KBError  # noqa: E402
from kb.formats import FORMATS, FormatError  # noqa: E402
from kb.formats.document import ArgumentRecord, Document, RelationRecord  # noqa: E402
from kb.store import KnowledgeBase  # noqa: E402

READABLE = tuple(name for name, f in FORMATS.items() if f.can_read)
SEED_DOC = Document(
    "seed",
    [ArgumentRecord("a", label='say "hi"'), ArgumentRecord("b_c"), ArgumentRecord("ü")],
    [RelationRecord("attack", "a", "b_c"), RelationRecord("attack", "ü", "ü")],
)


class Hang(Exception):
    """The parser ran past the per-input limit."""


def _alarm(_signum: int, _frame: object) -> None:
    raise Hang


@dataclass
class Tally:
    """Outcomes for one format."""

    inputs: int = 0
    format_errors: int = 0
    parsed: int = 0
    findings: list[str] = field(default_factory=list)


def mutate(data: bytes, rng: random.Random) -> bytes:
    """A few random byte edits of ``data``."""
    buf = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(4)
        pos = rng.randint(0, len(buf))
        if op == 0:
            buf[pos:pos] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 8)))
        elif op == 1:
            del buf[pos : pos + rng.randint(1, 8)]
        elif op == 2 and buf:
            buf[min(pos, len(buf) - 1)] = rng.choice(b'0123456789 \n\t()"{}<>,.#:-\x00\xff')
        else:
            del buf[pos:]
    return bytes(buf)


def random_bytes(fmt: str, rng: random.Random) -> bytes:
    junk = bytes(rng.randrange(256) for _ in range(rng.randint(0, 200)))
    prefix = formats.write(SEED_DOC, fmt).encode()[: rng.randint(0, 40)]
    return prefix + junk if rng.random() < 0.5 else junk


class Fuzzer:
    """Feeds inputs to one format's parser and, now and then, through a KB."""

    def __init__(self, fmt: str, kb: KnowledgeBase, limit: float, import_every: int) -> None:
        self.fmt, self.kb, self.limit, self.import_every = fmt, kb, limit, import_every
        self.tally = Tally()

    def feed(self, data: bytes) -> None:
        t = self.tally
        t.inputs += 1
        signal.setitimer(signal.ITIMER_REAL, self.limit)
        try:
            doc = formats.parse(data, self.fmt, source="fuzz", name="seed")
        except FormatError:
            t.format_errors += 1
            return
        except Hang:
            t.findings.append(f"hang over {self.limit} s on {data[:80]!r}")
            return
        except Exception as exc:  # noqa: BLE001 - the finding we are looking for
            t.findings.append(f"{type(exc).__name__}: {exc} on {data[:80]!r}")
            return
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        t.parsed += 1
        if t.inputs % self.import_every == 0:
            self.check_import(doc, data)

    def check_import(self, doc: Document, data: bytes) -> None:
        before = self.kb.frameworks()
        try:
            self.kb.import_document(doc, "seed")
        except KBError:
            if self.kb.frameworks() != before:
                self.tally.findings.append(f"partial import of {data[:80]!r}")
            return
        undo = self.kb.transactions()[-1].txid
        self.kb.undo(undo)


def documents() -> st.SearchStrategy[Document]:
    names = st.text(min_size=1, max_size=12).filter(str.strip)
    return st.lists(names, max_size=8, unique=True).flatmap(
        lambda ns: st.builds(
            Document,
            st.just("doc"),
            st.just([ArgumentRecord(n) for n in ns]),
            st.lists(
                st.tuples(st.sampled_from(ns), st.sampled_from(ns)).map(
                    lambda e: RelationRecord("attack", *e)
                ),
                max_size=12,
            )
            if ns
            else st.just([]),
        )
    )


def structured(fuzzer: Fuzzer, count: int, seed: int) -> None:
    """``count`` hypothesis documents, written by the format's writer, then mutated."""
    rng = random.Random(seed)

    @settings(
        max_examples=count,
        database=None,
        deadline=None,
        derandomize=True,
        suppress_health_check=list(HealthCheck),
    )
    @given(documents())
    def run(doc: Document) -> None:
        try:
            text = formats.write(doc, fuzzer.fmt).encode()
        except FormatError:
            return  # a name the format cannot express
        fuzzer.feed(text if rng.random() < 0.1 else mutate(text, rng))

    run()


def inputs(fmt: str, count: int, seed: int) -> Iterator[bytes]:
    """``count`` mutated seed files and random byte strings."""
    rng = random.Random(seed)
    valid = formats.write(SEED_DOC, fmt).encode()
    for _ in range(count):
        yield mutate(valid, rng) if rng.random() < 0.6 else random_bytes(fmt, rng)


def fuzz(fmt: str, n: int, kb: KnowledgeBase, limit: float = 2.0, import_every: int = 50) -> Tally:
    """Run ``n`` inputs (a fifth structured) against ``fmt``; returns the tally."""
    signal.signal(signal.SIGALRM, _alarm)
    kb.import_document(SEED_DOC)
    fuzzer = Fuzzer(fmt, kb, limit, import_every)
    structured(fuzzer, n // 5, seed=len(fmt))
    for data in inputs(fmt, n - fuzzer.tally.inputs, seed=len(fmt)):
        fuzzer.feed(data)
    return fuzzer.tally


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--inputs", type=int, default=100_000)
    parser.add_argument("--formats", default=",".join(READABLE))
    parser.add_argument("--limit", type=float, default=2.0, help="seconds per input")
    parser.add_argument("--import-every", type=int, default=50)
    parser.add_argument("--json", type=Path)
    opts = parser.parse_args()
    results = {}
    table = Table(title=f"Parser fuzzing, {opts.inputs:,} inputs per format")
    for column in ("format", "inputs", "FormatError", "parsed", "findings", "seconds"):
        table.add_column(column, justify="left" if column == "format" else "right")
    with tempfile.TemporaryDirectory(prefix="seewhy-fuzz-") as tmp:
        for fmt in opts.formats.split(","):
            start = time.perf_counter()
            with KnowledgeBase(f"sqlite:///{tmp}/{fmt}.db") as kb:
                tally = fuzz(fmt, opts.inputs, kb, opts.limit, opts.import_every)
            seconds = time.perf_counter() - start
            results[fmt] = {
                "inputs": tally.inputs,
                "format_errors": tally.format_errors,
                "parsed": tally.parsed,
                "findings": len(tally.findings),
                "seconds": round(seconds, 1),
            }
            table.add_row(fmt, *(f"{v:,}" for v in results[fmt].values()))
            for finding in tally.findings[:10]:
                print(f"{fmt}: {finding}", file=sys.stderr)
    Console().print(table)
    if opts.json:
        opts.json.write_text(json.dumps(results, indent=2) + "\n")
    sys.exit(1 if any(r["findings"] for r in results.values()) else 0)


if __name__ == "__main__":
    main()
