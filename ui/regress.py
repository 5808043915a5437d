"""Regression suites: what a knowledge base must keep concluding as it grows.

A suite is a TOML file (read with :mod:`tomllib`)::

    engine = "both"                    # optional: native (default), asp or both

    [[framework]]
    name = "fig2.1"                    # inline: arguments, attacks, optional supports
    arguments = ["A", "B", "C", "D", "E"]
    attacks = [["A", "B"], ["B", "A"], ["C", "D"], ["C", "E"]]
    expect = [
        "grounded == [C]",
        "C accepted skeptically under PR",
        "A accepted credulously under PR",
        "D rejected under PR",
        "extensions under PR == [[A, C], [B, C]]",
        "count under PR == 2",
    ]

    [[framework]]
    name = "fig2.1 from a file"
    file = "fig2_1.apx"                # relative to the suite; optional format = "apx"
    expect = ["grounded contains [C]"]

    [[framework]]
    name = "scene"
    kb = "sqlite:///seewhy.db"         # a KB framework: URL, its name (default:
    framework = "scene-1"              # the entry's name) and optionally a
    revision = 7                       # revision (default: the latest)
    expect = ["cup accepted skeptically under GR"]

Facts (argument names are bare words, or quoted with ``'…'`` when they hold
spaces, commas or brackets; a set is ``[a, b]``, a list of sets ``[[a], [b, c]]``)::

    ARG accepted skeptically under SEM     ARG is in every SEM-extension
    ARG accepted credulously under SEM     ARG is in some SEM-extension
    ARG not accepted skeptically under SEM (… credulously …): the negations
    ARG rejected under SEM                 ARG is in no SEM-extension
    extensions under SEM == [[…], …]       exactly these extensions (any order)
    count under SEM == N                   exactly N extensions
    grounded contains [a, b]               a, b are in the grounded extension
    grounded == [a, b]                     the grounded extension is {a, b}

A malformed suite raises :class:`SuiteError` with ``file:line`` where the line is
known: a bad key's own line (``attacks = …``) when it can be found among the
lines of its ``[[framework]]`` table, else the line of the table's name.  An
``extensions`` fact that lists one extension twice is malformed.  Semantics are
case-insensitive (``under pr``).  A fact that does not hold is a failed
:class:`Outcome`.  This module
composes :mod:`kb` (files, snapshots) and :mod:`reasoning`; it decides nothing itself.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from kb.errors import KBError
from kb.formats import FormatError, decode, read_bytes, read_framework
from reasoning import (
    AF,
    BAF,
    FrameworkError,
    acceptance,
    count_extensions,
    extensions,
    some_extension,
)
from ui.iccma import ALL_SEMANTICS, ENGINES

Extension = frozenset[str]


class SuiteError(ValueError):
    """The suite itself is wrong (syntax, schema, an unknown semantics, an unreadable source)."""


class BadKey(ValueError):
    """A framework table's ``key`` has a value of the wrong shape (located at its line)."""

    def __init__(self, key: str, message: str) -> None:
        super().__init__(message)
        self.key = key


@dataclass(frozen=True)
class Outcome:
    """One checked fact: did it hold, and what was observed."""

    framework: str
    fact: str
    passed: bool
    observed: str


@dataclass(frozen=True)
class Report:
    """The outcomes of one suite run."""

    suite: str
    engine: str
    outcomes: tuple[Outcome, ...]

    @property
    def failed(self) -> int:
        return sum(not o.passed for o in self.outcomes)

    def to_dict(self) -> dict[str, Any]:
        return {
            "suite": self.suite,
            "engine": self.engine,
            "passed": len(self.outcomes) - self.failed,
            "failed": self.failed,
            "outcomes": [asdict(o) for o in self.outcomes],
        }


@dataclass(frozen=True)
class Fact:
    """A parsed expectation; ``check`` returns (holds, observation)."""

    text: str
    check: Callable[[AF], tuple[bool, str]]


# -- fact grammar ------------------------------------------------------------------------

_NAME = r"'[^']*'|[^\s\[\],']+"
_SEM = r"[A-Za-z]+"
_TOKEN = re.compile(rf"\s*({_NAME}|\[|\]|,)")


def _unquote(token: str) -> str:
    return token[1:-1] if token.startswith("'") else token


