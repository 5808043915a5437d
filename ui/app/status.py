"""Argument statuses under a semantics, and how a change would move them.

Composition of :func:`reasoning.extensions` / :func:`reasoning.grounded` only:

* under ``GR`` an argument is ``in`` (in the grounded extension), ``out``
  (attacked by it) or ``undecided`` (neither) — the grounded labelling
  (Caminada 2006);
* under a semantics with several extensions it is ``skeptical`` (in every
  extension), ``credulous`` (in some but not all) or ``rejected`` (in none);
  when there is no extension at all (possible under ST) every argument is
  ``no extension``.
"""

from __future__ import annotations

from dataclasses import dataclass

from reasoning import AF, BAF, extensions, grounded
from reasoning.bipolar import BIPOLAR_SEMANTICS

GROUNDED_STATUSES = ("in", "out", "undecided")
MULTI_STATUSES = ("skeptical", "credulous", "rejected", "no extension")
STATUS_COLOURS = {
    "in": "#2e7d32",
    "out": "#c62828",
    "undecided": "#f9a825",
    "skeptical": "#2e7d32",
    "credulous": "#1565c0",
    "rejected": "#c62828",
    "no extension": "#757575",
}
GRAPH_SEMANTICS = ("GR", "PR", "ST", "CO", "SST", "STG", "ID")
"""Dung semantics the Graph page colours by (CF and AD have too many sets to be useful)."""


def semantics_for(fw: AF) -> tuple[str, ...]:
    """The semantics offered for ``fw``: the Dung ones, plus the bipolar ones for a BAF."""
    if isinstance(fw, BAF):
        return GRAPH_SEMANTICS + tuple(sorted(BIPOLAR_SEMANTICS))
    return GRAPH_SEMANTICS


def statuses(fw: AF, semantics: str) -> dict[str, str]:
    """The status of every argument of ``fw`` under ``semantics`` (see the module docstring)."""
    if semantics == "GR":
        inside = grounded(fw)
        beaten = {b for a, b in fw.attacks if a in inside}
        return {a: "in" if a in inside else "out" if a in beaten else "undecided" for a in fw.names}
    exts = extensions(fw, semantics)
    if not exts:
        return dict.fromkeys(fw.names, "no extension")
    every = frozenset.intersection(*exts)
    some = frozenset.union(*exts)
    return {
        a: "skeptical" if a in every else "credulous" if a in some else "rejected" for a in fw.names
    }


@dataclass(frozen=True)
class StatusChange:
    """One argument whose status differs between two frameworks (``None``: absent there)."""

    argument: str
    before: str | None
    after: str | None


def status_diff(before: AF, after: AF, semantics: str) -> list[StatusChange]:
    """Arguments whose status under ``semantics`` differs from ``before`` to ``after``,
    in the order of ``before`` followed by the arguments new in ``after``."""
    old, new = statuses(before, semantics), statuses(after, semantics)
    names = list(old) + [a for a in new if a not in old]
    return [StatusChange(a, old.get(a), new.get(a)) for a in names if old.get(a) != new.get(a)]
