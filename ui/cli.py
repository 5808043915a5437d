"""The ``seewhy`` command line: composes kb/, reasoning/, learners/, perception/."""

from __future__ import annotations

import typer

from ui import cli_app, cli_kb, cli_learn, cli_perceive, cli_reasoning, cli_see, demo

app = typer.Typer(
    name="seewhy",
    help="seewhy — explain what you see: argumentation KB, reasoning and learning.",
    no_args_is_help=True,
    add_completion=False,
)
app.add_typer(cli_kb.app, name="kb", help="Create, edit, import and export the knowledge base.")
cli_reasoning.register(app)
cli_perceive.register(app)
cli_learn.register(app)
cli_see.register(app)
cli_app.register(app)
demo.register(app)


def main() -> None:
    """Console-script entry point."""
    app()


if __name__ == "__main__":
    main()
