"""A saved model's blobs as KB facts, so that ``kb undo`` can take the model back.

A saved model is a directory of blobs, one per learned piece: a category's
Local-HDP model (:mod:`perception.agent`, subject ``category:<label>``) or a
(category, part) label's HDP (:mod:`perception.recognise`, subject
``part:<category>/<part>``). Each piece has one live fact
``(subject, <blob predicate>, <blob path>)``, beside any other facts about it
(``taught_views``). A blob is named after what it holds
(:func:`perception.model_files.blob_name`), so a save changes the facts of the
pieces that changed only, and the blobs the KB names, live or retracted, are
kept (:func:`named_blobs`, :func:`perception.model_files.replaced`): an undone save
finds the earlier state still on disk (:mod:`perception.model_sync`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


def named_blobs(kb, directory: Path, predicate: str) -> list[Path]:
    """The blobs in ``directory`` that a ``predicate`` fact of ``kb``, live or
    retracted, points at."""
    facts = kb.facts(predicate=predicate, retracted=True)
    paths = dict.fromkeys(Path(f["object"]) for f in facts)
    return [path for path in paths if path.parent == directory]


@dataclass(frozen=True)
class FactChanges:
    """What a save changes in the KB: live facts to retract (their ids) and
    ``(subject, predicate) → object`` facts to add."""

    retract: list[int]
    add: dict[tuple[str, str], str]

    def __bool__(self) -> bool:
        return bool(self.retract or self.add)

    def write(self, tx, framework: str | None = None) -> None:
        """Apply the changes in transaction ``tx`` (facts of ``framework``, if any)."""
        for fact_id in self.retract:
            tx.retract_fact(fact_id)
        for (subject, predicate), value in self.add.items():
            tx.add_fact(subject, predicate, value, framework=framework)


def fact_changes(
    kb,
    directory: Path,
    current: dict[tuple[str, str], str],
    predicates: tuple[str, ...],
    complete: bool = True,
) -> FactChanges:
    """The changes that make ``kb`` describe the model saved in ``directory``, whose
    pieces' facts are ``current`` (``predicates[0]`` is the blob predicate): a
    fact whose value changed is retracted and the new one added, and (when
    ``current`` is ``complete``) the facts of a piece whose blob was in
    ``directory`` but that the model no longer has are retracted. Another model's
    facts about the same subject are left alone."""
    live = {(f["subject"], f["predicate"]): f for p in predicates for f in kb.facts(predicate=p)}
    ours = {subject for (subject, predicate), f in live.items()
            if predicate == predicates[0] and Path(f["object"]).parent == directory}  # fmt: skip
    gone = [f["id"] for key, f in live.items()
            if complete and key[0] in ours and key not in current]  # fmt: skip
    add = {key: value for key, value in current.items()
           if key not in live or live[key]["object"] != value}  # fmt: skip
    replaced = [live[key]["id"] for key in add if key in live]
    return FactChanges(gone + replaced, add)
