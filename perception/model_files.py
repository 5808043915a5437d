"""Saved model directories (Local-HDP agent, part segmenter).

* Reading: a file that is malformed is one :class:`ModelFormatError` naming the
  directory, not a traceback. A missing file stays a :class:`FileNotFoundError`,
  which callers answer with how to teach a model.
* Writing: :func:`replaced` writes a model into a fresh folder beside its directory
  and swaps it in whole, so a failed save leaves the old model, carrying over
  the old blobs asked for; :func:`blob_name` names a blob after what it holds;
  :func:`check_target` refuses a directory that holds anything else;
  :func:`updating` lets two teachers of one model take turns.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import shutil
import tempfile
import zipfile
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np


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


def check_target(directory: str | Path, saved: bool, kind: str) -> None:
    """Refuse a save target that exists and is neither empty nor (``saved``) a saved
    ``kind``, so that nothing else is ever replaced."""
    directory = Path(directory)
    if directory.exists() and not saved and any(directory.iterdir()):
        raise FileExistsError(
            f"{directory} holds other files, not a {kind}; give an empty or new directory"
        )


@contextmanager
def replaced(directory: str | Path, keep: Iterable[Path] = ()) -> Iterator[Path]:
    """A fresh folder beside ``directory`` to write a model into; when the block ends
    without an error it replaces ``directory`` whole (which may not exist yet),
    with the files ``keep`` of the old model carried over (hard links, or copies
    where the file system has none) unless the block wrote them or they are gone.
    On an error the folder is removed and ``directory`` is left as it was."""
    directory = Path(directory).resolve()
    directory.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f"{directory.name}.saving-", dir=directory.parent))
    try:
        yield staging
        for old in keep:
            _carry(old, staging / old.name)
        if directory.exists():
            retired = staging.with_name(staging.name.replace(".saving-", ".replaced-"))
            directory.rename(retired)
            staging.rename(directory)
            shutil.rmtree(retired)
        else:
            staging.rename(directory)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def _carry(old: Path, target: Path) -> None:
    if not old.is_file() or target.exists():
        return
    try:
        os.link(old, target)
    except OSError:
        shutil.copy2(old, target)


def blob_name(kind: str, state: dict[str, np.ndarray], label: str = "") -> str:
    """``<kind>_<digest>.npz``: a SHA-256 digest of ``label`` and the arrays of
    ``state``, so that a blob's name changes exactly when what it holds does."""
    digest = hashlib.sha256(label.encode())
    for key in sorted(state):
        digest.update(key.encode() + np.ascontiguousarray(state[key]).tobytes())
    return f"{kind}_{digest.hexdigest()[:20]}.npz"


@contextmanager
def updating(directory: str | Path) -> Iterator[None]:
    """Hold ``directory``'s update lock (an ``fcntl`` lock on a file beside it) so
    that two processes that load, teach and save the same model take turns
    instead of one overwriting the other's teaching."""
    directory = Path(directory).resolve()
    directory.parent.mkdir(parents=True, exist_ok=True)
    lock = directory.with_name(f".{directory.name}.lock")
    with lock.open("a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
