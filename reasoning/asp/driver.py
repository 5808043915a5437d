"""A small generic clingo driver: framework facts in, ``in/1`` extensions out.

The framework is passed to clingo as facts over integer indices (positions in
``fw.names``), added through the Python backend — no program text and no
temporary files:

- ``arg(I).``      for every argument ``I``;
- ``att(I, J).``   for every attack ``(I, J)``;
- ``support(I, J).`` for every support ``(I, J)`` when ``fw`` is a :class:`BAF`.

The encodings are grounded on top of these facts and each answer set is mapped
back to the frozenset of names ``{fw.names[I] | in(I) holds}``.  Any encoding
that defines ``in/1`` over argument indices can be driven this way, Dung or
bipolar.  Example::

    for ext in models(af, ["cf.lp", "adm.lp", "prf.lp"],
                      options=["--heuristic=Domain", "--enum-mode=domRec"]):
        ...
"""

from __future__ import annotations

import logging
from collections.abc import Iterator, Sequence
from pathlib import Path

import clingo
from clingo import Function, Number

from reasoning.framework import AF, BAF

ENCODINGS = Path(__file__).resolve().parent
"""Directory of this package's ``.lp`` encodings; bare file names resolve here."""


FACT_SIGNATURES = "#defined arg/1. #defined att/2. #defined support/2."
"""The fact predicates are added through the backend, which the grounder does not
see as rule heads; declaring them keeps clingo from reporting them undefined."""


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


def _add_facts(ctl: clingo.Control, fw: AF) -> None:
    relations = [("att", fw.src, fw.dst)]
    if isinstance(fw, BAF):
        relations.append(("support", fw.sup_src, fw.sup_dst))
    with ctl.backend() as backend:
        for i in range(len(fw.names)):
            backend.add_rule([backend.add_atom(Function("arg", [Number(i)]))])
        for name, src, dst in relations:
            for i, j in zip(src.tolist(), dst.tolist(), strict=True):
                backend.add_rule([backend.add_atom(Function(name, [Number(i), Number(j)]))])


def models(
    fw: AF,
    encodings: list[str],
    *,
    extra: str = "",
    options: Sequence[str] = (),
    limit: int = 0,
) -> Iterator[frozenset[str]]:
    """Yield the ``in/1`` extension of every answer set of ``encodings`` on ``fw``.

    ``encodings``: ``.lp`` files, absolute/relative paths or bare names in
    :data:`ENCODINGS`, grounded together in the ``base`` program.
    ``extra``: more program text (constraints such as ``:- not in(3).``).
    ``options``: clingo command-line options (``--enum-mode=brave`` …).
    ``limit``: stop after this many models (0 = all).

    With ``--enum-mode=brave``/``cautious`` each yielded model is the current
    approximation; the last one is the consequence set.  Closing the generator
    early cancels the search.
    """
    ctl = clingo.Control([f"--models={limit}", *options], logger=_logger)
    _add_facts(ctl, fw)
    for encoding in encodings:
        ctl.load(str(encoding_path(encoding)))
    ctl.add("base", [], f"{FACT_SIGNATURES}\n{extra}\n#show in/1.")
    ctl.ground([("base", [])])
    names = fw.names
    with ctl.solve(yield_=True) as handle:
        for model in handle:
            yield frozenset(
                names[s.arguments[0].number] for s in model.symbols(shown=True) if s.match("in", 1)
            )
