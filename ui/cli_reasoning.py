"""``seewhy solve``, ``seewhy why`` and ``seewhy regress``: the reasoning commands.

``register(app)`` adds them to the top-level ``seewhy`` app.  ``solve`` is the
ICCMA'23 interface of :mod:`ui.iccma` (also installed as ``seewhy-iccma``);
``why`` renders :func:`reasoning.explanation.explain`; ``regress`` runs a suite of
:mod:`ui.regress`.  Bad input is one line on stderr and exit code 2.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.panel import Panel
from rich.table import Table
from rich.text import Text

from kb.errors import NotFoundError
from kb.formats import read_framework
from reasoning import AF
from reasoning.explanation import MODES, ExplanationError, explain
from ui.cli_kb import DEFAULT_FRAMEWORK, open_kb, require_directory
from ui.iccma import ENGINES, BadInput, EngineOption, bad_input, check_choice, solve, writing
from ui.regress import Report, SuiteError, run_suite

out = Console(markup=False)  # names and paths are shown as given, never as markup


def why(
    argument: Annotated[
        str, typer.Argument(help="The argument to explain (with --object: the object).")
    ],
    semantics: Annotated[str, typer.Option("--semantics", "-s", help="GR, CO, PR or ST.")] = "GR",
    mode: Annotated[str, typer.Option(help="credulous or skeptical.")] = "credulous",
    file: Annotated[Path | None, typer.Option("-f", "--file", help="Framework file.")] = None,
    fmt: Annotated[
        str | None, typer.Option("-fo", "--format", help="File format (default: detected).")
    ] = None,
    framework: Annotated[
        str | None,
        typer.Option(
            "--framework", "-F", help="Framework name in the KB (default: default, as kb add's)."
        ),
    ] = None,
    kb: Annotated[
        str | None,
        typer.Option("--kb", envvar="SEEWHY_KB", help="KB URL (default sqlite:///seewhy.db)."),
    ] = None,
    revision: Annotated[
        int | None,
        typer.Option("--revision", help="KB revision, with -F (default: the latest)."),
    ] = None,
    engine: EngineOption = "native",
    as_json: Annotated[bool, typer.Option("--json", help="Print the explanation as JSON.")] = False,
    recognised: Annotated[
        bool,
        typer.Option(
            "--object",
            help="ARG is an object recognised earlier (seewhy see / perceive ask): explain "
            "its recorded category with the KB's arguments now.",
        ),
    ] = False,
) -> None:
    """Explain why ARG is (not) accepted, with a certificate a verifier can check.

    With --object, why the recognised object ARG is what the KB recorded."""
    if recognised:
        _why_object(argument, kb, as_json, file is not None or framework is not None)
        return
    with bad_input("seewhy why"):
        check_choice(mode, tuple(sorted(MODES)), "mode")
        check_choice(engine, ENGINES, "engine")
        fw = _framework(file, fmt, framework, kb, revision)
        try:
            explanation = explain(fw, argument, semantics.upper(), mode, engine=engine)
        except ExplanationError as exc:
            raise BadInput(f"no explanation: {exc}") from None
    if as_json:
        typer.echo(explanation.to_json())
        return
    style = "green" if explanation.accepted else "red"
    title = Text(f"why {argument} ({explanation.semantics}, {mode})", style=style)
    out.print(Panel(Text(explanation.to_text()), title=title, expand=False))


def _why_object(name: str, url: str | None, as_json: bool, framework_given: bool) -> None:
    """``seewhy why NAME --object``: :func:`perception.recorded.explain_recorded`."""
    from perception.recorded import explain_recorded

    with bad_input("seewhy why"):
        if framework_given:
            raise BadInput("--object explains a recognised object of the KB; it takes no -f or -F")
        with open_kb(url) as kb:
            explained = explain_recorded(kb, name)
    if as_json:
        typer.echo(json.dumps(explained.to_dict(), indent=2))
        return
    lines = [explained.text]
    if explained.recognition is not None:
        lines.append(f"parts recorded: {explained.recognition.parts_text() or 'none'}")
    if explained.scores is not None:
        ranked = ", ".join(f"{c} {b:.3f}" for c, b in explained.scores.items())
        lines.append(f"per-word bounds recorded: {ranked}")
    when = "the KB's arguments now" if explained.now is not None else "as recorded"
    title = f"why {name} is a {explained.recorded} ({explained.method}, {when})"
    out.print(Panel(Text("\n".join(lines)), title=title, expand=False))


def _framework(
    file: Path | None, fmt: str | None, name: str | None, url: str | None, revision: int | None
) -> AF:
    """The framework named on the command line: a file (``-f``) or a KB framework
    (``-F``; without either, the KB's ``default``, where ``kb add`` puts arguments)."""
    if file is not None and name is not None:
        raise BadInput("give either -f FILE or --framework NAME (with --kb URL), not both")
    if file is not None:
        if revision is not None:
            raise BadInput("--revision goes with a KB framework (-F NAME); a file has none")
        return read_framework(file, fmt)
    name = name or DEFAULT_FRAMEWORK
    with open_kb(url) as kb:
        try:
            return kb.snapshot(name, at_revision=revision)
        except NotFoundError as exc:
            names = [f["name"] for f in kb.frameworks()]
            if name in names:
                raise  # another thing is not there (a revision)
            raise BadInput(
                f"{exc}; name one with -F (the KB's frameworks: {', '.join(names) or 'none'}) "
                "or give -f FILE"
            ) from None


def regress(
    suite: Annotated[Path, typer.Argument(help="The suite (TOML), see ui/regress.py.")],
    engine: Annotated[
        str | None, typer.Option(help="Override the suite's engine: native, asp or both.")
    ] = None,
    json_file: Annotated[
        Path | None, typer.Option("--json", help="Also write the results to this JSON file.")
    ] = None,
) -> None:
    """Check a regression suite; exit 1 if any fact fails, 2 if the suite is malformed."""
    with bad_input("seewhy regress"):
        with writing(json_file):  # a name too long for the file system fails here
            require_directory(json_file, "--json")
        if engine is not None:
            check_choice(engine, ENGINES, "engine")
        try:
            report = run_suite(suite, engine)
        except SuiteError as exc:
            raise BadInput(str(exc)) from None
    out.print(_table(report))
    if json_file is not None:
        with bad_input("seewhy regress"), writing(json_file):
            json_file.write_text(json.dumps(report.to_dict(), indent=2) + "\n", encoding="utf-8")
    if report.failed:
        raise typer.Exit(1)


def _table(report: Report) -> Table:
    passed = len(report.outcomes) - report.failed
    table = Table(
        title=f"{report.suite} ({report.engine}): {passed} passed, {report.failed} failed"
    )
    for column in ("framework", "fact", "result", "observed"):
        table.add_column(column)
    for o in report.outcomes:
        result = Text("PASS", style="green") if o.passed else Text("FAIL", style="bold red")
        table.add_row(Text(o.framework), Text(o.fact), result, Text(o.observed))
    return table


def register(app: typer.Typer) -> None:
    """Add ``solve``, ``why`` and ``regress`` to the ``seewhy`` app."""
    app.command("solve")(solve)
    app.command("why")(why)
    app.command("regress")(regress)