def parse_sets(text: str) -> list[Extension] | Extension:
    """Parse ``[a, b]`` to a set or ``[[a], [b, c]]`` to a list of sets."""
    tokens: list[str] = []
    pos = 0
    text = text.strip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            raise ValueError(f"cannot read {text[pos:]!r}")
        tokens.append(m.group(1))
        pos = m.end()
    value, rest = _parse_list(tokens)
    if rest:
        raise ValueError(f"unexpected {' '.join(rest)!r} after the closing bracket")
    return value


def _parse_list(tokens: list[str]) -> tuple[Any, list[str]]:
    if not tokens or tokens[0] != "[":
        raise ValueError("expected '['")
    items: list[Any] = []
    rest = tokens[1:]
    while rest and rest[0] != "]":
        if rest[0] == "[":
            item, rest = _parse_list(rest)
        elif rest[0] == ",":
            raise ValueError("unexpected ','")
        else:
            item, rest = _unquote(rest[0]), rest[1:]
        items.append(item)
        if rest and rest[0] == ",":
            rest = rest[1:]
    if not rest:
        raise ValueError("missing ']'")
    nested = [isinstance(i, frozenset) for i in items]
    if any(nested) and not all(nested):
        raise ValueError("mixes names and sets")
    if items and all(nested):
        return items, rest[1:]
    return frozenset(items), rest[1:]


def show(fw: AF, extension: frozenset[str]) -> str:
    """``{a, b}``, members in the framework's order."""
    return "{" + ", ".join(a for a in fw.names if a in extension) + "}"


def _accepted(
    argument: str, sem: str, mode: str, want: bool, engine: str
) -> Callable[[AF], tuple[bool, str]]:
    """A check that ``argument`` is (``want``) or is not accepted in ``mode``."""

    def check(fw: AF) -> tuple[bool, str]:
        if argument not in fw:
            return False, f"no argument {argument!r} in the framework"
        result = acceptance(fw, argument, sem, mode=mode, engine=engine)
        seen = f"{'' if result.accepted else 'not '}accepted {mode}ly"
        if result.witness is not None:
            seen += f"; witness {show(fw, result.witness)}"
        return result.accepted == want, seen

    return check


def parse_fact(text: str, engine: str) -> Fact:
    """Parse one fact string (grammar in the module docstring)."""
    t = " ".join(text.split())
    if m := re.fullmatch(rf"({_NAME}) (not )?accepted (skeptically|credulously) under ({_SEM})", t):
        arg, want, sem = _unquote(m[1]), m[2] is None, _semantics(m[4])
        mode = "skeptical" if m[3] == "skeptically" else "credulous"
        return Fact(text, _accepted(arg, sem, mode, want, engine))
    if m := re.fullmatch(rf"({_NAME}) rejected under ({_SEM})", t):
        return Fact(text, _accepted(_unquote(m[1]), _semantics(m[2]), "credulous", False, engine))
    if m := re.fullmatch(rf"extensions under ({_SEM}) == (.+)", t):
        sem, expected = _semantics(m[1]), parse_sets(m[2])
        if isinstance(expected, frozenset):
            expected = [expected] if expected else []
        want = set(expected)
        if len(want) < len(expected):
            twice = next(e for i, e in enumerate(expected) if e in expected[:i])
            raise ValueError(f"extension [{', '.join(sorted(twice))}] is listed twice")

        def check_extensions(fw: AF) -> tuple[bool, str]:
            got = extensions(fw, sem, engine=engine)
            return set(got) == want, "[" + ", ".join(show(fw, e) for e in got) + "]"

        return Fact(text, check_extensions)
    if m := re.fullmatch(rf"count under ({_SEM}) == (\d+)", t):
        sem, n = _semantics(m[1]), int(m[2])

        def check_count(fw: AF) -> tuple[bool, str]:
            got = count_extensions(fw, sem, engine=engine)
            return got == n, str(got)

        return Fact(text, check_count)
    if m := re.fullmatch(r"grounded (contains|==) (.+)", t):
        exact, expected = m[1] == "==", parse_sets(m[2])
        if not isinstance(expected, frozenset):
            raise ValueError("grounded takes one set, e.g. [a, b]")

        def check_grounded(fw: AF) -> tuple[bool, str]:
            got = some_extension(fw, "GR", engine=engine) or frozenset()
            holds = got == expected if exact else expected <= got
            return holds, show(fw, got)

        return Fact(text, check_grounded)
    raise ValueError("not a fact this suite language knows (see `seewhy regress --help`)")


