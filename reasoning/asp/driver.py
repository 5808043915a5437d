"""A small generic clingo driver: framework facts in, ``in/1`` extensions out.

The framework is passed to clingo as facts over integer indices (positions in
``fw.names``), as program text built in memory (no temporary files):

- ``arg(I).``      for every argument ``I``;
- ``att(I, J).``   for every attack ``(I, J)``;
- ``support(I, J).`` for every support ``(I, J)`` when ``fw`` is a :class:`BAF`.

The encodings are grounded on top of these facts once (:class:`Program`), solved
under assumptions as often as a task needs, and each answer set is mapped back
to the frozenset of names ``{fw.names[I] | in(I) holds}``.  Any encoding
that defines ``in/1`` over argument indices can be driven this way, Dung or
bipolar.  Example::

    for ext in models(af, ["cf.lp", "adm.lp", "prf.lp"],
                      options=["--heuristic=Domain", "--enum-mode=domRec"]):
        ...
"""

from __future__ import annotations

import logging
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path

import clingo
from clingo import Function, Number

from reasoning.framework import AF, BAF

ENCODINGS = Path(__file__).resolve().parent
"""Directory of this package's ``.lp`` encodings; bare file names resolve here."""


FACT_SIGNATURES = "#defined arg/1. #defined att/2. #defined support/2."
"""A framework without attacks (or supports) has no such facts; declaring the
predicates keeps clingo from reporting them undefined."""


def encoding_path(encoding: str | Path) -> Path:
    """``encoding`` itself if it names an existing file, else the file in :data:`ENCODINGS`."""
    path = Path(encoding)
    return path if path.is_file() else ENCODINGS / path


_log = logging.getLogger(__name__)
_QUIET = {clingo.MessageCode.AtomUndefined, clingo.MessageCode.Other}


def _logger(code: clingo.MessageCode, message: str) -> None:
    """Route clingo's messages to :mod:`logging`: undefined atoms and solver notes
    (e.g. "domRec ignored" on a framework without arguments) at debug level,
    anything else (a suspicious encoding) as a warning."""
    _log.log(logging.DEBUG if code in _QUIET else logging.WARNING, "clingo: %s", message)


def facts(fw: AF) -> str:
    """The framework as fact text over argument indices.  clingo parses facts in C++
    far faster than Python builds one :class:`clingo.Symbol` per fact for the
    backend (a 1000-argument framework: ~1 ms against ~30 ms)."""
    parts = [f"arg(0..{len(fw.names) - 1})." if len(fw.names) else ""]
    relations = [("att", fw.src, fw.dst)]
    if isinstance(fw, BAF):
        relations.append(("support", fw.sup_src, fw.sup_dst))
    for name, src, dst in relations:
        parts.extend(map(f"{name}({{}},{{}}).".format, src.tolist(), dst.tolist()))
    return "\n".join(parts)


SHOW = "#show. #show X : in(X)."
"""Show the argument indices of ``in/1`` as plain numbers (cheapest to map back)."""


class Program:
    """The encodings grounded once on a framework's facts, then solved any number of
    times under assumptions (multi-shot solving: no re-grounding per query).

    ``encodings``: ``.lp`` files, absolute/relative paths or bare names in
    :data:`ENCODINGS`, grounded together in the ``base`` program.
    ``extra``: more program text (constraints such as ``:- not in(3).``).
    ``options``: clingo command-line options (``--enum-mode=brave`` …).
    """

    def __init__(
        self, fw: AF, encodings: Sequence[str], *, extra: str = "", options: Sequence[str] = ()
    ) -> None:
        self.names = fw.names
        self.control = clingo.Control(list(options), logger=_logger)
        for encoding in encodings:
            self.control.load(str(encoding_path(encoding)))
        self.control.add("base", [], f"{facts(fw)}\n{FACT_SIGNATURES}\n{extra}\n{SHOW}")
        self.control.ground([("base", [])])

    def models(
        self, include: Iterable[int] = (), exclude: Iterable[int] = (), limit: int = 0
    ) -> Iterator[frozenset[str]]:
        """Yield the ``in/1`` extension of every answer set (at most ``limit``; 0 = all)
        with ``in(I)`` for ``I`` in ``include`` and not for ``I`` in ``exclude``
        (assumptions).  With ``--enum-mode=brave``/``cautious`` each yielded model is
        the current approximation; the last one is the consequence set.  Closing
        the generator early cancels the search."""
        assumptions = [(Function("in", [Number(i)]), True) for i in include]
        assumptions += [(Function("in", [Number(i)]), False) for i in exclude]
        self.control.configuration.solve.models = str(limit)
        names = self.names
        with self.control.solve(yield_=True, assumptions=assumptions) as handle:
            for model in handle:
                yield frozenset(names[s.number] for s in model.symbols(shown=True))

    def forbid_subsets_of(self, members: Iterable[int]) -> None:
        """Add the constraint ``E ⊄ P`` for ``P = members``: some ``in(I)``, ``I ∉ P``."""
        keep = set(members)
        atoms = self.control.symbolic_atoms
        body = [
            -atoms[Function("in", [Number(i)])].literal
            for i in range(len(self.names))
            if i not in keep and Function("in", [Number(i)]) in atoms
        ]
        with self.control.backend() as backend:
            backend.add_rule([], body)


def models(
    fw: AF,
    encodings: Sequence[str],
    *,
    extra: str = "",
    options: Sequence[str] = (),
    limit: int = 0,
) -> Iterator[frozenset[str]]:
    """``Program(fw, encodings, extra=extra, options=options).models(limit=limit)``:
    one grounding, one enumeration."""
    return Program(fw, encodings, extra=extra, options=options).models(limit=limit)
