"""ASPARTIX APX: ASP facts ``arg(a).``, ``att(a,b).`` and (for BAFs) ``support(a,b).``

::

    % a comment
    arg(a). arg("left leg").
    att(a,"left leg").
    support("left leg",a).

A term is a bare word ``[A-Za-z0-9_]+`` or a double-quoted string with the
escapes ``\\\\``, ``\\"`` and ``\\n`` (raw newlines are not allowed inside a
string).  White space and ``%`` line comments may appear between tokens,
statements may share a line.  As in ASP the order of statements does not
matter: an attack may come before the ``arg`` facts it names.  A repeated
``arg(a).`` is harmless, duplicate relations collapse, and self-attacks are
kept.  An empty file (or only comments) is a valid framework with no
arguments.  The writer leaves a name bare when it is an ASP constant
(``[a-z][A-Za-z0-9_]*``) or a plain integer, and quotes it otherwise.
Labels, weights and provenance are not written.
"""

from __future__ import annotations

import re

from kb.formats._common import DocumentBuilder, FormatError, check_writable, line_of
from kb.formats.document import ArgumentRecord, Document, RelationRecord

_TERM = r'([A-Za-z0-9_]+|"(?:[^"\\\n]|\\.)*")'
_FAST = re.compile(
    rf"[ \t\r\n]*(arg|att|support)[ \t]*\([ \t]*{_TERM}[ \t]*(?:,[ \t]*{_TERM}[ \t]*)?\)[ \t]*\."
)
_TOKEN = re.compile(
    r'(?P<skip>(?:[ \t\r\n]+|%[^\n]*)+)|(?P<word>[A-Za-z0-9_]+)|(?P<string>"(?:[^"\\\n]|\\.)*")'
    r"|(?P<punct>[(),.])"
)
_ESCAPE = re.compile(r"\\(.)")
_UNESCAPE = {"\\": "\\", '"': '"', "n": "\n"}
_BARE = re.compile(r"[a-z][A-Za-z0-9_]*|0|[1-9][0-9]*")
_ARITY = {"arg": 1, "att": 2, "support": 2}


class _Tokens:
    """Tokens of ``text`` from an offset on (white space and comments skipped)."""

    def __init__(self, text: str, pos: int, source: str) -> None:
        self.text, self.pos, self.source = text, pos, source

    def fail(self, message: str, pos: int | None = None) -> FormatError:
        at = self.pos if pos is None else pos
        return FormatError(message, self.source, line_of(self.text, at))

    def next(self) -> tuple[str, str, int]:
        """``(kind, text, start)``; kind ``""`` at the end of the input."""
        match = _TOKEN.match(self.text, self.pos)
        if match and match.lastgroup == "skip":
            self.pos = match.end()
            match = _TOKEN.match(self.text, self.pos)
        start = self.pos
        if match is None:
            if start >= len(self.text):
                return "", "", start
            char = self.text[start]
            raise self.fail("unterminated string" if char == '"' else f"unexpected {char!r}")
        self.pos = match.end()
        return match.lastgroup or "", match.group(), start

    def expect(self, what: str | None, after: str) -> str:
        """The next token, one of the characters of ``what`` (None: a term); its text."""
        kind, token, start = self.next()
        if kind == "":
            raise self.fail(f"unexpected end of file after {after!r} (truncated?)", start)
        if what is None and kind not in ("word", "string"):
            raise self.fail(f"expected an argument name after {after!r}, got {token!r}", start)
        if what is not None and (kind != "punct" or token not in what):
            expected = " or ".join(repr(c) for c in what)
            raise self.fail(f"expected {expected} after {after!r}, got {token!r}", start)
        return token


def _unquote(term: str, tokens: _Tokens, pos: int) -> str:
    if not term.startswith('"'):
        return term

    def unescape(match: re.Match[str]) -> str:
        if match.group(1) not in _UNESCAPE:
            raise tokens.fail(f"unknown escape {match.group()!r} in string", pos)
        return _UNESCAPE[match.group(1)]

    return _ESCAPE.sub(unescape, term[1:-1])


def _statement(tokens: _Tokens) -> tuple[str, list[str], int] | None:
    """The next statement ``(predicate, raw terms, start)``, or None at the end."""
    kind, predicate, start = tokens.next()
    if kind == "":
        return None
    if kind != "word":
        raise tokens.fail(f"expected a statement such as 'arg(a).', got {predicate!r}", start)
    tokens.expect("(", predicate)
    terms = [tokens.expect(None, "(")]
    while tokens.expect(",)", terms[-1]) == ",":
        terms.append(tokens.expect(None, ","))
    tokens.expect(".", ")")
    if _ARITY.get(predicate) != len(terms):
        raise tokens.fail(
            f"unknown statement {predicate}/{len(terms)}: expected arg/1, att/2 or support/2",
            start,
        )
    return predicate, terms, start


def parse(text: str, source: str = "<string>", name: str = "default") -> Document:
    """Read an APX file."""
    b = DocumentBuilder(
        source, name, locate=lambda pos: line_of(text, pos), repeated_arguments=True
    )
    tokens = _Tokens(text, 0, source)
    pos = 0
    while True:
        match = _FAST.match(text, pos)
        terms = [t for t in match.groups()[1:] if t is not None] if match else []
        if match and _ARITY[match.group(1)] == len(terms):
            predicate, start, pos = match.group(1), match.start(1), match.end()
        else:  # anything unusual (comments, odd spacing, errors) goes the careful way
            tokens.pos = pos
            statement = _statement(tokens)
            if statement is None:
                break
            predicate, terms, start = statement
            pos = tokens.pos
        names = [_unquote(t, tokens, start) for t in terms]
        if predicate == "arg":
            b.argument(ArgumentRecord(names[0]), start)
        else:
            kind = "attack" if predicate == "att" else "support"
            b.relation(RelationRecord(kind, names[0], names[1]), start)
    return b.build()


def _term(name: str) -> str:
    if _BARE.fullmatch(name):
        return name
    escaped = name.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'


def write(doc: Document) -> str:
    """Write ``doc`` as APX: ``arg`` facts, then ``att``, then ``support``."""
    check_writable(doc, "apx")
    lines = [f"arg({_term(a.name)})." for a in doc.arguments]
    lines += [f"att({_term(s)},{_term(d)})." for s, d in doc.attacks]
    lines += [f"support({_term(s)},{_term(d)})." for s, d in doc.supports]
    return "\n".join(lines) + "\n" if lines else ""
