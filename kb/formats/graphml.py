"""GraphML (``.graphml``), read and write.

One directed ``<graph>``; its ``id`` is the document name (the ``name``
argument of :func:`parse` is the fallback).  Nodes are arguments (``id`` =
name), edges are relations.  Data keys, matched by ``attr.name``:

* nodes: ``label``, ``kind``, ``weight`` (double), ``source``, ``actor``,
  ``conclusion``, ``premises`` (a JSON list of strings);
* edges: ``kind`` (``attack``, the default, or ``support``), ``weight``,
  ``provenance``.

Other keys and elements (``desc``, ports, yEd graphics) are ignored; key
``<default>`` values apply.  Nested graphs, hyperedges and undirected edges
are errors.  Safety: documents with a DTD (hence any entity declaration) are
rejected, so entity-expansion bombs and external entities cannot occur.  An
empty file is an error.  The writer rejects characters XML 1.0 cannot hold
(most C0 control characters); ``\\t``, ``\\n`` and ``\\r`` survive as
character references.
"""

from __future__ import annotations

import json
import re
import xml.parsers.expat as expat
from dataclasses import dataclass, field

from kb.formats._common import (
    DocumentBuilder,
    FormatError,
    check_writable,
    kind_problem,
    parse_weight,
    require_content,
    source_problem,
)
from kb.formats.document import ArgumentRecord, Document, RelationRecord

NAMESPACE = "http://graphml.graphdrawing.org/xmlns"
NODE_KEYS = {
    "label": "string",
    "kind": "string",
    "weight": "double",
    "source": "string",
    "actor": "string",
    "conclusion": "string",
    "premises": "string",
}
EDGE_KEYS = {"kind": "string", "weight": "double", "provenance": "string"}
_NOT_XML = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")
_ESCAPES = str.maketrans(
    {
        "&": "&amp;",
        "<": "&lt;",
        ">": "&gt;",
        '"': "&quot;",
        "\t": "&#9;",
        "\n": "&#10;",
        "\r": "&#13;",
    }
)


@dataclass
class _Element:
    """A node or edge as read: XML attributes, ``data`` texts by key id, line."""

    attrs: dict[str, str]
    line: int
    data: dict[str, tuple[str, int]] = field(default_factory=dict)


