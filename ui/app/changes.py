"""Expert changes to a framework: preview what they would do, then commit them.

A change is one of :class:`AddArgument`, :class:`RetractArgument`,
:class:`AddRelation` or :class:`RetractRelation`.  :func:`preview` reads the
framework at its current revision, has the KB check the change in a
transaction that is rolled back (so every refusal comes from the KB's own
rules and nothing is written), and applies the change to the in-memory
document to tell which arguments would change status.  :func:`commit` writes
it with ``expected_revision`` set to the previewed revision, so a change based
on a framework that someone else has since edited is refused
(:class:`~kb.errors.StaleRevisionError`), never silently merged.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from kb.formats.document import ArgumentRecord, Document, RelationRecord
from kb.store import KnowledgeBase, Transaction
from ui.app.status import StatusChange, status_diff


@dataclass(frozen=True)
class AddArgument:
    """Add argument ``name``; learner-style arguments carry premises and a conclusion."""

    name: str
    label: str | None = None
    premises: tuple[str, ...] = ()
    conclusion: str | None = None

    def describe(self) -> str:
        rule = f" ({', '.join(self.premises)} → {self.conclusion})" if self.conclusion else ""
        return f"add argument {self.name!r}{rule}"

    def apply(self, doc: Document) -> Document:
        record = ArgumentRecord(
            self.name, self.label, self.premises, self.conclusion, source="expert"
        )
        return replace(doc, arguments=[*doc.arguments, record])

    def perform(self, target: KnowledgeBase | Transaction, framework: str, **meta: Any) -> Any:
        return target.add_argument(
            framework,
            self.name,
            label=self.label,
            premises=self.premises,
            conclusion=self.conclusion,
            **meta,
        )


@dataclass(frozen=True)
class RetractArgument:
    """Retract argument ``name`` together with every relation touching it."""

    name: str

    def describe(self) -> str:
        return f"retract argument {self.name!r} and its relations"

    def apply(self, doc: Document) -> Document:
        return replace(
            doc,
            arguments=[a for a in doc.arguments if a.name != self.name],
            relations=[r for r in doc.relations if self.name not in (r.src, r.dst)],
        )

    def perform(self, target: KnowledgeBase | Transaction, framework: str, **meta: Any) -> Any:
        return target.retract_argument(framework, self.name, **meta)


@dataclass(frozen=True)
class AddRelation:
    """Add an attack or a support ``src -> dst``."""

    kind: str
    src: str
    dst: str

    def describe(self) -> str:
        return f"add {self.kind} {self.src} → {self.dst}"

    def apply(self, doc: Document) -> Document:
        record = RelationRecord(self.kind, self.src, self.dst, provenance="expert")
        return replace(doc, relations=[*doc.relations, record])

    def perform(self, target: KnowledgeBase | Transaction, framework: str, **meta: Any) -> Any:
        return target.add_relation(framework, self.kind, self.src, self.dst, **meta)


@dataclass(frozen=True)
class RetractRelation:
    """Retract the attack or support ``src -> dst``."""

    kind: str
    src: str
    dst: str

    def describe(self) -> str:
        return f"retract {self.kind} {self.src} → {self.dst}"

    def apply(self, doc: Document) -> Document:
        gone = (self.kind, self.src, self.dst)
        return replace(doc, relations=[r for r in doc.relations if (r.kind, r.src, r.dst) != gone])

    def perform(self, target: KnowledgeBase | Transaction, framework: str, **meta: Any) -> Any:
        return target.retract_relation(framework, self.kind, self.src, self.dst, **meta)


Change = AddArgument | RetractArgument | AddRelation | RetractRelation


@dataclass(frozen=True)
class Preview:
    """A checked change, the revision it was checked against, and its effect on statuses."""

    framework: str
    change: Change
    revision: int
    semantics: str
    effects: tuple[StatusChange, ...]


class _RollBack(Exception):
    """Raised inside a dry-run transaction so that the KB rolls it back."""


def preview(kb: KnowledgeBase, framework: str, change: Change, semantics: str) -> Preview:
    """Check ``change`` against the KB (raises :class:`~kb.errors.KBError` when refused;
    nothing is written either way) and compute which statuses it would change."""
    revision = kb.revision(framework)
    try:
        with kb.transaction(source="expert") as tx:
            tx.check_revision(framework, revision)
            change.perform(tx, framework)
            raise _RollBack
    except _RollBack:
        pass
    doc = kb.export_document(framework, at_revision=revision)
    after = change.apply(doc).to_framework()
    effects = status_diff(doc.to_framework(), after, semantics)
    return Preview(framework, change, revision, semantics, tuple(effects))


def commit(pending: Preview, kb: KnowledgeBase, *, actor: str, note: str | None) -> int:
    """Write the previewed change, refused if the framework moved past the previewed
    revision; returns the transaction id."""
    return pending.change.perform(
        kb,
        pending.framework,
        actor=actor,
        note=note or None,
        source="expert",
        expected_revision=pending.revision,
    )
