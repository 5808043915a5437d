"""Interchange formats: read files into a :class:`Document`, write Documents out.

=========  =====================  ============  =====================================
name       extensions             read / write  module
=========  =====================  ============  =====================================
``i23``    ``.i23`` ``.af``       read, write   :mod:`kb.formats.iccma` (ICCMA'23)
``apx``    ``.apx``               read, write   :mod:`kb.formats.apx` (ASPARTIX)
``tgf``    ``.tgf``               read, write   :mod:`kb.formats.tgf`
``json``   ``.json``              read, write   :mod:`kb.formats.json_format` (seewhy)
``aif``    ``.aif`` ``.aif.json`` read, write   :mod:`kb.formats.aif` (AIFdb JSON)
``graphml`` ``.graphml``          read, write   :mod:`kb.formats.graphml`
``dot``    ``.dot`` ``.gv``       write         :mod:`kb.formats.dot` (Graphviz)
=========  =====================  ============  =====================================

A plain ``.json`` file is taken to be seewhy JSON; name AIF files ``*.aif.json``
(or pass ``fmt="aif"``).  Files are strict UTF-8 (a BOM is allowed).  Every
problem with an input — syntax, dangling references, binary junk — raises
:class:`FormatError` with the file and line; no other exception escapes a
parser for any input.  A file that carries a framework name (seewhy JSON,
GraphML) keeps it; otherwise the document is named ``name``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

from kb.formats import aif, apx, dot, graphml, iccma, json_format, tgf
from kb.formats._common import FormatError, decode, read_bytes
from kb.formats.document import ArgumentRecord, Document, RelationRecord
from reasoning.framework import AF, BAF


@dataclass(frozen=True)
class Format:
    """A registered format: its module, capabilities and file extensions."""

    name: str
    module: ModuleType
    extensions: tuple[str, ...]
    description: str

    @property
    def can_read(self) -> bool:
        return hasattr(self.module, "parse")

    @property
    def can_write(self) -> bool:
        return hasattr(self.module, "write")


FORMATS: dict[str, Format] = {
    f.name: f
    for f in (
        Format("i23", iccma, (".i23", ".af"), "ICCMA'23 abstract argumentation"),
        Format("apx", apx, (".apx",), "ASPARTIX facts arg/att/support"),
        Format("tgf", tgf, (".tgf",), "Trivial Graph Format"),
        Format("json", json_format, (".json",), "seewhy JSON (lossless, versioned)"),
        Format("aif", aif, (".aif", ".aif.json"), "AIF JSON (AIFdb)"),
        Format("graphml", graphml, (".graphml",), "GraphML"),
        Format("dot", dot, (".dot", ".gv"), "Graphviz DOT (export only)"),
    )
}


def _format(fmt: str, source: str, need: str) -> Format:
    info = FORMATS.get(fmt)
    if info is None:
        raise FormatError(f"unknown format {fmt!r} (known: {', '.join(FORMATS)})", source)
    if not getattr(info, f"can_{need}"):
        raise FormatError(f"format {fmt!r} cannot be {need}", source)
    return info


def format_names(need: str | None = None) -> list[str]:
    """The registered formats' names; with ``need`` (``"read"`` or ``"write"``) only
    those that can do it."""
    return [n for n, f in FORMATS.items() if need is None or getattr(f, f"can_{need}")]


def detect_format(path: str | Path, need: str | None = None) -> str:
    """The format named by the file's extension (the longest matching one wins).

    When none matches, the :class:`FormatError` names the formats to choose from:
    those that can ``need`` (``"read"`` or ``"write"``), every one when None."""
    name = Path(path).name.lower()
    matches = [
        (len(ext), f.name) for f in FORMATS.values() for ext in f.extensions if name.endswith(ext)
    ]
    if not matches:
        raise FormatError(
            "cannot tell the format from the file name; "
            f"choose one of {', '.join(format_names(need))}",
            str(path),
        )
    return max(matches)[1]


def parse(text: str | bytes, fmt: str, source: str = "<string>", name: str = "default") -> Document:
    """Parse ``text`` (bytes are decoded as UTF-8) in format ``fmt``."""
    module = _format(fmt, source, "read").module
    if isinstance(text, bytes):
        text = decode(text, source)
    return module.parse(text, source, name)


def write(doc: Document, fmt: str) -> str:
    """Serialise ``doc`` in format ``fmt``."""
    return _format(fmt, f"<{fmt} writer>", "write").module.write(doc)


def _read(path: str | Path, fmt: str | None) -> tuple[str, str]:
    fmt = fmt or detect_format(path, "read")
    _format(fmt, str(path), "read")
    return fmt, decode(read_bytes(path), str(path))


def read_document(path: str | Path, fmt: str | None = None, name: str = "default") -> Document:
    """Read a framework file into a :class:`Document` (format from ``fmt`` or the extension).

    Raises :class:`FormatError` for bad content and ``OSError`` if the file cannot be read.
    """
    fmt, text = _read(path, fmt)
    return FORMATS[fmt].module.parse(text, str(path), name)


def read_framework(path: str | Path, fmt: str | None = None) -> AF | BAF:
    """Read a framework file into the reasoning layer's AF/BAF value.

    ICCMA'23 files take the numpy fast path (:func:`iccma.parse_framework_fast`).
    """
    fmt, text = _read(path, fmt)
    if fmt == "i23":
        return iccma.parse_framework_fast(text, str(path))
    return FORMATS[fmt].module.parse(text, str(path)).to_framework()


__all__ = [
    "FORMATS",
    "ArgumentRecord",
    "Document",
    "Format",
    "FormatError",
    "RelationRecord",
    "detect_format",
    "format_names",
    "parse",
    "read_document",
    "read_bytes",
    "read_framework",
    "write",
]
