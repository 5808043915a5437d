"""Keep the saved perception models and the KB in step: undo a KB transaction and
bring the models it touched along; refuse to retract a model's fact on its own.

Two kinds of saved model name their pieces' blobs in KB facts
(:mod:`perception.model_facts`): the Local-HDP agent, one fact per category
(``category:<label> local_hdp_model <blob>``, beside ``taught_views``;
:meth:`perception.agent.PerceptionAgent.save`), and the part recogniser's
segmenter, one fact per (category, part) label (``part:<category>/<part>
part_model <blob>``) in the transaction that checkpoints its AABL to
``see:aabl`` (:meth:`perception.recognise.Recogniser.save`). Undoing a
``perceive teach`` or ``forget``, or a ``see-teach`` / ``see-train``, brings
back the facts of the model as it was before (and, for the recogniser, its
AABL arguments). The model directory follows them: a blob is named after the
state it holds and kept while a KB fact names it, so the earlier state is
still on disk, and :func:`undo` points the directory at the blobs the KB
names once the undo is done. A forgotten category comes back and answers
exactly as before; an undone teach takes the model back to what it had.

Before anything is written, no later transaction may have changed a piece the
undo would take back, and every blob the undo would bring back must be there
(``seewhy kb prune``, or a model saved since without the KB, may have removed
it); otherwise the undo is refused (:class:`kb.errors.IntegrityError` naming the
later transaction to undo first, or the piece and the file) and neither the KB
nor the model changes. The directories are held under their
update locks throughout, so no teacher saves in between.

A model's facts are not retracted one by one (:func:`retract_fact`): the fact
would go while the model still has the piece. A category is forgotten with
``seewhy perceive forget``, a teach taken back with ``seewhy kb undo``: the
transaction to give it is the one that last wrote the piece
(:func:`last_written`), dropped it (:func:`forgotten`), or any of a Local-HDP
model's changes (:func:`model_changes`). The blobs of earlier states are removed
with :func:`perception.model_prune.prune`, after which the undos that needed them are
refused.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path

from kb.errors import IntegrityError
from perception import model_files
from perception.agent import MODEL_FACTS, PerceptionAgent
from perception.local_hdp import saved_categories
from perception.model_facts import named_blobs, owned_facts
from perception.parts import PartSegmenter
from perception.recognise import PART_MODEL, Recogniser, part_subject


@dataclass(frozen=True)
class SavedKind:
    """A kind of saved model whose pieces' blobs the KB names."""

    predicates: tuple[str, ...]
    """Its pieces' fact predicates, the one naming the blob first."""
    pattern: str
    """The glob of its blobs' file names."""
    saved_in: Callable[[Path], bool]
    pieces: Callable[[Path], dict[str, str]]
    """Subject → blob file name of the pieces saved in a directory, in their order."""
    follow: Callable[[Path, dict[str, str], object], None]
    """Point a directory at ``{subject: blob file name}`` (under its lock)."""

    @property
    def predicate(self) -> str:
        """The predicate of the facts that name its blobs."""
        return self.predicates[0]


def _follow_agent(directory: Path, blobs: dict[str, str], kb) -> None:
    labels = {_label(subject): name for subject, name in blobs.items()}
    PerceptionAgent.load(directory, labels).save(directory, kb)


def _follow_segmenter(directory: Path, blobs: dict[str, str], kb) -> None:
    segmenter = PartSegmenter.load(directory, list(blobs.values()))
    with model_files.replaced(directory, keep=named_blobs(kb, directory, PART_MODEL)) as staging:
        segmenter.save(staging)


LOCAL_HDP = SavedKind(
    MODEL_FACTS,
    "category_*.npz",
    PerceptionAgent.saved_in,
    lambda d: {f"category:{label}": name for label, name in saved_categories(d).items()},
    _follow_agent,
)
SEGMENTER = SavedKind(
    (PART_MODEL,),
    "parts_*.npz",
    Recogniser.saved_in,
    lambda d: {part_subject(*label): name for label, name in PartSegmenter.saved_labels(d).items()},
    _follow_segmenter,
)
KINDS = (LOCAL_HDP, SEGMENTER)


def undo(kb, txid: int, **meta) -> int:
    """Undo transaction ``txid`` of ``kb`` (``meta``: actor, note, source of the new
    transaction) and re-point every saved model whose pieces' facts it changes;
    returns the new transaction's id."""
    with ExitStack() as held:
        for kind in KINDS:
            for directory in _touched(kind, blob_facts(kb, kind), txid):
                held.enter_context(model_files.updating(directory))
        after, copies = [], []
        for kind in KINDS:
            facts = blob_facts(kb, kind)  # again, now that no teacher can save
            touched = _touched(kind, facts, txid)
            _refuse_gone(kind, facts, txid, touched)
            if not touched:
                continue
            copies += _stand_ins(kb, kind, txid)
            after += [(kind, d, _named_after_undo(kind, facts, txid, d, set(copies)))
                      for d in touched]  # fmt: skip
        for _, directory, blobs in after:
            for subject, name in blobs.items():
                if not (directory / name).is_file():
                    raise IntegrityError(
                        f"undoing transaction {txid} brings back {subject} of {directory}, "
                        f"but its model {directory / name} is gone (`seewhy kb prune` "
                        "removes earlier states, and so does a save without this KB)"
                    )
        new = kb.undo(txid, **meta)  # which retracts the copies too
        for kind, directory, blobs in after:
            kind.follow(directory, blobs, kb)
    return new


