"""Errors raised by the knowledge base.  Every one leaves the KB unchanged."""

from __future__ import annotations


class KBError(Exception):
    """Base class: a KB operation was refused; nothing was written."""


class UnavailableError(KBError):
    """The KB's URL names no database that can be opened (unknown driver, bad path, server down)."""


class NotFoundError(KBError):
    """A framework, argument, relation or transaction does not exist (or is retracted)."""


class IntegrityError(KBError):
    """A change would break the KB's integrity (dangling or cross-framework relation …)."""


class DuplicateError(IntegrityError):
    """The argument or relation already exists (live) in the framework."""


class StaleRevisionError(KBError):
    """A write was based on an older revision of the framework than the current one."""

    def __init__(self, framework: str, expected: int, actual: int) -> None:
        if expected > actual:  # not stale: a revision the framework has not reached
            message = (
                f"revision {expected} is ahead of framework {framework!r} (at revision {actual})"
            )
        else:
            message = (
                f"framework {framework!r} changed since revision {expected} "
                f"(now at revision {actual}); reload and try again"
            )
        super().__init__(message)
        self.framework, self.expected, self.actual = framework, expected, actual
