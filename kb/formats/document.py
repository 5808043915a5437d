"""The neutral in-memory form every interchange format reads into and writes from.

A :class:`Document` is a framework as the KB stores it: arguments with their
optional structure (premises → conclusion), weight, kind and provenance, and
attack / support relations with weight and provenance.  Parsers produce a
Document; writers consume one; the KB bulk-imports and exports Documents; and
``Document.to_framework()`` gives the reasoning layer's AF/BAF value.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from reasoning.framework import AF, BAF

SOURCES = ("learner", "perception", "expert", "import")
RELATION_KINDS = ("attack", "support")


@dataclass(frozen=True)
class ArgumentRecord:
    """One argument.  ``name`` is its identifier inside the framework."""

    name: str
    label: str | None = None
    premises: tuple[str, ...] = ()
    conclusion: str | None = None
    weight: float | None = None
    kind: str | None = None
    source: str = "import"
    actor: str | None = None

    @property
    def display(self) -> str:
        return self.label if self.label is not None else self.name


@dataclass(frozen=True)
class RelationRecord:
    """An attack or a support from ``src`` to ``dst`` (argument names)."""

    kind: str
    src: str
    dst: str
    weight: float | None = None
    provenance: str = "import"


@dataclass
class Document:
    """A framework in transit between a file, the KB and the reasoning layer."""

    name: str = "default"
    arguments: list[ArgumentRecord] = field(default_factory=list)
    relations: list[RelationRecord] = field(default_factory=list)

    @property
    def attacks(self) -> list[tuple[str, str]]:
        return [(r.src, r.dst) for r in self.relations if r.kind == "attack"]

    @property
    def supports(self) -> list[tuple[str, str]]:
        return [(r.src, r.dst) for r in self.relations if r.kind == "support"]

    def to_framework(self) -> AF | BAF:
        """A BAF when the document has supports or weights, otherwise an AF."""
        names = [a.name for a in self.arguments]
        sup = [r for r in self.relations if r.kind == "support"]
        arg_w = {a.name: a.weight for a in self.arguments if a.weight is not None}
        if not sup and not arg_w:
            return AF(names, self.attacks)
        return BAF(
            names,
            self.attacks,
            [(r.src, r.dst) for r in sup],
            support_weights={(r.src, r.dst): r.weight for r in sup if r.weight is not None},
            argument_weights=arg_w,
        )

    @classmethod
    def from_framework(cls, fw: AF, name: str = "default", source: str = "import") -> Document:
        """Wrap a reasoning value (names only, no structure) as a Document."""
        args = [ArgumentRecord(a, source=source) for a in fw.names]
        rels = [RelationRecord("attack", a, b, provenance=source) for a, b in sorted(fw.attacks)]
        if isinstance(fw, BAF):
            rels += [
                RelationRecord(
                    "support", a, b, weight=fw.support_weights.get((a, b)), provenance=source
                )
                for a, b in sorted(fw.supports)
            ]
            args = [
                ArgumentRecord(a, weight=fw.argument_weights.get(a), source=source)
                for a in fw.names
            ]
        return cls(name=name, arguments=args, relations=rels)
