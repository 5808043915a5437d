"""Reading a saved model directory (Local-HDP agent, part segmenter): a file in it
that is malformed is one :class:`ModelFormatError` naming the directory, not a
traceback. A missing file stays a :class:`FileNotFoundError`, which callers
answer with how to teach a model."""

from __future__ import annotations

import zipfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


class ModelFormatError(ValueError):
    """A saved model that cannot be read: ``directory: cannot read the saved model: …``."""

    def __init__(self, directory: str | Path, problem: str) -> None:
        super().__init__(f"{directory}: cannot read the saved model: {problem}")


@contextmanager
def reading_model(directory: str | Path) -> Iterator[None]:
    """Turn what a malformed header or blob raises into :class:`ModelFormatError`."""
    try:
        yield
    except KeyError as exc:
        raise ModelFormatError(directory, f"a file lacks the entry {exc}") from exc
    except (ValueError, TypeError, EOFError, zipfile.BadZipFile) as exc:
        raise ModelFormatError(directory, str(exc)) from exc
