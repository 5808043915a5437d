"""Solver limits: run a reasoning call under a wall-clock timeout and a memory guard.

Hard problems (enumerating preferred extensions, stable semantics on big
frameworks) may run for ever or exhaust memory.  :func:`run_limited` runs the
call in a forked child process and returns its result, or a
:class:`LimitExceeded` value when the child ran past ``timeout`` seconds (it
is killed) or past ``memory_mb`` megabytes of *additional* address space
(``RLIMIT_AS`` is set to what the process already maps plus ``memory_mb``,
so the guard means "memory this solve may take", independent of what the
libraries loaded before it occupy).  The caller is never killed itself.

Usage::

    from reasoning.limits import LimitExceeded, run_limited
    result = run_limited(extensions, af, "PR", timeout=10, memory_mb=2000)
    if isinstance(result, LimitExceeded):
        print("UNKNOWN", result)

Both limits must be positive, finite numbers no larger than :data:`MAX_TIMEOUT_S`
(about 23 days, what the wait for the child can express) and :data:`MAX_MEMORY_MB`
(10^12 MB): :func:`check_limits` raises ``ValueError`` otherwise (``inf`` is refused,
not read as "no limit": leave the limit out for that).

POSIX only (``fork``).  Exceptions raised by the call are re-raised in the caller.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import resource
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal, TypeVar

T = TypeVar("T")
MB = 1 << 20
MAX_TIMEOUT_S = 2_000_000.0
"""The longest timeout (s): the wait for the child takes milliseconds as a C ``int``."""
MAX_MEMORY_MB = 1e12
"""The largest memory guard (MB): ``RLIMIT_AS`` is a 64-bit byte count."""


@dataclass(frozen=True)
class LimitExceeded:
    """A limited call that did not finish: ``kind`` is ``timeout`` or ``memory``."""

    kind: Literal["timeout", "memory"]
    limit: float

    def __str__(self) -> str:
        if self.kind == "timeout":
            return f"timeout after {self.limit:g} s"
        return f"memory limit of {self.limit:g} MB exceeded"


def _address_space() -> int:
    """Bytes of virtual address space this process maps now (``VmSize``)."""
    with open("/proc/self/status", encoding="ascii") as status:
        for line in status:
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    raise OSError("no VmSize in /proc/self/status")


def check_limits(timeout: float | None, memory_mb: float | None) -> None:
    """Raise ``ValueError`` naming the option unless each given limit is positive, finite
    and at most :data:`MAX_TIMEOUT_S` / :data:`MAX_MEMORY_MB`."""
    for option, bound, most in (
        ("--timeout", timeout, MAX_TIMEOUT_S),
        ("--memory-mb", memory_mb, MAX_MEMORY_MB),
    ):
        if bound is None:
            continue
        if not (bound > 0 and math.isfinite(bound)):
            raise ValueError(f"{option} must be a positive number, not {bound:g}")
        if bound > most:
            raise ValueError(f"{option} must be at most {most:g}, not {bound:g}")


def _limit_memory(memory_mb: float) -> None:
    """Cap this process's address space at what it maps now plus ``memory_mb``
    (never above the hard limit)."""
    soft = _address_space() + int(memory_mb * MB)
    hard = resource.getrlimit(resource.RLIMIT_AS)[1]
    if hard != resource.RLIM_INFINITY:
        soft = min(soft, hard)
    resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def _child(conn: Any, fn: Callable[..., Any], args: tuple, memory_mb: float | None) -> None:
    try:
        if memory_mb is not None:
            _limit_memory(memory_mb)
        conn.send(("ok", fn(*args)))
    except MemoryError:
        conn.send(("memory", None))
    except BaseException as exc:  # noqa: BLE001 - handed to the parent to re-raise
        conn.send(("error", exc))
    finally:
        conn.close()


def run_limited(
    fn: Callable[..., T],
    *args: Any,
    timeout: float | None = None,
    memory_mb: float | None = None,
) -> T | LimitExceeded:
    """``fn(*args)``, or :class:`LimitExceeded` when it passes ``timeout`` or ``memory_mb``.

    With neither limit the call runs in this process.  A child that dies
    without an answer while under a memory guard (a native library aborting on
    a failed allocation) counts as exceeding the memory limit.  Limits that
    :func:`check_limits` refuses raise ``ValueError`` before anything runs.
    """
    check_limits(timeout, memory_mb)
    if timeout is None and memory_mb is None:
        return fn(*args)
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(child, fn, args, memory_mb), daemon=True)
    proc.start()
    child.close()
    try:
        if not parent.poll(timeout):
            return LimitExceeded("timeout", timeout)
        try:
            status, value = parent.recv()
        except EOFError:
            if memory_mb is not None:
                return LimitExceeded("memory", memory_mb)
            raise RuntimeError(f"the solver process died (exit code {proc.exitcode})") from None
    finally:
        if proc.is_alive():
            proc.kill()
        proc.join()
        parent.close()
    if status == "memory":
        return LimitExceeded("memory", memory_mb)
    if status == "error":
        raise value
    return value
