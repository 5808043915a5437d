"""A saved model's blobs as KB facts, so that ``kb undo`` can take the model back.

A saved model is a directory of blobs, one per learned piece: a category's
Local-HDP model (:mod:`perception.agent`, subject ``category:<label>``) or a
(category, part) label's HDP (:mod:`perception.recognise`, subject
``part:<category>/<part>``). Each piece has one live fact
``(subject, <blob predicate>, <blob path>)``, beside any other facts about it
(``taught_views``), all written in one transaction: that is how a fact that
names no file is known to belong to one model (:func:`owners`), so two models of
one KB can hold a piece of the same name (``category:mug``) without touching each
other's facts. A blob is named after what it holds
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
    ``(subject, predicate) → object`` facts to add; ``moved_from``: the folders the
    model was moved from, whose facts go with it (:func:`fact_changes`)."""

    retract: list[int]
    add: dict[tuple[str, str], str]
    moved_from: tuple[Path, ...] = ()

    def __bool__(self) -> bool:
        return bool(self.retract or self.add)

    def write(self, tx, framework: str | None = None) -> None:
        """Apply the changes in transaction ``tx`` (facts of ``framework``, if any)."""
        for fact_id in self.retract:
            tx.retract_fact(fact_id)
        for (subject, predicate), value in self.add.items():
            tx.add_fact(subject, predicate, value, framework=framework)


def owners(facts: list[dict], predicate: str) -> dict[int, Path]:
    """The model directory each of ``facts`` (with ``created_tx``) belongs to, by id:
    a ``predicate`` fact's is its blob's folder; another fact's is that of the blob
    fact of its subject written in the same transaction (a piece's facts are
    written together, :func:`fact_changes`). A fact with no such blob fact has none."""
    at = {(f["subject"], f["created_tx"]): Path(f["object"]).parent
          for f in facts if f["predicate"] == predicate}  # fmt: skip
    return {f["id"]: at[key] for f in facts if (key := (f["subject"], f["created_tx"])) in at}


def owned_facts(kb, predicates: tuple[str, ...]) -> tuple[list[dict], dict[int, Path]]:
    """Every ``predicates`` fact of ``kb``, live and retracted, and the directory of
    the model each belongs to (:func:`owners`; ``predicates[0]`` names the blobs)."""
    facts = [f for p in predicates for f in kb.facts(predicate=p, retracted=True)]
    return facts, owners(facts, predicates[0])


def model_facts(kb, directory: Path, predicates: tuple[str, ...]) -> list[dict]:
    """The ``predicates`` facts of ``kb``, live and retracted, that belong to the model
    saved in ``directory`` (:func:`owned_facts`)."""
    facts, owner = owned_facts(kb, predicates)
    return [f for f in facts if owner.get(f["id"]) == directory]


def fact_changes(
    kb,
    directory: Path,
    current: dict[tuple[str, str], str],
    predicates: tuple[str, ...],
    complete: bool = True,
) -> FactChanges:
    """The changes that make ``kb`` describe the model saved in ``directory``, whose
    pieces' facts are ``current`` (``predicates[0]`` is the blob predicate): every
    fact of a piece whose facts changed is retracted and written again, so that a
    piece's facts share their transaction (:func:`owners`), and (when ``current``
    is ``complete``) the facts of a piece that the model no longer has are
    retracted. Another model's facts, of the same subject or not, are left alone,
    but for those of a model moved here: when a live fact names a blob that is no
    longer where it says and whose name (a digest of what the blob holds) is one of
    ``current``'s, every live fact of that folder's model goes."""
    facts, owner = owned_facts(kb, predicates)
    live = [f for f in facts if f["retracted_tx"] is None]
    ours = {(f["subject"], f["predicate"]): f for f in live if owner.get(f["id"]) == directory}
    changed = {key[0] for key, value in current.items()
               if key not in ours or ours[key]["object"] != value}  # fmt: skip
    add = {key: value for key, value in current.items() if key[0] in changed}
    retract = [f["id"] for key, f in ours.items()
               if key[0] in changed or (complete and key not in current)]  # fmt: skip
    blobs = {Path(value).name for (_, predicate), value in current.items()
             if predicate == predicates[0]}  # fmt: skip
    moved = {owner[f["id"]] for f in live
             if f["predicate"] == predicates[0] and owner[f["id"]] != directory
             and Path(f["object"]).name in blobs and not Path(f["object"]).exists()}  # fmt: skip
    retract += [f["id"] for f in live if owner.get(f["id"]) in moved]
    return FactChanges(retract, add, tuple(sorted(moved)))
