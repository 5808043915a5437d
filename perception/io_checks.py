"""Structural checks of point-cloud files, so that a broken file is refused, not half-read.

Open3D reads PLY and XYZ leniently: a PLY whose data ends early comes back with
the vertices it declared, partly made up, and an XYZ line that is not three
numbers is skipped, each with at most a warning on stderr.  These checks read
the file's own structure first and raise :class:`CloudFormatError`, naming the
file, the line and the problem, before Open3D reads it.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np


class CloudFormatError(ValueError):
    """A point-cloud file that is not what its format says: ``path[:line]: problem``."""

    def __init__(self, path: str | Path, problem: str, line: int | None = None) -> None:
        self.path, self.line, self.problem = Path(path), line, problem
        super().__init__(f"{self.located(str(path))}: {problem}")

    def located(self, name: str) -> str:
        """``name:line``, or ``name`` when the problem has no line (``name`` may be
        the file's name as a user knows it, not the path that was read)."""
        return f"{name}:{self.line}" if self.line else name


_PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}  # fmt: skip
_PLY_FORMATS = ("ascii", "binary_little_endian", "binary_big_endian")


@dataclass
class PlyElement:
    """One ``element`` of a PLY header: its name, count, scalar property types (``None``
    for a list property) and the header line that declares it."""

    name: str
    count: int
    line: int
    properties: dict[str, str | None]

    def record_size(self) -> int | None:
        """Bytes per binary record, or ``None`` when a list property makes it vary."""
        if any(t is None for t in self.properties.values()):
            return None
        return sum(np.dtype(t).itemsize for t in self.properties.values())


def header_lines(path: Path, raw: bytes) -> Iterator[tuple[int, str, int]]:
    """``(line number, text, offset after the line)`` of each line, read lazily, so
    that the binary data after a header is never split or decoded."""
    pos, number = 0, 0
    while pos < len(raw):
        end = raw.find(b"\n", pos)
        end = len(raw) if end < 0 else end
        number += 1
        try:
            text = raw[pos:end].decode("ascii").strip()
        except UnicodeDecodeError:
            raise CloudFormatError(path, "non-ASCII bytes in the header", number) from None
        pos = end + 1
        yield number, text, pos


def ply_header(path: Path, raw: bytes) -> tuple[str, list[PlyElement], int, int]:
    """``(format, elements, data offset, header lines)`` of a PLY file."""
    fmt, elements = None, []
    for number, text, offset in header_lines(path, raw):
        word, *rest = text.split() or [""]
        if number == 1:
            if text != "ply":
                raise CloudFormatError(path, "not a PLY file (the first line is not 'ply')", 1)
            continue
        if word in ("", "comment", "obj_info"):
            continue
        if word == "end_header":
            if fmt is None:
                raise CloudFormatError(path, "no 'format' line in the header", number)
            return fmt, elements, offset, number
        if word == "format":
            if not rest or rest[0] not in _PLY_FORMATS:
                raise CloudFormatError(path, f"unknown PLY format {' '.join(rest)!r}", number)
            fmt = rest[0]
        elif word == "element":
            if len(rest) != 2 or not rest[1].isdigit():
                raise CloudFormatError(path, "an element line is 'element NAME COUNT'", number)
            elements.append(PlyElement(rest[0], int(rest[1]), number, {}))
        elif word == "property":
            if not elements:
                raise CloudFormatError(path, "a property before any element", number)
            elements[-1].properties[rest[-1]] = _ply_property(path, rest, number)
        else:
            raise CloudFormatError(path, f"{word!r} is not a PLY header keyword", number)
    raise CloudFormatError(path, "the header has no 'end_header' line")


def _ply_property(path: Path, words: list[str], number: int) -> str | None:
    """The numpy type of a scalar property line (``None`` for a list property)."""
    if words and words[0] == "list" and len(words) == 4:
        return None
    if len(words) == 2 and words[0] in _PLY_TYPES:
        return _PLY_TYPES[words[0]]
    raise CloudFormatError(path, f"bad property line 'property {' '.join(words)}'", number)


def check_ply(path: Path) -> int:
    """Check a PLY file's header and its vertex data; returns the number of vertices.

    The vertex element must have ``x y z``.  ASCII vertex lines must hold one number
    per property; binary data must hold every declared vertex.  Elements before the
    vertices are skipped by their count (in binary, only when their records have a
    fixed size; otherwise the vertex data is left to Open3D and its count to
    :func:`check_count`).
    """
    raw = path.read_bytes()
    fmt, elements, offset, length = ply_header(path, raw)
    vertex = next((e for e in elements if e.name == "vertex"), None)
    if vertex is None:
        raise CloudFormatError(path, "no 'element vertex' in the header", length)
    missing = [c for c in "xyz" if c not in vertex.properties]
    if missing:
        raise CloudFormatError(path, f"the vertices lack {', '.join(missing)}", vertex.line)
    before = elements[: elements.index(vertex)]
    if fmt == "ascii":
        skip = sum(e.count for e in before)  # one line per record
        body = raw[offset:].split(b"\n")[skip:]
        check_number_lines(
            path, body, length + 1 + skip, len(vertex.properties), count=vertex.count
        )
        return vertex.count
    sizes = [e.record_size() for e in before]
    size = vertex.record_size()
    if size is None or None in sizes:
        return vertex.count
    start = offset + sum(e.count * n for e, n in zip(before, sizes, strict=True))
    held = max(0, len(raw) - start) // size
    if held < vertex.count:
        problem = f"the binary data ends after {held} of the {vertex.count} vertices"
        raise CloudFormatError(path, problem)
    return vertex.count


def check_xyz(path: Path) -> None:
    """Every non-blank line of an XYZ file (``.xyz``, ``.xyzn``, ``.xyzrgb``) starts with
    three numbers."""
    raw = path.read_bytes()
    lines = raw.split(b"\n")
    check_number_lines(path, lines, 1, 3, exact=False)


def check_number_lines(
    path: Path,
    lines: list[bytes],
    first: int,
    width: int,
    *,
    count: int | None = None,
    exact: bool = True,
    noun: str = "vertices",
) -> list[list[str]]:
    """The first ``count`` (or all) non-blank ``lines``, numbered from ``first``, hold
    ``width`` numbers each (at least ``width`` unless ``exact``); returns their tokens."""
    rows: list[list[str]] = []
    for number, chunk in enumerate(lines, start=first):
        if count is not None and len(rows) == count:
            return rows
        try:
            tokens = chunk.decode("ascii").split()
        except UnicodeDecodeError:
            raise CloudFormatError(path, "non-ASCII bytes in the data", number) from None
        if not tokens:
            continue
        if len(tokens) < width or (exact and len(tokens) != width):
            expected = f"{width}" if exact else f"at least {width}"
            problem = f"expected {expected} numbers, found {len(tokens)}"
            raise CloudFormatError(path, problem, number)
        for token in tokens[:width]:
            try:
                float(token)
            except ValueError:
                raise CloudFormatError(path, f"{token!r} is not a number", number) from None
        rows.append(tokens)
    if count is not None and len(rows) < count:
        problem = f"the data ends after {len(rows)} of the {count} {noun}"
        raise CloudFormatError(path, problem, first + len(lines) - 1)
    return rows


def check_count(path: Path, read: int, declared: int) -> None:
    """Open3D read as many points as the file declares."""
    if read != declared:
        raise CloudFormatError(path, f"Open3D read {read} of the {declared} declared vertices")
