"""Trivial Graph Format (``.tgf``).

::

    a first argument
    b
    #
    a b
    b a support

Node lines ``<id> [label]`` come first, then a line holding only ``#``, then
edge lines ``<source> <target> [label]``.  The id is the argument's name (a
word without white space); the rest of a node line, stripped, is its label.
An edge labelled ``support`` is a support; one labelled ``attack``, or not at
all, an attack; any other label is an error.
Blank lines are skipped.  A file without ``#`` has nodes only; an empty file
is a valid framework with no arguments.  Duplicate node ids are an error,
duplicate edges collapse, self-attacks are kept.  The writer rejects names
containing white space (or the name ``#``) and writes labels on one line
(newlines become spaces, surrounding white space is dropped).
"""

from __future__ import annotations

from kb.formats._common import DocumentBuilder, FormatError, check_writable
from kb.formats.document import ArgumentRecord, Document, RelationRecord

SEPARATOR = "#"
EDGE_LABELS = {"": "attack", "attack": "attack", "support": "support"}
"""Edge label -> relation kind (no label: an attack)."""


def parse(text: str, source: str = "<string>", name: str = "default") -> Document:
    """Read a TGF file."""
    b = DocumentBuilder(source, name)
    in_edges = False
    for lineno, line in enumerate(text.split("\n"), 1):
        fields = line.split(None, 2)
        if not fields:
            continue
        if not in_edges and line.strip() == SEPARATOR:
            in_edges = True
        elif not in_edges:
            label = line.split(None, 1)[1].strip() if len(fields) > 1 else ""
            b.argument(ArgumentRecord(fields[0], label=label or None), lineno)
        elif len(fields) < 2:
            raise FormatError(
                f"expected an edge '<source> <target> [label]', got {line.strip()[:40]!r}",
                source,
                lineno,
            )
        else:
            kind = _edge_kind(fields[2].strip() if len(fields) == 3 else "")
            if kind is None:
                raise FormatError(
                    f"unknown edge label {fields[2].strip()[:40]!r} "
                    f"(an edge is labelled {', '.join(repr(k) for k in EDGE_LABELS if k)}, "
                    "or not at all for an attack)",
                    source,
                    lineno,
                )
            b.relation(RelationRecord(kind, *fields[:2]), lineno)
    return b.build()


def _edge_kind(label: str) -> str | None:
    """The relation kind of an edge label (None for a label that names none)."""
    return EDGE_LABELS.get(label)


def _one_line(label: str) -> str:
    return label.replace("\n", " ").strip()


def write(doc: Document) -> str:
    """Write ``doc`` as TGF (supports are edges labelled ``support``)."""
    check_writable(doc, "tgf")
    for arg in doc.arguments:
        if arg.name.split() != [arg.name] or arg.name == SEPARATOR:
            raise FormatError(
                f"TGF cannot express the argument name {arg.name!r} (white space or '#')",
                "<tgf writer>",
            )
    lines = [
        f"{a.name} {_one_line(a.label)}".rstrip() if a.label else a.name for a in doc.arguments
    ]
    lines.append(SEPARATOR)
    lines += [f"{s} {d}" for s, d in doc.attacks]
    lines += [f"{s} {d} support" for s, d in doc.supports]
    return "\n".join(lines) + "\n"
