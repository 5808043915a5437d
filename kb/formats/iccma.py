"""ICCMA'23 abstract argumentation format (``.af``, ``.i23``).

::

    p af 3
    # a comment
    1 2
    2 3

The first line that is neither blank nor a comment must be the header
``p af <n>``; the arguments are ``1`` … ``n``.  Every other non-comment line is
one attack ``<i> <j>``.  Comment lines start with ``#``.  Blank lines are
skipped, ``\\r`` counts as white space.  Self-attacks are kept and duplicate
attacks collapse.  An empty file (or one with only comments) is an error,
"missing header", reported at line 0.  At most :data:`MAX_ARGUMENTS` arguments.

**Argument names** (a seewhy convention, invisible to other ICCMA tools).  The
arguments are named ``"1"`` … ``"n"`` unless a *name comment*

::

    #name 3 "left leg"

renames one: the index, then the name as a JSON string literal (so any
Unicode, quotes and newlines survive).  :func:`write` numbers the arguments
1..n in document order and emits a name comment for every argument whose name
is not already its number, so ``parse(write(doc))`` keeps names and order.  A
comment whose first word is ``#name`` (``#name`` then white space or the end of
the line) must be a well-formed name comment, else it is an error, so a
misspelt name is never silently dropped; other comments (``# name …``,
``#names …``) are ignored.

**The solver interface** (``seewhy solve``, ``seewhy-iccma``) reads a file with
``names=False`` (:func:`read_framework_indexed`): as the ICCMA'23 rules say,
every ``#`` line is then a comment, name comments included, and the arguments
are ``"1"`` … ``"n"``, so queries (``-a 3``) and witnesses (``w 1 3``) are
indices.  ``kb import`` and the other readers keep the names (``names=True``).

Supports cannot be expressed: :func:`write` rejects a document that has any.
Labels, weights and provenance are not written.

:func:`parse_framework_fast` reads straight into an :class:`~reasoning.AF`
with numpy (no per-attack Python objects): a million arguments with two
million attacks take about a second.  Errors are found with vectorised checks
and only the offending line is then examined, so line numbers stay exact.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

from kb.formats._common import FormatError, check_writable, decode, name_problem, read_bytes
from kb.formats.document import ArgumentRecord, Document, RelationRecord
from reasoning.framework import AF

MAX_ARGUMENTS = 10_000_000

_HEADER = re.compile(r"p[ \t]+af[ \t]+([0-9]+)")
_COMMENT_LINE = re.compile(r"^[ \t\r]*#[^\n]*", re.MULTILINE)
_NAME_LINE = re.compile(r"^[ \t\r]*#name(?=[ \t\r\n]|$)([^\n]*)", re.MULTILINE)
_NAME_FIELDS = re.compile(r'[ \t\r]+([0-9]+)[ \t\r]+("[^\n]*)')
_FIELD_SEP = re.compile(r"[ \t\r]+")
_DIGITS = re.compile(r"[0-9]+")
_BLANK = " \t\r"


def _header(text: str, source: str) -> tuple[int, int, int]:
    """``(n, line number of the header, offset just after it)``."""
    pos, lineno = 0, 1
    while pos < len(text):
        end = text.find("\n", pos)
        end = len(text) if end < 0 else end
        line = text[pos:end].strip(_BLANK)
        if line and not line.startswith("#"):
            match = _HEADER.fullmatch(line)
            if match is None:
                raise FormatError(f"bad header {line[:40]!r}: expected 'p af <n>'", source, lineno)
            n = int(match.group(1))
            if n > MAX_ARGUMENTS:
                raise FormatError(
                    f"{n} arguments is more than this reader's limit of {MAX_ARGUMENTS}",
                    source,
                    lineno,
                )
            return n, lineno, end + 1
        pos, lineno = end + 1, lineno + 1
    raise FormatError("missing header 'p af <n>'", source)


def _name_comment(rest: str, source: str, lineno: int) -> tuple[int, str]:
    """``(0-based index, name)`` of a name comment; ``rest`` is what follows ``#name``."""
    match = _NAME_FIELDS.fullmatch(rest.rstrip(_BLANK))
    try:
        name = json.loads(match.group(2)) if match else None  # a str: it starts with '"'
    except json.JSONDecodeError:
        name = None
    if match is None or name is None:
        raise FormatError("malformed name comment: expected '#name <i> \"<name>\"'", source, lineno)
    problem = name_problem(name)
    if problem:
        raise FormatError(problem, source, lineno)
    return int(match.group(1)) - 1, name


def _names(text: str, n: int, source: str) -> list[str]:
    """Argument names: ``"1"`` … ``"n"``, with name comments applied."""
    names = [str(i) for i in range(1, n + 1)]
    if "#name" not in text:
        return names
    named_at: dict[int, int] = {}  # index (0-based) -> line of its name comment
    lineno, last = 1, 0
    for line in _NAME_LINE.finditer(text):
        lineno += text.count("\n", last, line.start())
        last = line.start()
        i, name = _name_comment(line.group(1), source, lineno)
        if not 0 <= i < n:
            raise FormatError(f"name comment for argument {i + 1}, not in 1..{n}", source, lineno)
        if i in named_at:
            raise FormatError(f"argument {i + 1} is named twice", source, lineno)
        names[i] = name
        named_at[i] = lineno
    if len(set(names)) < n:
        first: dict[str, int] = {}
        for j, name in enumerate(names):
            i = first.setdefault(name, j)
            if i != j:
                line = max(named_at.get(i, 0), named_at.get(j, 0))
                raise FormatError(
                    f"name {name!r} given to arguments {i + 1} and {j + 1}", source, line
                )
    return names


