"""Helpers shared by every format module: the error type, input decoding, value
checks, and :class:`DocumentBuilder`, which turns parsed records into a
:class:`~kb.formats.document.Document` with exact error locations.

Conventions common to all formats:

* Lines are numbered from 1 and separated by ``\\n`` only (``\\r`` is
  whitespace), so a line number is ``text.count("\\n", 0, pos) + 1``.
* Line 0 means "the whole file" (empty file, binary data, nesting too deep).
* Duplicate relations collapse to their first occurrence; self-attacks are kept.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable
from pathlib import Path
from typing import Any

from kb.formats.document import (
    RELATION_KINDS,
    SOURCES,
    ArgumentRecord,
    Document,
    RelationRecord,
)


class FormatError(ValueError):
    """Malformed input (or a document a format cannot express).

    ``str(err)`` is ``"source:line: message"``, or ``"source: message"`` when
    ``line`` is 0 (a problem with the whole file).
    """

    def __init__(self, message: str, source: str = "<string>", line: int = 0) -> None:
        super().__init__(message, source, line)
        self.message = message
        self.source = source
        self.line = line

    def __str__(self) -> str:
        if self.line:
            return f"{self.source}:{self.line}: {self.message}"
        return f"{self.source}: {self.message}"


def line_of(text: str, pos: int) -> int:
    """1-based number of the line holding character offset ``pos``."""
    return text.count("\n", 0, pos) + 1


def decode(data: bytes, source: str) -> str:
    """Decode file content as strict UTF-8 (a leading BOM is dropped).

    Invalid UTF-8 and NUL bytes (binary data) raise :class:`FormatError` at the
    line where they occur.
    """
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise FormatError(f"not UTF-8 text (byte 0x{data[exc.start]:02x})", source, line) from None
    nul = text.find("\0")
    if nul >= 0:
        raise FormatError("binary data (NUL byte)", source, line_of(text, nul))
    return text.removeprefix("\ufeff")


def require_content(text: str, source: str) -> None:
    """Reject an empty (or whitespace-only) file, for formats where that is an error."""
    if not text.strip():
        raise FormatError("empty file", source)


def name_problem(name: object) -> str | None:
    """Why ``name`` is not a valid argument name, or None when it is.

    A name is a non-empty string that can be stored as UTF-8 (no lone surrogates).
    """
    if not isinstance(name, str):
        return f"argument name must be a string, not {type(name).__name__}"
    if not name:
        return "empty argument name"
    return text_problem(name, "argument name")


def text_problem(value: str, what: str) -> str | None:
    """Why the string ``value`` cannot be stored (lone surrogates), or None."""
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:
        return f"{what} {value!r} is not valid Unicode text"
    return None


def weight_problem(value: object) -> str | None:
    """Why ``value`` is not a valid weight (a finite number), or None."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return f"weight must be a number, not {value!r}"
    if not math.isfinite(value):
        return f"weight must be finite, not {value!r}"
    return None


def parse_weight(text: str) -> float | str:
    """A weight written as text: the float, or a problem message."""
    try:
        value = float(text)
    except ValueError:
        return f"weight {text!r} is not a number"
    return weight_problem(value) or value


def source_problem(value: object) -> str | None:
    """Why ``value`` is not an argument source (one of ``SOURCES``), or None."""
    if value not in SOURCES:
        return f"argument source must be one of {', '.join(SOURCES)}, not {value!r}"
    return None


def kind_problem(value: object) -> str | None:
    """Why ``value`` is not a relation kind (``attack`` or ``support``), or None."""
    if value not in RELATION_KINDS:
        return f"relation kind must be 'attack' or 'support', not {value!r}"
    return None


class DocumentBuilder:
    """Collects arguments and relations while a file is parsed.

    Every record comes with a *location* ``where``: a line number for text
    formats, or anything else (a JSON path) that ``locate`` maps to a line.
    Relations are checked in :meth:`build`, so formats whose statements may
    come in any order (APX) can name an argument before declaring it.
    """

    def __init__(
        self,
        source: str,
        name: str,
        *,
        locate: Callable[[Any], int] = int,
        repeated_arguments: bool = False,
    ) -> None:
        self.source = source
        self.name = name
        self._locate = locate
        self._repeated_ok = repeated_arguments
        self._arguments: dict[str, ArgumentRecord] = {}
        self._relations: dict[tuple[str, str, str], tuple[RelationRecord, Hashable]] = {}

    def fail(self, message: str, where: Hashable) -> FormatError:
        """A :class:`FormatError` located at ``where`` (to be raised by the caller)."""
        return FormatError(message, self.source, self._locate(where))

    def check(self, problem: str | None, where: Hashable) -> None:
        """Raise at ``where`` when ``problem`` (a message from a ``*_problem`` helper) is set."""
        if problem is not None:
            raise self.fail(problem, where)

    def argument(self, record: ArgumentRecord, where: Hashable) -> None:
        """Declare an argument; a second declaration of a name is an error unless
        the format allows repeats (then the first one is kept)."""
        self.check(name_problem(record.name), where)
        if record.name in self._arguments:
            if self._repeated_ok:
                return
            raise self.fail(f"duplicate argument {record.name!r}", where)
        self._arguments[record.name] = record

    def relation(self, record: RelationRecord, where: Hashable) -> None:
        """Add an attack or support; a repeat of the same (kind, src, dst) is dropped."""
        self.check(kind_problem(record.kind), where)
        self._relations.setdefault((record.kind, record.src, record.dst), (record, where))

    def build(self) -> Document:
        """The document; raises at the first relation naming an undeclared argument."""
        for record, where in self._relations.values():
            for end in (record.src, record.dst):
                if end not in self._arguments:
                    raise self.fail(f"{record.kind} names unknown argument {end!r}", where)
        return Document(
            name=self.name,
            arguments=list(self._arguments.values()),
            relations=[record for record, _ in self._relations.values()],
        )


def check_writable(doc: Document, fmt: str) -> None:
    """Raise :class:`FormatError` (source ``<fmt writer>``) unless ``doc`` is a
    consistent document: valid unique names, relations between its arguments,
    known kinds and sources, finite weights."""
    where = f"<{fmt} writer>"
    names: set[str] = set()
    for arg in doc.arguments:
        problem = name_problem(arg.name) or source_problem(arg.source)
        if arg.weight is not None:
            problem = problem or weight_problem(arg.weight)
        if arg.name in names:
            problem = problem or f"duplicate argument {arg.name!r}"
        if problem:
            raise FormatError(problem, where)
        names.add(arg.name)
    for rel in doc.relations:
        problem = kind_problem(rel.kind)
        if rel.weight is not None:
            problem = problem or weight_problem(rel.weight)
        for end in (rel.src, rel.dst):
            if end not in names:
                problem = problem or f"{rel.kind} names unknown argument {end!r}"
        if problem:
            raise FormatError(problem, where)


def read_bytes(path: str | Path) -> bytes:
    """The content of the file ``path``; one that cannot be read raises an
    ``OSError`` of the same kind whose text is one line, ``path: reason`` (``no
    such file``, ``is a directory``, ``permission denied`` …)."""
    try:
        return Path(path).read_bytes()
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise IsADirectoryError(f"{path}: is a directory") from None
    except PermissionError:
        raise PermissionError(f"{path}: permission denied") from None
    except OSError as exc:
        reason = (exc.strerror or type(exc).__name__).lower()
        raise OSError(f"{path}: {reason}") from None
