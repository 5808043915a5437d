"""Undo a KB transaction, and bring the Local-HDP models it touched along.

A saved agent's categories are KB facts, ``(category:<label>, local_hdp_model,
<blob path>)`` beside ``taught_views`` (:meth:`perception.agent.PerceptionAgent.save`),
so undoing a ``perceive teach`` or ``perceive forget`` brings back the facts of
the model as it was before. The model directory follows them: a blob is named
after the state it holds (:func:`perception.local_hdp.blob_name`) and is kept
while a KB fact names it, so the earlier state is still on disk, and
:func:`undo` points the directory at the blobs the KB names once the undo is
done. A forgotten category comes back and answers exactly as before; an undone
teach takes the category back to the views it had.

Before anything is written, every blob the undo would bring back must be
there (a model saved since without the KB may have dropped it); otherwise the
undo is refused (:class:`FileNotFoundError` naming the category and the file)
and neither the KB nor the model changes. The directories are held under their
update locks throughout, so no teacher saves in between.
"""

from __future__ import annotations

from contextlib import ExitStack
from pathlib import Path

from perception.agent import MODEL_FACTS, PerceptionAgent
from perception.local_hdp import saved_categories


def undo(kb, txid: int, **meta) -> int:
    """Undo transaction ``txid`` of ``kb`` (``meta``: actor, note, source of the new
    transaction) and re-point every saved agent whose category facts it changes;
    returns the new transaction's id."""
    with ExitStack() as held:
        for directory in _touched(_blob_facts(kb), txid):
            held.enter_context(PerceptionAgent.updating(directory))
        facts = _blob_facts(kb)  # again, now that no teacher can save
        after = {d: _named_after_undo(facts, txid, d) for d in _touched(facts, txid)}
        for directory, blobs in after.items():
            for label, name in blobs.items():
                if not (directory / name).is_file():
                    raise FileNotFoundError(
                        f"undoing transaction {txid} brings back category {label!r} of "
                        f"{directory}, but its model {directory / name} is gone"
                    )
        new = kb.undo(txid, **meta)
        for directory, blobs in after.items():
            PerceptionAgent.load(directory, blobs).save(directory, kb, meta.get("actor"))
    return new


def forgotten(kb, directory: str | Path) -> dict[str, int]:
    """The categories that ``directory``'s model had and has no more (forgotten, or
    their first teach undone), each with the transaction that dropped it: the one
    whose :func:`undo` brings it back. A transaction that gave the category's facts
    to another model saved with the same KB dropped nothing of this one."""
    directory = Path(directory).resolve()
    every = _blob_facts(kb)
    replaced = {(f["subject"], f["created_tx"]) for f in every}
    facts = [f for f in every if Path(f["object"]).parent == directory]
    present = set(saved_categories(directory))
    present |= {_label(f) for f in facts if f["retracted_tx"] is None}
    dropped: dict[str, int] = {}
    for f in facts:
        if _label(f) not in present and (f["subject"], f["retracted_tx"]) not in replaced:
            dropped[_label(f)] = max(dropped.get(_label(f), 0), f["retracted_tx"])
    return dropped


def _label(fact: dict) -> str:
    return fact["subject"].removeprefix("category:")


def _blob_facts(kb) -> list[dict]:
    return kb.facts(predicate=MODEL_FACTS[0], retracted=True)


def _touched(facts: list[dict], txid: int) -> list[Path]:
    """The saved agents' directories holding a blob that transaction ``txid`` named."""
    changed = [f for f in facts if txid in (f["created_tx"], f["retracted_tx"])]
    named = {Path(f["object"]).parent for f in changed}
    return sorted(d for d in named if PerceptionAgent.saved_in(d))


def _named_after_undo(facts: list[dict], txid: int, directory: Path) -> dict[str, str]:
    """Label → blob file name of ``directory``'s categories once ``txid`` is undone:
    the live facts it did not create and the facts it retracted. The categories the
    model has keep their order; those brought back follow."""
    blobs = {}
    for f in facts:
        path = Path(f["object"])
        live = f["retracted_tx"] is None and f["created_tx"] != txid
        if path.parent == directory and (live or f["retracted_tx"] == txid):
            blobs[_label(f)] = path.name
    order = list(saved_categories(directory))
    rank = {label: i for i, label in enumerate(order)}
    return dict(sorted(blobs.items(), key=lambda kv: rank.get(kv[0], len(order))))