def _line_problem(line: str, n: int) -> str:
    """What is wrong with an attack line already known to be wrong."""
    fields = _FIELD_SEP.split(line.strip(_BLANK))
    for field in fields:
        if not _DIGITS.fullmatch(field):
            return f"argument index {field[:40]!r} is not a number"
    if len(fields) != 2:
        return f"expected an attack '<i> <j>', got {len(fields)} fields"
    i, j = (int(f) for f in fields)
    return f"argument index {j if 1 <= i <= n else i} out of range 1..{n}"


def _attacks(body: str, n: int, first_line: int, source: str) -> tuple[np.ndarray, np.ndarray]:
    """0-based ``(src, dst)`` arrays of the attack lines in ``body`` (comments removed)."""
    data = body.encode()
    chars = np.frombuffer(data, np.uint8)
    digit = (chars >= ord("0")) & (chars <= ord("9"))
    newline = chars == ord("\n")
    newlines = np.flatnonzero(newline)
    bad = ~(digit | newline | (chars == ord(" ")) | (chars == ord("\t")) | (chars == ord("\r")))
    bad_lines = []
    end = chars.size
    if bad.any():  # analyse only the clean lines before the first bad character
        bad_line = int(np.searchsorted(newlines, np.argmax(bad)))
        bad_lines.append(bad_line)
        end = int(newlines[bad_line - 1]) + 1 if bad_line else 0
    digit = digit[:end]
    starts = np.flatnonzero(digit & ~np.concatenate(([False], digit[:-1])))
    token_line = np.searchsorted(newlines, starts)
    counts = np.bincount(token_line)
    bad_lines += np.flatnonzero((counts != 0) & (counts != 2))[:1].tolist()
    # (fromstring reads white space alone as [0], hence the guard)
    values = np.fromstring(data[:end], np.int64, sep=" ") if starts.size else starts
    bad_lines += token_line[np.flatnonzero((values < 1) | (values > n))[:1]].tolist()
    if bad_lines:
        k = min(bad_lines)
        start = int(newlines[k - 1]) + 1 if k else 0
        stop = int(newlines[k]) if k < newlines.size else chars.size
        line = data[start:stop].decode()
        raise FormatError(_line_problem(line, n), source, first_line + k)
    pairs = values.reshape(-1, 2) - 1
    return pairs[:, 0], pairs[:, 1]


def _scan(text: str, source: str, names: bool = True) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Argument names and 0-based attack arrays (in file order, duplicates kept).

    ``names=False`` ignores name comments: the arguments are ``"1"`` … ``"n"``."""
    n, header_line, body_start = _header(text, source)
    named = _names(text, n, source) if names else [str(i) for i in range(1, n + 1)]
    body = text[body_start:]
    if "#" in body:
        body = _COMMENT_LINE.sub("", body)  # keeps the newlines, so line numbers hold
    src, dst = _attacks(body, n, header_line + 1, source)
    return named, src, dst


def parse_framework_fast(text: str, source: str = "<string>", *, names: bool = True) -> AF:
    """Read an ICCMA'23 file straight into an :class:`~reasoning.AF`.

    ``names=False``: every ``#`` line is a comment and the arguments are ``"1"`` … ``"n"``
    (the ICCMA'23 rules; the solver interface's reading)."""
    named, src, dst = _scan(text, source, names)
    return AF.from_indices(named, src, dst)


def read_framework_indexed(path: str | Path) -> AF:
    """Read the ICCMA'23 file at ``path`` as the ICCMA'23 rules do: name comments are
    plain comments, the arguments are ``"1"`` … ``"n"`` (``seewhy solve``'s reading).

    Raises :class:`FormatError` for bad content and ``OSError`` if the file cannot be read."""
    return parse_framework_fast(decode(read_bytes(path), str(path)), str(path), names=False)


def parse(text: str, source: str = "<string>", name: str = "default") -> Document:
    """Read an ICCMA'23 file into a :class:`Document` (attacks in file order)."""
    names, src, dst = _scan(text, source)
    _, first = np.unique(src * max(len(names), 1) + dst, return_index=True)
    keep = np.sort(first)
    return Document(
        name=name,
        arguments=[ArgumentRecord(a) for a in names],
        relations=[
            RelationRecord("attack", names[s], names[d])
            for s, d in zip(src[keep].tolist(), dst[keep].tolist(), strict=True)
        ],
    )


def write(doc: Document) -> str:
    """Write ``doc`` as ICCMA'23, with name comments for non-numeric names."""
    check_writable(doc, "i23")
    if doc.supports:
        raise FormatError(
            f"ICCMA'23 cannot express supports (the document has {len(doc.supports)}); "
            "use apx, tgf, json, aif or graphml",
            "<i23 writer>",
        )
    index = {a.name: i for i, a in enumerate(doc.arguments)}
    pairs = np.asarray([(index[s], index[d]) for s, d in doc.attacks], dtype=np.int64)
    pairs = pairs.reshape(-1, 2)
    return _text(list(index), pairs[:, 0], pairs[:, 1])


def write_framework(fw: AF) -> str:
    """Write an AF value (e.g. a KB snapshot) as ICCMA'23 straight from its index
    arrays: the fast export path for million-argument frameworks."""
    return _text(list(fw.names), fw.src, fw.dst)


def _text(names: list[str], src: np.ndarray, dst: np.ndarray) -> str:
    """Header, name comments (1-based), then one ``i j`` line per attack."""
    lines = [f"p af {len(names)}"]
    lines += [
        f"#name {i} {json.dumps(a, ensure_ascii=False)}"
        for i, a in enumerate(names, 1)
        if a != str(i)
    ]
    lines += [f"{s} {d}" for s, d in zip((src + 1).tolist(), (dst + 1).tolist(), strict=True)]
    return "\n".join(lines) + "\n"
