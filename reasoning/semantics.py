"""Semantics and task codes, and the errors every engine raises.

Codes follow ICCMA (and Baroni, Caminada & Giacomin, "An introduction to
argumentation semantics", KER 2011):

- ``CF``  conflict-free sets;
- ``AD``  admissible sets (Dung 1995, Def. 6);
- ``CO``  complete extensions (Dung 1995, Def. 23);
- ``GR``  the grounded extension, least fixed point of ``F_AF`` (Dung 1995, Def. 20);
- ``PR``  preferred extensions, ⊆-maximal admissible sets (Dung 1995, Def. 7);
- ``ST``  stable extensions, conflict-free sets attacking every other argument
  (Dung 1995, Def. 12);
- ``SST`` semi-stable extensions, complete extensions with ⊆-maximal range
  ``S ∪ S⁺`` (Caminada 2006);
- ``STG`` stage extensions, conflict-free sets with ⊆-maximal range (Verheij 1996);
- ``ID``  the ideal extension, the ⊆-greatest admissible set contained in every
  preferred extension (Dung, Mancarella & Toni 2007).
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

SEMANTICS: Mapping[str, str] = MappingProxyType(
    {
        "CF": "conflict-free",
        "AD": "admissible",
        "CO": "complete",
        "GR": "grounded",
        "PR": "preferred",
        "ST": "stable",
        "SST": "semi-stable",
        "STG": "stage",
        "ID": "ideal",
    }
)
"""Dung semantics codes → names, in the order above."""

TASKS: Mapping[str, str] = MappingProxyType(
    {
        "EE": "enumerate all extensions",
        "SE": "some extension",
        "DC": "credulous acceptance",
        "DS": "skeptical acceptance",
        "CE": "count extensions",
    }
)
"""Reasoning task codes (ICCMA'23, plus ``EE`` and ``CE``)."""


class UnknownSemanticsError(ValueError):
    """A semantics (or task) code that no engine implements."""


class UnknownArgumentError(ValueError):
    """An argument name that is not in the framework."""


class CrosscheckError(AssertionError):
    """The native and ASP engines disagree (``engine="both"``)."""


def check_semantics(code: str) -> str:
    """Return ``code`` if it is a Dung semantics code, else raise :class:`UnknownSemanticsError`."""
    if code not in SEMANTICS:
        known = " ".join(SEMANTICS)
        raise UnknownSemanticsError(f"unknown semantics {code!r}; known: {known}")
    return code
