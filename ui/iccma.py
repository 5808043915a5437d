"""The ICCMA'23 solver interface: ``seewhy solve`` and the ``seewhy-iccma`` executable.

ICCMA harnesses (probo2, the competition scripts) call a solver as::

    seewhy-iccma -p DC-PR -f file.af [-fo i23] -a 3
    seewhy-iccma --problems          # [CE-AD,CE-CF,...]
    seewhy-iccma --formats           # [i23,apx,tgf,json,aif,graphml]
    seewhy-iccma                     # name, version and authors

Output, as in the ICCMA'23 rules (witness lines ``w a1 a2 …``, names in the
framework's order; a bare ``w`` is the empty set):

- ``DC``: ``YES`` and a ``w`` line with an extension containing the argument, or ``NO``;
- ``DS``: ``YES``, or ``NO`` and a ``w`` line with an extension without the argument;
- ``SE``: a ``w`` line with one extension, or ``NO`` when there is none;
- ``CE``: the number of extensions;
- ``EE`` (ours): one ``w`` line per extension (no line when there is none).

An ICCMA'23 file is read as the ICCMA'23 rules say: every ``#`` line is a
comment (seewhy's ``#name`` comments too, :func:`kb.formats.iccma.read_framework_indexed`),
so the arguments, the ``-a`` query and the witnesses are the indices ``1`` … ``n``.
Files of the other readable formats (``-fo``, else the file's extension) keep
their names.

``--timeout S`` and ``--memory-mb M`` bound the solve (run in a child process,
:mod:`reasoning.limits`): past either limit the answer is ``UNKNOWN`` on
stdout, the reason on stderr, and exit code 0.  A limit must be a positive,
finite number no larger than the system can apply (``inf`` is refused: leave
the option out for no limit).

Bad input (unknown task or semantics, ``-a`` missing for DC/DS or naming no
argument of the framework, a file that does not parse) is one line on stderr
and exit code 2.  This module only parses, dispatches to :mod:`reasoning` and
prints.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Annotated

import typer

from kb.errors import KBError
from kb.formats import FORMATS as FILE_FORMATS
from kb.formats import FormatError, detect_format, read_framework
from kb.formats.iccma import read_framework_indexed
from reasoning import AF, FrameworkError, acceptance, count_extensions, extensions, some_extension
from reasoning.bipolar import BIPOLAR_SEMANTICS
from reasoning.limits import LimitExceeded, check_limits, run_limited
from reasoning.semantics import (
    SEMANTICS,
    TASKS,
    CrosscheckError,
    UnknownArgumentError,
    UnknownSemanticsError,
)

FORMATS = tuple(name for name, info in FILE_FORMATS.items() if info.can_read)
"""Input formats of the solver interface (``-fo``): every format :mod:`kb.formats` reads."""

ENGINES = ("native", "asp", "both")
ALL_SEMANTICS = (*SEMANTICS, *sorted(BIPOLAR_SEMANTICS))

EngineOption = Annotated[str, typer.Option(help="Engine: native, asp or both.")]


class BadInput(ValueError):
    """A solver call the interface refuses (reported on stderr, exit code 2)."""


USER_ERRORS = (
    BadInput,
    FormatError,
    FrameworkError,
    KBError,
    OSError,
    UnknownArgumentError,
    UnknownSemanticsError,
)
"""Errors that mean "the input is wrong", not "the program is wrong"."""


@contextmanager
def bad_input(program: str) -> Iterator[None]:
    """Report a user error as ``program: error: …`` on stderr and exit 2; a disagreement
    of the two engines (``--engine both``) as exit 1."""
    try:
        yield
    except USER_ERRORS as exc:
        print(f"{program}: error: {exc}", file=sys.stderr)
        raise typer.Exit(2) from None
    except CrosscheckError as exc:
        print(f"{program}: engines disagree: {exc}", file=sys.stderr)
        raise typer.Exit(1) from None


@contextmanager
def writing(path: Path | None) -> Iterator[None]:
    """Report a failure to write the output file ``path`` as an ``OSError`` that says
    ``cannot write PATH: reason`` (inside :func:`bad_input` or
    :func:`ui.cli_kb.user_errors`: one line, exit 2)."""
    try:
        yield
    except OSError as exc:
        raise OSError(f"cannot write {path}: {exc.strerror or exc}") from None


def check_choice(value: str, choices: tuple[str, ...], what: str) -> None:
    """Refuse ``value`` unless it is one of ``choices``."""
    if value not in choices:
        raise BadInput(f"unknown {what} {value!r}; choose one of {', '.join(choices)}")


def problems() -> list[str]:
    """Every supported ``TASK-SEM`` problem, sorted."""
    return sorted(f"{task}-{sem}" for task in TASKS for sem in ALL_SEMANTICS)


def parse_problem(problem: str) -> tuple[str, str]:
    """Split ``TASK-SEM`` and check both parts."""
    task, _, sem = problem.upper().partition("-")
    if task not in TASKS:
        raise BadInput(f"unknown task {task!r} in {problem!r}; tasks: {' '.join(TASKS)}")
    if sem not in ALL_SEMANTICS:
        raise BadInput(
            f"unknown semantics {sem!r} in {problem!r}; semantics: {' '.join(ALL_SEMANTICS)}"
        )
    return task, sem


def witness(fw: AF, extension: frozenset[str]) -> str:
    """The ICCMA witness line ``w a1 a2 …`` (arguments in the framework's order)."""
    return " ".join(["w", *(a for a in fw.names if a in extension)])


def answer(fw: AF, task: str, sem: str, argument: str | None, engine: str) -> list[str]:
    """The output lines of one solver call on a parsed framework."""
    if task in ("DC", "DS"):
        if argument is None:
            raise BadInput(f"{task} needs the query argument: -a ARG")
        if argument not in fw:
            raise BadInput(f"argument {argument!r} is not in the framework")
        mode = "credulous" if task == "DC" else "skeptical"
        result = acceptance(fw, argument, sem, mode=mode, engine=engine)
        lines = ["YES" if result.accepted else "NO"]
        if result.witness is not None:
            lines.append(witness(fw, result.witness))
        return lines
    if task == "SE":
        extension = some_extension(fw, sem, engine=engine)
        return ["NO"] if extension is None else [witness(fw, extension)]
    if task == "CE":
        return [str(count_extensions(fw, sem, engine=engine))]
    return [witness(fw, e) for e in extensions(fw, sem, engine=engine)]


def solve(
    problem: Annotated[
        str | None, typer.Option("-p", help="Problem TASK-SEM, e.g. DC-PR (see --problems).")
    ] = None,
    file: Annotated[Path | None, typer.Option("-f", help="Framework file.")] = None,
    fmt: Annotated[
        str | None,
        typer.Option(
            "-fo",
            help=f"File format: {', '.join(FORMATS)} (default: the extension, else i23).",
        ),
    ] = None,
    argument: Annotated[
        str | None, typer.Option("-a", help="Query argument (DC, DS); i23 arguments are 1..n.")
    ] = None,
    engine: EngineOption = "native",
    list_problems: Annotated[
        bool, typer.Option("--problems", help="Print the supported problems and exit.")
    ] = False,
    list_formats: Annotated[
        bool, typer.Option("--formats", help="Print the supported formats and exit.")
    ] = False,
    timeout: Annotated[
        float | None, typer.Option("--timeout", help="Give up after S seconds: UNKNOWN.")
    ] = None,
    memory_mb: Annotated[
        float | None, typer.Option("--memory-mb", help="Give up past M MB more memory: UNKNOWN.")
    ] = None,
) -> None:
    """Solve one ICCMA'23 problem (DC, DS, SE, CE, and EE) on a framework file."""
    if list_problems:
        print(f"[{','.join(problems())}]")
        return
    if list_formats:
        print(f"[{','.join(FORMATS)}]")
        return
    if problem is None and file is None:
        print(banner())
        return
    with bad_input(_program()):
        if problem is None or file is None:
            raise BadInput("both -p TASK-SEM and -f FILE are needed (see --help)")
        task, sem = parse_problem(problem)
        try:
            check_limits(timeout, memory_mb)
        except ValueError as exc:
            raise BadInput(str(exc)) from None
        check_choice(engine, ENGINES, "engine")
        if fmt is not None:
            check_choice(fmt, FORMATS, "format")
        fw = read_input(file, fmt or _format_of(file))
        lines = run_limited(
            answer, fw, task, sem, argument, engine, timeout=timeout, memory_mb=memory_mb
        )
    if isinstance(lines, LimitExceeded):
        print(f"{_program()}: {lines}", file=sys.stderr)
        lines = ["UNKNOWN"]
    sys.stdout.write("".join(f"{line}\n" for line in lines))


def banner() -> str:
    """Name, version and authors: what ICCMA asks a solver to print when called bare."""
    try:
        ver = version("seewhy")
    except PackageNotFoundError:
        ver = "unknown"
    return f"seewhy {ver}\nthe seewhy authors"


def read_input(file: Path, fmt: str) -> AF:
    """The framework of a solver call: an ICCMA'23 file in indices ``1`` … ``n`` (name
    comments are comments), any other format with its names."""
    if fmt == "i23":
        return read_framework_indexed(file)
    return read_framework(file, fmt)


def _format_of(file: Path) -> str:
    """The format the file name tells, else ICCMA'23's own ``i23``."""
    try:
        return detect_format(file)
    except FormatError:
        return "i23"


def _program() -> str:
    return Path(sys.argv[0]).name or "seewhy"


app = typer.Typer(add_completion=False, help="ICCMA'23 solver interface of seewhy.")
app.command()(solve)


def main() -> None:
    """Console script ``seewhy-iccma``."""
    app()