def _stand_ins(kb, kind: SavedKind, txid: int) -> list[int]:
    """The live facts that stand in for what ``txid`` wrote: copies of its facts
    that the undo of a later transaction restored (undo 3, then 2), which
    undoing ``txid`` retracts with it (:meth:`kb.store.KnowledgeBase.live_fact_copies`).
    A piece that a later transaction changed otherwise (taught again, forgotten,
    taught anew after ``txid`` forgot it) is refused
    (:class:`kb.errors.IntegrityError` naming the transaction to undo first):
    undoing ``txid`` would keep the later state, or bring back a second one."""
    facts, owner = owned_facts(kb, kind.predicates)
    copies = set(kb.live_fact_copies(txid))

    def key(f: dict) -> tuple[Path | None, str, str]:
        return owner.get(f["id"]), f["subject"], f["predicate"]

    live: dict[tuple[Path | None, str, str], list[dict]] = {}
    for f in facts:
        if f["retracted_tx"] is None:
            live.setdefault(key(f), []).append(f)
    wrote = {key(f): f for f in facts if f["created_tx"] == txid}
    dropped = [key(f) for f in facts if f["retracted_tx"] == txid]
    stand_ins = []
    for piece in dict.fromkeys([*wrote, *dropped]):
        ours, now = wrote.get(piece), live.get(piece, [])
        if ours is not None and ours["retracted_tx"] is None:
            continue  # as txid left it: the undo retracts it
        other = [f for f in now if f["id"] not in copies]
        if not other and (now or ours is None):
            stand_ins += [f["id"] for f in now]
            continue
        later = other[0]["created_tx"] if other else ours["retracted_tx"]
        undid = {t.txid: t.undoes for t in kb.transactions()}[later] == txid
        raise IntegrityError(
            f"cannot undo: transaction {txid} is undone already, by {later}"
            if undid else
            f"transaction {later} changed {piece[1]} after transaction {txid}; "
            f"undo {later} first (`seewhy kb undo {later}`)"
        )  # fmt: skip
    return stand_ins


def retract_fact(kb, fact_id: int, **meta) -> int:
    """Retract the live fact ``fact_id`` (``meta``: actor, note, source), unless it
    describes a model that its directory still holds (:class:`kb.errors.IntegrityError`
    saying how to drop that piece instead; the facts of a model removed can go);
    returns the transaction's id."""
    for kind in KINDS:
        facts, owner = owned_facts(kb, kind.predicates)
        for f in facts:
            if f["id"] != fact_id or f["retracted_tx"] is not None:
                continue
            if fact_id in owner and kind.saved_in(owner[fact_id]):
                raise IntegrityError(
                    f"fact {fact_id} ({f['subject']} {f['predicate']}) describes a saved model, "
                    "which would keep what the fact says; forget a category with `seewhy "
                    f"perceive forget`, or undo the teach that wrote it: `seewhy kb undo "
                    f"{f['created_tx']}`"
                )
    return kb.retract_fact(fact_id, **meta)


def last_written(kb, kind: SavedKind, directory: str | Path, subjects: list[str]) -> int | None:
    """The transaction that last wrote a live blob fact of ``subjects`` in ``directory``
    (of a model of ``kind``): after a teach, the one whose :func:`undo` takes it back."""
    directory = Path(directory).resolve()
    txids = [f["created_tx"] for f in blob_facts(kb, kind)
             if f["retracted_tx"] is None and f["subject"] in subjects
             and Path(f["object"]).parent == directory]  # fmt: skip
    return max(txids, default=None)


