"""The UCI data sets of thesis §2.3.4–2.3.5 as streams of ``(features, label)``.

* SPECT heart (``data/spect``, 80 + 187 rows, 22 binary features): the thesis
  feeds 40 randomly chosen instances online (§2.3.4, §2.5.1).
* Mushroom (``data/mushroom``, 8,124 rows, 22 nominal features): the first 500
  instances of a fresh shuffle in each run (§2.3.5).

Labels are the class values as strings; the learners only see them through
the success/failure of their guesses (§2.3.5).
"""

from __future__ import annotations

import csv
import random
from functools import cache
from pathlib import Path

DATA = Path(__file__).resolve().parent.parent / "data"
Row = tuple[dict[str, str], str]


def _read(path: Path) -> list[Row]:
    """Rows of a CSV with a header and the class in the first column."""
    with path.open(newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        header = next(reader)
        return [(dict(zip(header[1:], r[1:], strict=True)), r[0]) for r in reader if r]


@cache
def spect() -> tuple[Row, ...]:
    """All 267 SPECT rows (train then test)."""
    return tuple(
        row for part in ("SPECT.train", "SPECT.test") for row in _read(DATA / "spect" / part)
    )


@cache
def mushroom() -> tuple[Row, ...]:
    """All 8,124 mushroom rows."""
    return tuple(_read(DATA / "mushroom" / "mushrooms.csv"))


DATASETS = {"spect": (spect, 40), "mushroom": (mushroom, 500)}
"""Name → (rows, instances per run in the thesis protocol)."""


def stream(name: str, rng: random.Random, attempts: int | None = None) -> list[Row]:
    """One run: ``attempts`` (default: the thesis's count) rows of a fresh shuffle."""
    rows, default = DATASETS[name]
    data = list(rows())
    rng.shuffle(data)
    return data[: attempts or default]
