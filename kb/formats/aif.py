"""AIF JSON as AIFdb serves it (``.aif``, ``.aif.json``).

::

    {"nodes": [{"nodeID": "1", "text": "It rains", "type": "I"},
               {"nodeID": "2", "text": "Default Conflict", "type": "CA"},
               {"nodeID": "3", "text": "Stay in", "type": "I"}],
     "edges": [{"edgeID": "e1", "fromID": "1", "toID": "2"},
               {"edgeID": "e2", "fromID": "2", "toID": "3"}],
     "locutions": []}

I-nodes are arguments: ``nodeID`` (a string or an integer) is the name, and
``text`` the label (None when equal to the name).  A CA-node (conflict)
between I-nodes is an attack, ``I(a) → CA → I(b)``; an RA-node (inference) is
a support from each premise to each conclusion.  Nodes of other types (L, YA,
TA, MA, PA — the dialogue layer) and edges not of the form I → CA/RA → I
(for example undercuts, which target an S-node) are skipped: a framework has
no edges onto relations.  ``nodes`` is required; duplicate node ids, edges
to unknown nodes, and a CA/RA-node that an I-node enters but no edge leaves
(or that leads to an I-node but no edge enters) are errors; an empty file is
an error.  Weights, structure
and provenance are not written.  The writer names S-nodes with a prefix
(``s``, ``s_`` …) that no argument name starts with.
"""

from __future__ import annotations

from kb.formats import _json
from kb.formats._common import DocumentBuilder, check_writable, name_problem
from kb.formats.document import ArgumentRecord, Document, RelationRecord

RELATION_NODES = {"CA": "attack", "RA": "support"}
RELATION_TEXT = {"CA": "Default Conflict", "RA": "Default Inference"}
NODE_WORDS = {"CA": "conflict", "RA": "inference"}


def _node_id_problem(value: object) -> str | None:
    if isinstance(value, int) and not isinstance(value, bool):
        return None
    return name_problem(value)


def parse(text: str, source: str = "<string>", name: str = "default") -> Document:
    """Read an AIF JSON document."""
    data = _json.load(text, source)
    b = _json.builder(text, source, name)
    root = _json.expect_object(b, data, (), "an AIF document")
    types: dict[str, str] = {}
    for i, node in enumerate(_json.array(b, root, (), "nodes", required=True)):
        path = ("nodes", i)
        node = _json.expect_object(b, node, path, "a node")
        node_id = str(_json.field(b, node, path, "nodeID", _node_id_problem, required=True))
        kind = _json.field(b, node, path, "type", _json.string_problem, required=True)
        label = _json.field(b, node, path, "text", _json.string_problem)
        if node_id in types:
            raise b.fail(f"duplicate nodeID {node_id!r}", path)
        types[node_id] = kind
        if kind == "I":
            b.argument(ArgumentRecord(node_id, label=None if label == node_id else label), path)
    into: dict[str, list[str]] = {}
    out_of: dict[str, list[str]] = {}
    first_edge: dict[tuple[str, str], _json.JsonPath] = {}  # (node, "in"/"out") -> its first
    for i, edge in enumerate(_json.array(b, root, (), "edges")):
        path = ("edges", i)
        edge = _json.expect_object(b, edge, path, "an edge")
        ends = [
            str(_json.field(b, edge, path, key, _node_id_problem, required=True))
            for key in ("fromID", "toID")
        ]
        for end in ends:
            if end not in types:
                raise b.fail(f"edge names unknown node {end!r}", path)
        src, dst = ends
        first_edge.setdefault((src, "out"), path)
        first_edge.setdefault((dst, "in"), path)
        if types[src] == "I" and types[dst] in RELATION_NODES:
            into.setdefault(dst, []).append(src)
        elif types[src] in RELATION_NODES and types[dst] == "I":
            out_of.setdefault(src, []).append(dst)
    _check_relation_ends(b, types, (into, out_of), first_edge)
    for node_id, kind in types.items():
        if kind in RELATION_NODES:
            for premise in into.get(node_id, []):
                for conclusion in out_of.get(node_id, []):
                    b.relation(RelationRecord(RELATION_NODES[kind], premise, conclusion), ())
    return b.build()


def _check_relation_ends(
    b: DocumentBuilder,
    types: dict[str, str],
    ends: tuple[dict[str, list[str]], dict[str, list[str]]],
    first_edge: dict[tuple[str, str], _json.JsonPath],
) -> None:
    """Refuse a CA- or RA-node that an I-node's edge enters but no edge leaves (the
    relation has no target), or that has an edge to an I-node but none into it (no
    source), at the line of that edge: dropping it would lose the relation."""
    into, out_of = ends
    for node_id, kind in types.items():
        if kind not in RELATION_NODES:
            continue
        what = f"{NODE_WORDS[kind]} node {node_id!r} ({kind})"
        relation = RELATION_NODES[kind]
        if node_id in into and (node_id, "out") not in first_edge:
            raise b.fail(
                f"{what} has no outgoing edge: the {relation} from {into[node_id][0]!r} "
                "has no target",
                first_edge[node_id, "in"],
            )
        if node_id in out_of and (node_id, "in") not in first_edge:
            raise b.fail(
                f"{what} has no incoming edge: the {relation} on {out_of[node_id][0]!r} "
                "has no source",
                first_edge[node_id, "out"],
            )


def write(doc: Document) -> str:
    """Write ``doc`` as AIF JSON: one I-node per argument, one CA/RA-node per relation."""
    check_writable(doc, "aif")
    prefix = "s"
    while any(a.name.startswith(prefix) for a in doc.arguments):
        prefix += "_"
    nodes = [{"nodeID": a.name, "text": a.display, "type": "I"} for a in doc.arguments]
    edges = []
    for k, rel in enumerate(doc.relations, 1):
        node_type = "CA" if rel.kind == "attack" else "RA"
        node_id = f"{prefix}{k}"
        nodes.append({"nodeID": node_id, "text": RELATION_TEXT[node_type], "type": node_type})
        edges.append({"edgeID": f"{node_id}a", "fromID": rel.src, "toID": node_id})
        edges.append({"edgeID": f"{node_id}b", "fromID": node_id, "toID": rel.dst})
    return _json.dumps_rows({"nodes": nodes, "edges": edges, "locutions": []})
