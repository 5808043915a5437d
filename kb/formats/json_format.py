"""seewhy JSON: the project's own lossless, versioned interchange format.

::

    {"format": "seewhy", "version": 1, "name": "default",
     "arguments": [{"name": "a", "label": null, "premises": [], "conclusion": null,
                    "weight": null, "kind": null, "source": "import", "actor": null}],
     "relations": [{"kind": "attack", "src": "a", "dst": "a", "weight": null,
                    "provenance": "import"}]}

Every field of :class:`~kb.formats.document.ArgumentRecord` and
:class:`~kb.formats.document.RelationRecord` is kept.  On reading, only
``format``, ``version``, argument ``name`` and relation ``kind``/``src``/``dst``
are required; absent or null fields take the record defaults.  ``name`` in the
file wins over the ``name`` argument of :func:`parse` (which is the fallback).
A file of a later version is rejected rather than half-read.  An empty file is
an error.  Error lines are those of the offending argument/relation object.
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any

from kb.formats import _json
from kb.formats._common import (
    DocumentBuilder,
    check_writable,
    kind_problem,
    name_problem,
    source_problem,
    text_problem,
    weight_problem,
)
from kb.formats.document import ArgumentRecord, Document, RelationRecord

FORMAT = "seewhy"
VERSION = 1


def _premises_problem(value: object) -> str | None:
    if not isinstance(value, list) or not all(isinstance(p, str) for p in value):
        return f"premises must be a list of strings, not {value!r}"
    return None


def _framework_name_problem(value: object) -> str | None:
    """Why ``value`` is not a framework name (a non-empty, storable string), or None
    (one of white space only is the KB's to refuse: the format keeps any other name)."""
    if not isinstance(value, str):
        return f"framework name must be a string, not {type(value).__name__}"
    if not value:
        return "empty framework name"
    return text_problem(value, "framework name")


def _argument(b: DocumentBuilder, obj: Any, path: _json.JsonPath) -> ArgumentRecord:
    obj = _json.expect_object(b, obj, path, "an argument")
    text = _json.string_problem
    return ArgumentRecord(
        name=_json.field(b, obj, path, "name", name_problem, required=True),
        label=_json.field(b, obj, path, "label", text),
        premises=tuple(_json.field(b, obj, path, "premises", _premises_problem) or ()),
        conclusion=_json.field(b, obj, path, "conclusion", text),
        weight=_float(_json.field(b, obj, path, "weight", weight_problem)),
        kind=_json.field(b, obj, path, "kind", text),
        source=_json.field(b, obj, path, "source", source_problem) or "import",
        actor=_json.field(b, obj, path, "actor", text),
    )


def _relation(b: DocumentBuilder, obj: Any, path: _json.JsonPath) -> RelationRecord:
    obj = _json.expect_object(b, obj, path, "a relation")
    text = _json.string_problem
    return RelationRecord(
        kind=_json.field(b, obj, path, "kind", kind_problem, required=True),
        src=_json.field(b, obj, path, "src", text, required=True),
        dst=_json.field(b, obj, path, "dst", text, required=True),
        weight=_float(_json.field(b, obj, path, "weight", weight_problem)),
        provenance=_json.field(b, obj, path, "provenance", text) or "import",
    )


def _float(value: float | None) -> float | None:
    return None if value is None else float(value)


def parse(text: str, source: str = "<string>", name: str = "default") -> Document:
    """Read a seewhy JSON document."""
    data = _json.load(text, source)
    b = _json.builder(text, source, name)
    root = _json.expect_object(b, data, (), "a seewhy JSON document")
    if root.get("format") != FORMAT:
        hint = " (this looks like AIF: use format 'aif')" if "nodes" in root else ""
        raise b.fail(f"not a seewhy JSON document: 'format' must be {FORMAT!r}{hint}", ())
    version = root.get("version")
    if version != VERSION or isinstance(version, bool):
        raise b.fail(f"unsupported seewhy JSON version {version!r} (this reader: {VERSION})", ())
    b.name = _json.field(b, root, (), "name", _framework_name_problem) or name
    for i, obj in enumerate(_json.array(b, root, (), "arguments")):
        b.argument(_argument(b, obj, ("arguments", i)), ("arguments", i))
    for i, obj in enumerate(_json.array(b, root, (), "relations")):
        b.relation(_relation(b, obj, ("relations", i)), ("relations", i))
    return b.build()


def write(doc: Document) -> str:
    """Serialise ``doc`` losslessly (one argument or relation per line)."""
    check_writable(doc, "json")

    def record(rec: ArgumentRecord | RelationRecord) -> dict[str, Any]:
        return {f.name: getattr(rec, f.name) for f in fields(rec)}

    return _json.dumps_rows(
        {
            "format": FORMAT,
            "version": VERSION,
            "name": doc.name,
            "arguments": [record(a) for a in doc.arguments],
            "relations": [record(r) for r in doc.relations],
        }
    )
