"""Pure argumentation reasoning: Dung and bipolar semantics, explanations.

Public API (DESIGN.md): ``AF``, ``BAF``, ``extensions``, ``accepted``, ``explain``.
This package imports nothing else of the project.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from reasoning.api import (
        Acceptance,
        acceptance,
        accepted,
        count_extensions,
        extensions,
        grounded,
        some_extension,
    )
    from reasoning.explain import explain
    from reasoning.framework import AF, BAF, FrameworkError
    from reasoning.semantics import (
        SEMANTICS,
        TASKS,
        CrosscheckError,
        UnknownArgumentError,
        UnknownSemanticsError,
    )

_HOMES = {
    "reasoning.api": ("Acceptance", "acceptance", "accepted", "count_extensions",
                      "extensions", "grounded", "some_extension"),
    "reasoning.explain": ("explain",),
    "reasoning.framework": ("AF", "BAF", "FrameworkError"),
    "reasoning.semantics": ("SEMANTICS", "TASKS", "CrosscheckError", "UnknownArgumentError",
                            "UnknownSemanticsError"),
}  # fmt: skip
_HOME = {name: module for module, names in _HOMES.items() for name in names}


def __getattr__(name: str) -> Any:
    """A public name, imported from its module when first asked for (PEP 562), so
    that what needs only the framework type (the KB) does not load the solvers."""
    if name not in _HOME:
        raise AttributeError(f"module 'reasoning' has no attribute {name!r}")
    value = getattr(importlib.import_module(_HOME[name]), name)
    globals()[name] = value
    return value


__all__ = [
    "AF",
    "BAF",
    "SEMANTICS",
    "TASKS",
    "Acceptance",
    "CrosscheckError",
    "FrameworkError",
    "UnknownArgumentError",
    "UnknownSemanticsError",
    "accepted",
    "acceptance",
    "count_extensions",
    "explain",
    "extensions",
    "grounded",
    "some_extension",
]
