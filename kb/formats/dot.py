"""Graphviz DOT export (``.dot``); there is no DOT reader.

Every node id is a quoted string (so DOT keywords and odd characters are
safe) with the argument's display text as ``label``.  Attacks are solid edges
with the normal arrowhead; supports are dashed with an open (``empty``)
arrowhead.  In quoted strings ``\\`` and ``"`` are backslash-escaped and a
newline is written as ``\\n``.
"""

from __future__ import annotations

from kb.formats._common import check_writable
from kb.formats.document import Document

SUPPORT_STYLE = 'style=dashed, arrowhead=empty, color="#2a7ab0"'
ATTACK_STYLE = 'style=solid, arrowhead=normal, color="#b02a2a"'


def quote(text: str) -> str:
    """``text`` as a DOT double-quoted string."""
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'


def write(doc: Document) -> str:
    """Write ``doc`` as a DOT digraph."""
    check_writable(doc, "dot")
    lines = [f"digraph {quote(doc.name)} {{"]
    lines += [f"  {quote(a.name)} [label={quote(a.display)}];" for a in doc.arguments]
    for rel in doc.relations:
        style = ATTACK_STYLE if rel.kind == "attack" else SUPPORT_STYLE
        lines.append(f"  {quote(rel.src)} -> {quote(rel.dst)} [{style}];")
    lines.append("}")
    return "\n".join(lines) + "\n"
