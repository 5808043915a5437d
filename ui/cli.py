"""The ``seewhy`` command line: composes kb/, reasoning/, learners/, perception/.

Each top-level command lives in one ``ui`` module that registers it
(:data:`COMMANDS`). A run builds the app from the module of the command it is
given only (:func:`main`), so that ``seewhy kb list`` does not first import the
perception stack, and ``seewhy --help`` lists the commands from their summaries
without importing any (:func:`listing`). ``app`` (what the tests drive) has
every command.
"""

from __future__ import annotations

import importlib
import sys
from importlib import metadata
from typing import Annotated, Any, NamedTuple

import typer

HELP = "seewhy — explain what you see: argumentation KB, reasoning and learning."


class Command(NamedTuple):
    """A top-level command: the module whose ``register(app)`` adds it, and the
    first line of its help, which ``seewhy --help`` lists."""

    module: str
    summary: str


COMMANDS: dict[str, Command] = {
    "solve": Command(
        "ui.cli_reasoning",
        "Solve one ICCMA'23 problem (DC, DS, SE, CE, and EE) on a framework file.",
    ),
    "why": Command(
        "ui.cli_reasoning",
        "Explain why ARG is (not) accepted, with a certificate a verifier can check.",
    ),
    "regress": Command(
        "ui.cli_reasoning",
        "Check a regression suite; exit 1 if any fact fails, 2 if the suite is malformed.",
    ),
    "learn": Command(
        "ui.cli_learn", "Evaluate learners online on a thesis scenario or data set (thesis §2.5)."
    ),
    "see": Command(
        "ui.cli_see", "Segment parts, record them in the KB, recognise the category and explain it."
    ),
    "see-train": Command(
        "ui.cli_see", "Teach the recogniser synthetic views and save it (model dir + KB)."
    ),
    "see-teach": Command(
        "ui.cli_see",
        "Teach the recogniser labelled clouds of one category and save it (model dir + KB).",
    ),
    "ui": Command("ui.cli_app", "Start the expert app on the KB."),
    "demo": Command(
        "ui.demo",
        "Run the main job: reasoning, learning, explained recognition, expert, export.",
    ),
    "learner": Command("ui.cli_learn", "A learner checkpointed in the KB."),
    "kb": Command("ui.cli_kb", "Create, edit, import and export the knowledge base."),
    "data": Command("ui.cli_perceive", "Synthetic data."),
    "perceive": Command(
        "ui.cli_perceive",
        "Local-HDP category recognition: teach, ask, forget (§4.3.5); evaluate (§4.4).",
    ),
}
"""Top-level command → its :class:`Command`, in the order ``--help`` lists them; the
modules register in the order they first appear (a module lists its commands,
then its groups)."""


def _app() -> typer.Typer:
    built = typer.Typer(name="seewhy", help=HELP, no_args_is_help=True, add_completion=False)
    built.callback()(_group)  # a group even when one module's one command is in it
    return built


def _print_version(asked: bool) -> None:
    if asked:
        typer.echo(f"seewhy {metadata.version('seewhy')}")
        raise typer.Exit()


def _group(
    version: Annotated[
        bool,
        typer.Option(
            "--version",
            help="Print seewhy's version and exit.",
            is_eager=True,
            callback=_print_version,
        ),
    ] = False,
) -> None:
    """The app's callback, which makes it a group of commands (and takes ``--version``)."""


def _listed() -> None:
    """A command of :func:`listing`, which never runs (:func:`main` builds the real one)."""


def build(modules: list[str] | None = None) -> typer.Typer:
    """The ``seewhy`` app with the commands of ``modules`` (default: every one)."""
    built = _app()
    every = dict.fromkeys(command.module for command in COMMANDS.values())
    for name in every if modules is None else modules:
        importlib.import_module(name).register(built)
    return built


def listing() -> typer.Typer:
    """The ``seewhy`` app as ``--help`` shows it: each command by its summary only
    (none of them runs; an unknown one is refused as by the full app)."""
    built = _app()
    for name, command in COMMANDS.items():
        built.command(name, help=command.summary)(_listed)
    return built


def main() -> None:
    """Console-script entry point: the app of the command given, else the listing."""
    command = COMMANDS.get(sys.argv[1]) if len(sys.argv) > 1 else None
    (listing() if command is None else build([command.module]))()


def __getattr__(name: str) -> Any:
    """``app``: every command (PEP 562; built when first asked for)."""
    if name != "app":
        raise AttributeError(f"module 'ui.cli' has no attribute {name!r}")
    globals()["app"] = built = build()
    return built


if __name__ == "__main__":
    main()