def _semantics(code: str) -> str:
    """The semantics ``code`` names, in any case (``pr`` is ``PR``)."""
    if code.upper() not in ALL_SEMANTICS:
        raise ValueError(f"unknown semantics {code!r}; known: {' '.join(ALL_SEMANTICS)}")
    return code.upper()


# -- loading -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Entry:
    """One framework of a suite with its facts; ``load`` builds the framework."""

    name: str
    load: Callable[[], AF]
    facts: tuple[Fact, ...]
    where: str
    """``file:line`` of the framework's name, where a framework that cannot be built
    (an attack naming an unknown argument) is reported."""


def _where(path: Path, text: str, needle: str | None) -> str:
    """``path:line`` of the first line of ``text`` that mentions ``needle``, else ``path``."""
    if needle:
        for number, line in enumerate(text.splitlines(), 1):
            if needle in line:
                return f"{path}:{number}"
    return str(path)


def _located(path: Path, text: str, needle: str | None, message: str) -> SuiteError:
    """A :class:`SuiteError` at the first line of ``text`` that mentions ``needle``."""
    return SuiteError(f"{_where(path, text, needle)}: {message}")


_TABLE_HEADER = re.compile(r"\s*\[\[\s*framework\s*\]\]\s*(#.*)?")
_ANY_HEADER = re.compile(r"\s*\[\[?[\w.\s-]+\]\]?\s*(#.*)?")  # not an array's "[" line


def _key_line(text: str, index: int, key: str) -> int | None:
    """The line of ``key = …`` in the ``index``-th (1-based) ``[[framework]]`` table of
    ``text``, or ``None`` when it cannot be told for sure (the tables are not all
    ``[[framework]]`` headers, or the key is not written plainly on a line of its own)."""
    lines = text.splitlines()
    headers = [i for i, line in enumerate(lines) if _TABLE_HEADER.fullmatch(line)]
    if index > len(headers):
        return None
    start = headers[index - 1] + 1
    end = next((i for i in range(start, len(lines)) if _ANY_HEADER.fullmatch(lines[i])), len(lines))
    assignment = re.compile(rf"\s*{re.escape(key)}\s*=")
    found = [i + 1 for i in range(start, end) if assignment.match(lines[i])]
    return found[0] if len(found) == 1 else None


def _pairs(value: Any, what: str) -> list[tuple[str, str]]:
    if not isinstance(value, list) or not all(
        isinstance(p, list) and len(p) == 2 and all(isinstance(x, str) for x in p) for p in value
    ):
        raise BadKey(what, f"{what} must be a list of [from, to] pairs of names")
    return [(a, b) for a, b in value]


def _inline(table: dict[str, Any]) -> Callable[[], AF]:
    arguments = table["arguments"]
    if not isinstance(arguments, list) or not all(isinstance(a, str) for a in arguments):
        raise BadKey("arguments", "arguments must be a list of names")
    attacks = _pairs(table.get("attacks", []), "attacks")
    if "supports" in table:
        supports = _pairs(table["supports"], "supports")
        return lambda: BAF(arguments, attacks, supports)
    return lambda: AF(arguments, attacks)


def _from_file(table: dict[str, Any], suite_dir: Path) -> Callable[[], AF]:
    file, fmt = table["file"], table.get("format")
    if not isinstance(file, str):
        raise BadKey("file", "file (and format) must be strings")
    if not (fmt is None or isinstance(fmt, str)):
        raise BadKey("format", "file (and format) must be strings")
    return lambda: read_framework(suite_dir / file, fmt)


def _from_kb(table: dict[str, Any], name: str) -> Callable[[], AF]:
    url, framework, revision = table["kb"], table.get("framework", name), table.get("revision")
    for key, value in (("kb", url), ("framework", framework)):
        if not isinstance(value, str):
            raise BadKey(key, "kb and framework must be strings")
    if revision is not None and (not isinstance(revision, int) or isinstance(revision, bool)):
        raise BadKey("revision", "revision must be an integer")
    return lambda: kb_snapshot(url, framework, revision)