def model_changes(kb, directory: str | Path) -> list[dict]:
    """The transactions that changed the Local-HDP model saved in ``directory``, newest
    first, each a row: ``tx``, ``time``, ``actor``, ``change`` (the categories whose
    model it wrote and those it dropped, and which transaction it undid) and
    ``note``; any of them can be undone (:func:`undo`)."""
    directory = Path(directory).resolve()
    facts = [f for f in blob_facts(kb, LOCAL_HDP) if Path(f["object"]).parent == directory]
    wrote: dict[int, list[str]] = defaultdict(list)
    dropped: dict[int, list[str]] = defaultdict(list)
    for f in facts:
        wrote[f["created_tx"]].append(_label(f["subject"]))
    for f in facts:
        label, txid = _label(f["subject"]), f["retracted_tx"]
        if txid is not None and label not in wrote[txid]:
            dropped[txid].append(label)
    info = {t.txid: t for t in kb.transactions()}
    rows = []
    for txid in sorted(set(wrote) | set(dropped), reverse=True):
        t = info[txid]
        change = [f"{verb} {', '.join(labels)}"
                  for verb, labels in (("updated", wrote[txid]), ("dropped", dropped[txid]))
                  if labels]  # fmt: skip
        undid = "" if t.undoes is None else f"undid {t.undoes}: "
        rows.append({"tx": txid, "time": t.time, "actor": t.actor,
                     "change": undid + "; ".join(change), "note": t.note or ""})  # fmt: skip
    return rows


def _label(subject: str) -> str:
    return subject.removeprefix("category:")


def forgotten(kb, directory: str | Path) -> dict[str, int]:
    """The categories that the Local-HDP model in ``directory`` had and has no more
    (forgotten, or their first teach undone), each with the transaction that dropped
    it: the one whose :func:`undo` brings it back. A transaction that wrote the
    category anew dropped nothing; nor, in a KB written before two models could
    hold one category, did the save of another model that took its facts over."""
    directory = Path(directory).resolve()
    every = blob_facts(kb, LOCAL_HDP)
    replaced = {(f["subject"], f["created_tx"]) for f in every}
    facts = [f for f in every if Path(f["object"]).parent == directory]
    present = set(LOCAL_HDP.pieces(directory))
    present |= {f["subject"] for f in facts if f["retracted_tx"] is None}
    dropped: dict[str, int] = {}
    for f in facts:
        if f["subject"] not in present and (f["subject"], f["retracted_tx"]) not in replaced:
            label = _label(f["subject"])
            dropped[label] = max(dropped.get(label, 0), f["retracted_tx"])
    return dropped


def fact_models(kb) -> dict[int, Path]:
    """The directory of the saved model each model fact of ``kb`` belongs to, by fact
    id, for either kind (:func:`perception.model_facts.owners`: a blob's folder, and
    the facts written with the blob's)."""
    return {i: d for kind in KINDS for i, d in owned_facts(kb, kind.predicates)[1].items()}


def facts_of_model(kb, directory: str | Path) -> list[dict]:
    """The live facts of the model saved in ``directory``, oldest first, as
    :meth:`kb.store.KnowledgeBase.facts` gives them (:func:`fact_models`)."""
    directory, models = Path(directory).resolve(), fact_models(kb)
    return [f for f in kb.facts() if models.get(f["id"]) == directory]


def blob_facts(kb, kind: SavedKind) -> list[dict]:
    """Every fact of ``kb``, live or retracted, that names a blob of a ``kind`` model."""
    return kb.facts(predicate=kind.predicate, retracted=True)


def _named(facts: list[dict], txid: int) -> set[Path]:
    """The directories of the blobs whose facts transaction ``txid`` wrote or retracted."""
    return {Path(f["object"]).parent for f in facts if txid in (f["created_tx"], f["retracted_tx"])}


def _touched(kind: SavedKind, facts: list[dict], txid: int) -> list[Path]:
    """The saved models' directories holding a blob that transaction ``txid`` named."""
    return sorted(d for d in _named(facts, txid) if kind.saved_in(d))


def _refuse_gone(kind: SavedKind, facts: list[dict], txid: int, touched: list[Path]) -> None:
    """Refuse to undo ``txid`` when it changed a model that its directory holds no
    more (:class:`kb.errors.IntegrityError`): the undo could not take the model along."""
    for directory in sorted(_named(facts, txid) - set(touched)):
        raise IntegrityError(
            f"cannot undo: transaction {txid} changed the model in {directory}, which holds "
            "none now. A model moved elsewhere takes its facts along at its first save there; "
            "the facts of one removed can be retracted (`seewhy kb retract fact`)"
        )


def _named_after_undo(
    kind: SavedKind, facts: list[dict], txid: int, directory: Path, copies: set[int]
) -> dict[str, str]:
    """Subject → blob file name of the pieces in ``directory`` once ``txid`` is
    undone: the live facts it did not create (but the ``copies`` of what it wrote,
    :func:`_stand_ins`) and the facts it retracted. The pieces the model has keep
    their order; those brought back follow."""
    blobs = {}
    for f in facts:
        path = Path(f["object"])
        live = f["retracted_tx"] is None and f["created_tx"] != txid and f["id"] not in copies
        if path.parent == directory and (live or f["retracted_tx"] == txid):
            blobs[f["subject"]] = path.name
    rank = {subject: i for i, subject in enumerate(kind.pieces(directory))}
    return dict(sorted(blobs.items(), key=lambda kv: rank.get(kv[0], len(rank))))
