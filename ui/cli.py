"""The ``seewhy`` command line: composes kb/, reasoning/, learners/, perception/.

Each top-level command lives in one ``ui`` module that registers it
(:data:`COMMANDS`). A run builds the app from the module of the command it is
given only (:func:`main`), so that ``seewhy kb list`` does not first import the
perception stack; ``seewhy --help``, an unknown command and ``app`` (what the
tests drive) have every command.
"""

from __future__ import annotations

import importlib
import sys
from typing import Any

import typer

COMMANDS: dict[str, str] = {
    "kb": "ui.cli_kb",
    **dict.fromkeys(("solve", "why", "regress"), "ui.cli_reasoning"),
    **dict.fromkeys(("data", "perceive"), "ui.cli_perceive"),
    **dict.fromkeys(("learn", "learner"), "ui.cli_learn"),
    **dict.fromkeys(("see", "see-train", "see-teach"), "ui.cli_see"),
    "ui": "ui.cli_app",
    "demo": "ui.demo",
}
"""Top-level command → the module whose ``register(app)`` adds it; the modules
register in this order (``--help`` lists commands, then groups, each in it)."""


def build(modules: list[str] | None = None) -> typer.Typer:
    """The ``seewhy`` app with the commands of ``modules`` (default: every one)."""
    built = typer.Typer(
        name="seewhy",
        help="seewhy — explain what you see: argumentation KB, reasoning and learning.",
        no_args_is_help=True,
        add_completion=False,
    )
    built.callback()(_group)  # a group even when one module's one command is in it
    for name in dict.fromkeys(COMMANDS.values()) if modules is None else modules:
        importlib.import_module(name).register(built)
    return built


def _group() -> None:
    """No options of its own: the app's callback, which makes it a group of commands."""


def main() -> None:
    """Console-script entry point: the app of the command given, else every command."""
    module = COMMANDS.get(sys.argv[1]) if len(sys.argv) > 1 else None
    build(None if module is None else [module])()


def __getattr__(name: str) -> Any:
    """``app``: every command (PEP 562; built when first asked for)."""
    if name != "app":
        raise AttributeError(f"module 'ui.cli' has no attribute {name!r}")
    globals()["app"] = built = build()
    return built


if __name__ == "__main__":
    main()
