"""Pure argumentation reasoning: Dung and bipolar semantics, explanations.

Public API (DESIGN.md): ``AF``, ``BAF``, ``extensions``, ``accepted``, ``explain``.
This package imports nothing else of the project.
"""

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
