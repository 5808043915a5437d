"""Pure argumentation reasoning: Dung and bipolar semantics, explanations.

Public API (DESIGN.md): ``AF``, ``BAF``, ``extensions``, ``accepted``, ``explain``.
This package imports nothing else of the project.

Each public name is imported from its module when first asked for (PEP 562), so
that a module that needs only ``reasoning.framework`` (the KB, its file formats)
does not load the engines, clingo and scipy with it. No public name is also the
name of a submodule (the explanations live in ``reasoning.explanation``): once a
submodule is imported, its name on the package is that module.
"""

from __future__ import annotations

import importlib
from typing import Any

_HOMES = {
    "AF": "reasoning.framework",
    "BAF": "reasoning.framework",
    "FrameworkError": "reasoning.framework",
    "Acceptance": "reasoning.api",
    "acceptance": "reasoning.api",
    "accepted": "reasoning.api",
    "count_extensions": "reasoning.api",
    "extensions": "reasoning.api",
    "grounded": "reasoning.api",
    "some_extension": "reasoning.api",
    "explain": "reasoning.explanation",
    "SEMANTICS": "reasoning.semantics",
    "TASKS": "reasoning.semantics",
    "CrosscheckError": "reasoning.semantics",
    "UnknownArgumentError": "reasoning.semantics",
    "UnknownSemanticsError": "reasoning.semantics",
}
"""Public name → the module that defines it."""

__all__ = sorted(_HOMES)


def __getattr__(name: str) -> Any:
    """A public name, from its module (imported now if it is not yet)."""
    if name not in _HOMES:
        raise AttributeError(f"module 'reasoning' has no attribute {name!r}")
    value = getattr(importlib.import_module(_HOMES[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOMES))
