"""Checkpoint a learner to the KB and restore it; keep expert knowledge in step.

A learner's framework holds, with source/provenance ``learner``:

* one argument of kind ``learner`` whose ``label`` is the class and whose
  ``conclusion`` is a JSON object: constructor parameters, the behaviour order
  and the state of the learner's RNG (so a restored learner makes the very same
  random choices);
* its arguments (kinds ``behaviour``, ``supporter``, ``hypothesis``,
  ``pruned``) and relations (attacks, weighted supports) — see each learner's
  ``records``.

:meth:`Persistent.save` writes the difference to what is stored in one
transaction (expert attacks on an argument that has to be rewritten are
written again).  :meth:`Persistent.load` rebuilds the learner from the
``learner`` records and :meth:`Persistent.attach` ties it to the framework so
that the ``expert`` arguments and attacks there take part in each prediction
(re-read whenever the framework's revision moves).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar, Self

from kb.errors import NotFoundError
from kb.formats.document import ArgumentRecord, Document, RelationRecord
from kb.store import KnowledgeBase
from learners.expert import ExpertKnowledge, ExpertRule

META = "learner"
"""Name and kind of the argument that carries a learner's parameters."""


@dataclass(frozen=True)
class Records:
    """A learner's state as KB records (all with source ``learner``)."""

    params: dict[str, Any]
    arguments: list[ArgumentRecord]
    relations: list[RelationRecord]


def argument(name: str, kind: str, **fields: Any) -> ArgumentRecord:
    """An argument record written by a learner."""
    return ArgumentRecord(name=name, kind=kind, source="learner", **fields)


def relation(kind: str, src: str, dst: str, weight: float | None = None) -> RelationRecord:
    """A relation record written by a learner."""
    return RelationRecord(kind, src, dst, weight, "learner")


def behaviour_attacks(behaviours: list[str]) -> list[RelationRecord]:
    """Every behaviour node attacks every other (Eq. 2.6, Algorithm 3.2 step 1)."""
    return [relation("attack", a, b) for a in behaviours for b in behaviours if a != b]


def rng_state(state: list) -> tuple:
    """``random.Random.getstate()`` back from its JSON form."""
    version, internal, gauss = state
    return version, tuple(internal), gauss


def read_expert(kb: KnowledgeBase, framework: str) -> ExpertKnowledge:
    """The ``expert`` arguments and attacks of ``framework`` (see :mod:`learners.expert`)."""
    rules, others = [], []
    for a in kb.arguments(framework):
        if a.source != "expert":
            continue
        if a.conclusion and a.premises:
            weight = 1.0 if a.weight is None else a.weight
            rules.append(ExpertRule(a.name, a.premises, a.conclusion, weight))
        else:
            others.append(a.name)
    attacks = tuple(
        (r.src, r.dst)
        for r in kb.relations(framework)
        if r.kind == "attack" and r.provenance == "expert"
    )
    return ExpertKnowledge(tuple(rules), tuple(others), attacks)


def _arg_key(a: ArgumentRecord) -> tuple:
    return (a.label, tuple(a.premises), a.conclusion, a.weight, a.kind)


class Persistent:
    """Save / load / attach for a learner that implements ``records`` and ``restore``."""

    kind: ClassVar[str]
    _link: tuple[KnowledgeBase, str, int] | None = None

    def records(self) -> Records:  # pragma: no cover - implemented by the learners
        raise NotImplementedError

    def restore(self, params: dict[str, Any], arguments: list[ArgumentRecord], relations) -> None:
        raise NotImplementedError  # pragma: no cover

    def set_expert(self, expert: ExpertKnowledge) -> None:
        raise NotImplementedError  # pragma: no cover

    def save(
        self,
        kb: KnowledgeBase,
        name: str,
        actor: str | None = None,
        also: Callable[[Any], None] | None = None,
    ) -> int:
        """Write the learner to framework ``name``; returns the transaction id.
        ``also(tx)`` writes more in the same transaction (what a model saved
        beside the learner records, so that one undo takes both back)."""
        rec = self.records()
        meta = argument(META, META, label=self.kind, conclusion=json.dumps(rec.params))
        want_args = {a.name: a for a in [meta, *rec.arguments]}
        want_rels = {(r.kind, r.src, r.dst): r for r in rec.relations}
        try:
            have_args = {a.name: a for a in kb.arguments(name) if a.source == "learner"}
            all_rels = kb.relations(name)
        except NotFoundError:
            have_args, all_rels = {}, []
        have_rels = {(r.kind, r.src, r.dst): r for r in all_rels if r.provenance == "learner"}
        gone = {
            n
            for n, a in have_args.items()
            if n not in want_args or _arg_key(a) != _arg_key(want_args[n])
        }
        expert_rels = [
            r for r in all_rels if r.provenance != "learner" and (r.src in gone or r.dst in gone)
        ]
        with kb.transaction(actor=actor, source="learner", note=f"{self.kind} checkpoint") as tx:
            tx.framework_id(name, create=True)
            for key, r in have_rels.items():
                if (
                    r.src not in gone
                    and r.dst not in gone
                    and (key not in want_rels or want_rels[key].weight != r.weight)
                ):
                    tx.retract_relation(name, *key)
            for n in gone:
                tx.retract_argument(name, n)
            kept = set(have_args) - gone
            new_rels = [
                r
                for key, r in want_rels.items()
                if not (r.src in kept and r.dst in kept and have_rels.get(key) == r)
            ]
            new_args = [a for n, a in want_args.items() if n not in kept]
            tx.import_document(Document(name, new_args, new_rels), name)
            for r in expert_rels:
                tx.add_relation(
                    name, r.kind, r.src, r.dst, weight=r.weight, provenance=r.provenance
                )
            if also is not None:
                also(tx)
            return tx.txid

    @classmethod
    def load(cls, kb: KnowledgeBase, name: str) -> Self:
        """The learner saved in framework ``name``, attached to it (see :meth:`attach`)."""
        try:
            args = [a for a in kb.arguments(name) if a.source == "learner"]
        except NotFoundError:
            raise NotFoundError(f"the KB has no framework {name!r} to load from") from None
        meta = next((a for a in args if a.kind == META), None)
        if meta is None or meta.label != cls.kind:
            raise NotFoundError(f"framework {name!r} holds no saved {cls.kind} learner")
        rels = [r for r in kb.relations(name) if r.provenance == "learner"]
        learner = cls.__new__(cls)
        learner.restore(json.loads(meta.conclusion), [a for a in args if a is not meta], rels)
        learner.attach(kb, name)
        return learner

    def attach(self, kb: KnowledgeBase, name: str) -> None:
        """Let the expert arguments of framework ``name`` take part in predictions."""
        self._link = (kb, name, -1)
        self.sync()

    def sync(self) -> None:
        """Re-read the expert overlay when the attached framework's revision moved."""
        if self._link is None:
            return
        kb, name, seen = self._link
        revision = kb.revision(name)
        if revision != seen:
            self.set_expert(read_expert(kb, name))
            self._link = (kb, name, revision)