def kb_snapshot(url: str | None, framework: str, revision: int | None = None) -> AF:
    """The framework ``framework`` of the KB at ``url``, as of ``revision`` (default latest)."""
    from kb.store import KnowledgeBase

    with KnowledgeBase(url, existing=True) as kb:
        return kb.snapshot(framework, at_revision=revision)


_SOURCES = ("arguments", "file", "kb")
_KEYS = {"name", "expect", "attacks", "supports", "format", "framework", "revision", *_SOURCES}


def load_suite(path: Path, engine: str | None = None) -> tuple[str, list[Entry]]:
    """Parse the suite at ``path``; returns the engine to use and the entries.

    ``engine`` overrides the suite's own ``engine`` key.  Raises :class:`SuiteError`.
    """
    try:
        text = decode(read_bytes(path), str(path))
    except (OSError, FormatError) as exc:  # "s.toml: no such file", "s.toml:1: not UTF-8 …"
        raise SuiteError(str(exc)) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        # Python < 3.14 puts the position only into the message: "… (at line 3, column 7)"
        found = re.fullmatch(r"(.*) \(at line (\d+), column \d+\)", str(exc), re.S)
        where, message = (f"{path}:{found[2]}", found[1]) if found else (str(path), str(exc))
        raise SuiteError(f"{where}: {message}") from None
    unknown = set(data) - {"engine", "framework"}
    if unknown:
        key = sorted(unknown)[0]
        raise _located(path, text, key, f"unknown top-level key {key!r}")
    engine = engine or data.get("engine", "native")
    if engine not in ENGINES:
        raise _located(path, text, "engine", f"engine must be one of {', '.join(ENGINES)}")
    tables = data.get("framework", [])
    if not isinstance(tables, list) or not tables:
        raise SuiteError(f"{path}: a suite needs at least one [[framework]] table")
    entries = [_entry(path, text, i, table, engine) for i, table in enumerate(tables, 1)]
    names = [e.name for e in entries]
    for name in names:
        if names.count(name) > 1:
            raise _located(path, text, f'"{name}"', f"two frameworks are named {name!r}")
    return engine, entries


def _entry(path: Path, text: str, index: int, table: dict[str, Any], engine: str) -> Entry:
    name = table.get("name")
    if not isinstance(name, str):
        raise SuiteError(f'{path}: framework #{index} needs a name = "…"')
    anchor = f'"{name}"'

    def at_key(key: str, message: str) -> SuiteError:
        """``message`` at ``key``'s line in this table, else at the name's line."""
        line = _key_line(text, index, key)
        if line is None:
            return _located(path, text, anchor, f"{name}: {message}")
        return SuiteError(f"{path}:{line}: {name}: {message}")

    unknown = set(table) - _KEYS
    if unknown:
        key = sorted(unknown)[0]
        raise at_key(key, f"unknown key {key!r}")
    sources = [s for s in _SOURCES if s in table]
    if len(sources) != 1:
        raise _located(path, text, anchor, f"{name}: give exactly one of {', '.join(_SOURCES)}")
    facts_raw = table.get("expect", [])
    if not isinstance(facts_raw, list) or not all(isinstance(f, str) for f in facts_raw):
        raise at_key("expect", "expect must be a list of strings")
    try:
        if sources[0] == "arguments":
            load = _inline(table)
        elif sources[0] == "file":
            load = _from_file(table, path.parent)
        else:
            load = _from_kb(table, name)
    except BadKey as exc:
        raise at_key(exc.key, str(exc)) from None
    facts = []
    for raw in facts_raw:
        try:
            facts.append(parse_fact(raw, engine))
        except ValueError as exc:
            raise _located(path, text, raw, f"{name}: {raw!r}: {exc}") from None
    return Entry(name, load, tuple(facts), _where(path, text, anchor))


def run_suite(path: Path, engine: str | None = None) -> Report:
    """Load the suite, build each framework and check each fact."""
    engine, entries = load_suite(path, engine)
    outcomes = []
    for entry in entries:
        try:
            fw = entry.load()
        except (FormatError, FrameworkError, KBError, OSError) as exc:
            raise SuiteError(f"{entry.where}: framework {entry.name!r}: {exc}") from None
        for fact in entry.facts:
            holds, observed = fact.check(fw)
            outcomes.append(Outcome(entry.name, fact.text, holds, observed))
    return Report(str(path), engine, tuple(outcomes))
