"""Reclaim the disk that a saved model's undo history takes: drop the blobs of its
earlier states.

A save keeps every blob of its directory that a KB fact names, live or retracted
(:mod:`perception.model_facts`), so that ``kb undo`` can take the model back to
any earlier state (:mod:`perception.model_sync`). Each teach therefore adds one
blob per piece it changed (about 37 KB per Local-HDP category, 16 KB per part
label), and nothing removes them. :func:`prune` removes the blobs of a model
directory that neither the model nor a live fact of the KB uses:

* those whose facts were all retracted before ``before`` (all of them when it is
  ``None``): the earlier states of pieces. Undoing a transaction that retracted
  one of them (:attr:`PrunedBlob.undoes`) is refused from then on, by
  :func:`perception.model_sync.undo`, which names the missing file;
* those that no fact of the KB names (left by saves made with another KB).

A KB that names no file of the directory at all (a mistyped ``--kb``, a fresh
one) is refused (:class:`kb.errors.NotFoundError`): every blob but the ones in
use would look unnamed.

What the model answers, its files in use and the KB itself do not change. The
directory is held under its update lock (:func:`perception.model_files.updating`),
so no teacher saves while blobs are chosen and removed.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

from kb.errors import NotFoundError
from perception import model_files
from perception.model_sync import KINDS, SavedKind, blob_facts


@dataclass(frozen=True)
class PrunedBlob:
    """A blob :func:`prune` removes (or would remove)."""

    path: Path
    size: int
    """Bytes."""
    subjects: list[str]
    """The pieces whose earlier state it holds; none for a file no fact names."""
    undoes: list[int]
    """The transactions whose ``kb undo`` would need it, and is refused without it."""


@dataclass(frozen=True)
class Pruning:
    """What :func:`prune` removes from ``directory``, and how many blobs it keeps."""

    directory: Path
    removed: list[PrunedBlob]
    kept: int

    @property
    def size(self) -> int:
        """Bytes the removed blobs take."""
        return sum(blob.size for blob in self.removed)

    @property
    def undoes(self) -> list[int]:
        """Every transaction whose undo the pruning rules out."""
        return sorted({txid for blob in self.removed for txid in blob.undoes})

    def to_dict(self) -> dict:
        return {
            "directory": str(self.directory),
            "removed": [
                {"file": b.path.name, "bytes": b.size, "pieces": b.subjects, "undoes": b.undoes}
                for b in self.removed
            ],
            "kept": self.kept,
            "bytes": self.size,
            "undoes": self.undoes,
        }


def prune(
    kb, directory: str | Path, before: datetime | None = None, dry_run: bool = False
) -> Pruning:
    """Remove the blobs of the model saved in ``directory`` that are neither in use
    nor named by a fact of ``kb`` retracted at or after ``before`` (an aware time;
    ``None``: any time); ``dry_run`` only reports them."""
    directory = Path(directory).resolve()
    kinds = [kind for kind in KINDS if kind.saved_in(directory)]
    if not kinds:
        raise FileNotFoundError(f"{directory} holds no saved perception model or part segmenter")
    with model_files.updating(directory):
        facts = {kind: [f for f in blob_facts(kb, kind) if Path(f["object"]).parent == directory]
                 for kind in kinds}  # fmt: skip
        if not any(facts.values()):
            raise NotFoundError(
                f"no fact of this KB names a file of the model in {directory}, so its "
                "undo history cannot be told apart; prune with the KB it was taught with"
            )
        times = {t.txid: datetime.fromisoformat(t.time) for t in kb.transactions()}

        def old(txid: int) -> bool:
            return before is None or times[txid] < before

        removed, kept = [], 0
        for kind in kinds:
            blobs, held = _prunable(kind, facts[kind], directory, old)
            removed += blobs
            kept += held
        if not dry_run:
            for blob in removed:
                blob.path.unlink()
    return Pruning(directory, removed, kept)


def _prunable(
    kind: SavedKind, facts: list[dict], directory: Path, old
) -> tuple[list[PrunedBlob], int]:
    """The blobs of ``kind`` in ``directory`` to remove, given the blob ``facts`` that
    name files there (``old(txid)``: whether a retraction is old enough), and how
    many stay."""
    used = set(kind.pieces(directory).values())
    subjects: dict[str, list[str]] = {}
    undoes: dict[str, list[int]] = {}
    for f in facts:
        path = Path(f["object"])
        if f["retracted_tx"] is None or not old(f["retracted_tx"]):
            used.add(path.name)
        subjects.setdefault(path.name, []).append(f["subject"])
        undoes.setdefault(path.name, []).append(f["retracted_tx"])
    files = sorted(directory.glob(kind.pattern))
    removed = [
        PrunedBlob(
            path,
            path.stat().st_size,
            sorted(set(subjects.get(path.name, []))),
            sorted(set(undoes.get(path.name, []))),
        )
        for path in files
        if path.name not in used
    ]
    return removed, len(files) - len(removed)