class _Reader:
    """Expat event handlers collecting keys, the graph, nodes and edges."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.parser = expat.ParserCreate(encoding="utf-8")
        self.parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
        self.parser.StartDoctypeDeclHandler = self._doctype
        self.parser.StartElementHandler = self._start
        self.parser.EndElementHandler = self._end
        self.parser.CharacterDataHandler = self._text
        self.stack: list[str] = []
        self.keys: dict[str, tuple[str, str, str | None]] = {}  # id -> (for, attr.name, default)
        self.graph: dict[str, str] | None = None
        self.nodes: list[_Element] = []
        self.edges: list[_Element] = []
        self._owner: _Element | None = None
        self._text_parts: list[str] | None = None
        self._pending: tuple[str, int] = ("", 0)  # data key (or key id for <default>), line

    def fail(self, message: str, line: int | None = None) -> FormatError:
        at = self.parser.CurrentLineNumber if line is None else line
        return FormatError(message, self.source, at)

    def _doctype(self, *_: object) -> None:
        raise self.fail("DTDs (and so entities) are not allowed in GraphML input")

    def _start(self, tag: str, attrs: dict[str, str]) -> None:
        name = tag.rpartition(":")[2]
        parent = self.stack[-1] if self.stack else None
        line = self.parser.CurrentLineNumber
        self.stack.append(name)
        if parent is None and name != "graphml":
            raise self.fail(f"not GraphML: the root element is <{name}>")
        if name == "key" and parent == "graphml":
            self._need(attrs, "id", name)
            key_id = attrs["id"]
            self.keys[key_id] = (attrs.get("for", "all"), attrs.get("attr.name", key_id), None)
            self._pending = (key_id, line)
        elif name == "default" and parent == "key":
            self._text_parts = []
        elif name == "graph":
            self._graph(attrs, parent)
        elif name in ("node", "edge") and parent == "graph":
            self._element(name, attrs, line)
        elif name == "hyperedge":
            raise self.fail("hyperedges are not supported")
        elif name == "data" and parent in ("node", "edge"):
            self._need(attrs, "key", name)
            self._pending = (attrs["key"], line)
            self._text_parts = []

    def _need(self, attrs: dict[str, str], attr: str, element: str) -> None:
        if attr not in attrs:
            raise self.fail(f"<{element}> without the '{attr}' attribute")

    def _graph(self, attrs: dict[str, str], parent: str | None) -> None:
        if parent != "graphml":
            raise self.fail("nested graphs are not supported")
        if self.graph is not None:
            raise self.fail("more than one graph in the file")
        if attrs.get("edgedefault", "directed") != "directed":
            raise self.fail("undirected graphs are not supported (attacks have a direction)")
        self.graph = attrs

    def _element(self, name: str, attrs: dict[str, str], line: int) -> None:
        if name == "node":
            self._need(attrs, "id", name)
            self.nodes.append(_Element(attrs, line))
        else:
            self._need(attrs, "source", name)
            self._need(attrs, "target", name)
            if attrs.get("directed", "true") != "true":
                raise self.fail("undirected edges are not supported (attacks have a direction)")
            self.edges.append(_Element(attrs, line))
        self._owner = self.nodes[-1] if name == "node" else self.edges[-1]

    def _end(self, tag: str) -> None:
        name = self.stack.pop()
        if self._text_parts is None or name not in ("data", "default"):
            return
        text, self._text_parts = "".join(self._text_parts), None
        key, line = self._pending
        if name == "default":
            domain, attr_name, _ = self.keys[key]
            self.keys[key] = (domain, attr_name, text)
        elif self._owner is not None:
            self._owner.data[key] = (text, line)

    def _text(self, data: str) -> None:
        if self._text_parts is not None:
            self._text_parts.append(data)

    def read(self, text: str) -> None:
        try:
            self.parser.Parse(text, True)
        except expat.ExpatError as exc:
            raise FormatError(
                f"invalid XML: {expat.ErrorString(exc.code)}", self.source, exc.lineno
            ) from None


def _values(
    reader: _Reader, element: _Element, domain: str, wanted: dict[str, str]
) -> dict[str, tuple[str, int]]:
    """``attr.name -> (text, line)`` for the keys in ``wanted`` (defaults applied)."""
    values: dict[str, tuple[str, int]] = {}
    for key_domain, attr_name, default in reader.keys.values():
        if key_domain in (domain, "all") and attr_name in wanted and default is not None:
            values[attr_name] = (default, element.line)
    for key_id, (text, line) in element.data.items():
        if key_id not in reader.keys:
            raise reader.fail(f"<data> uses undeclared key {key_id!r}", line)
        key_domain, attr_name, _ = reader.keys[key_id]
        if key_domain in (domain, "all") and attr_name in wanted:
            values[attr_name] = (text, line)
    return values


def _weight(b: DocumentBuilder, values: dict[str, tuple[str, int]]) -> float | None:
    if "weight" not in values:
        return None
    text, line = values["weight"]
    weight = parse_weight(text)
    if isinstance(weight, str):
        raise b.fail(weight, line)
    return weight


def _premises(b: DocumentBuilder, values: dict[str, tuple[str, int]]) -> tuple[str, ...]:
    if "premises" not in values:
        return ()
    text, line = values["premises"]
    try:
        premises = json.loads(text)
    except (json.JSONDecodeError, RecursionError):
        premises = None
    if not isinstance(premises, list) or not all(isinstance(p, str) for p in premises):
        raise b.fail(f"premises must be a JSON list of strings, not {text[:40]!r}", line)
    return tuple(premises)


def parse(text: str, source: str = "<string>", name: str = "default") -> Document:
    """Read a GraphML file."""
    require_content(text, source)
    reader = _Reader(source)
    reader.read(text)
    if reader.graph is None:
        raise FormatError("no <graph> element", source)
    b = DocumentBuilder(source, reader.graph.get("id") or name)
    for node in reader.nodes:
        values = _values(reader, node, "node", NODE_KEYS)
        text_of = {k: v for k, (v, _) in values.items()}
        source_value = text_of.get("source", "import")
        b.check(source_problem(source_value), values.get("source", ("", node.line))[1])
        record = ArgumentRecord(
            node.attrs["id"],
            label=text_of.get("label"),
            premises=_premises(b, values),
            conclusion=text_of.get("conclusion"),
            weight=_weight(b, values),
            kind=text_of.get("kind"),
            source=source_value,
            actor=text_of.get("actor"),
        )
        b.argument(record, node.line)
    for edge in reader.edges:
        values = _values(reader, edge, "edge", EDGE_KEYS)
        kind, kind_line = values.get("kind", ("attack", edge.line))
        b.check(kind_problem(kind), kind_line)
        provenance = values.get("provenance", ("import", 0))[0]
        record = RelationRecord(
            kind, edge.attrs["source"], edge.attrs["target"], _weight(b, values), provenance
        )
        b.relation(record, edge.line)
    return b.build()


def _xml(value: str) -> str:
    bad = _NOT_XML.search(value)
    if bad:
        raise FormatError(
            f"GraphML (XML 1.0) cannot hold the character U+{ord(bad.group()):04X} in {value!r}",
            "<graphml writer>",
        )
    return value.translate(_ESCAPES)


def _data(domain: str, values: dict[str, object]) -> str:
    parts = []
    for key, value in values.items():
        if value is None or value == ():
            continue
        text = json.dumps(list(value)) if isinstance(value, tuple) else str(value)
        parts.append(f'<data key="{domain}_{key}">{_xml(text)}</data>')
    return "".join(parts)


def write(doc: Document) -> str:
    """Write ``doc`` as GraphML with the data keys listed in the module docstring."""
    check_writable(doc, "graphml")
    lines = ['<?xml version="1.0" encoding="UTF-8"?>', f'<graphml xmlns="{NAMESPACE}">']
    for domain, keys in (("node", NODE_KEYS), ("edge", EDGE_KEYS)):
        lines += [
            f'  <key id="{domain}_{key}" for="{domain}" attr.name="{key}" attr.type="{kind}"/>'
            for key, kind in keys.items()
        ]
    lines.append(f'  <graph id="{_xml(doc.name)}" edgedefault="directed">')
    for a in doc.arguments:
        data = _data(
            "node",
            {
                "label": a.label,
                "kind": a.kind,
                "weight": a.weight,
                "source": a.source,
                "actor": a.actor,
                "conclusion": a.conclusion,
                "premises": a.premises,
            },
        )
        lines.append(f'    <node id="{_xml(a.name)}">{data}</node>')
    for r in doc.relations:
        data = _data("edge", {"kind": r.kind, "weight": r.weight, "provenance": r.provenance})
        lines.append(f'    <edge source="{_xml(r.src)}" target="{_xml(r.dst)}">{data}</edge>')
    lines += ["  </graph>", "</graphml>"]
    return "\n".join(lines) + "\n"
