"""``seewhy ui``: start the Streamlit app (:mod:`ui.app`) on a knowledge base.

``register(app)`` adds the command to the top-level ``seewhy`` app.  The KB URL
reaches the app as ``$SEEWHY_KB``, the variable the CLI reads too, so both
work on the same KB.  The process becomes the Streamlit server (``exec``), so
stopping it stops the app.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Annotated

import typer

from ui.cli_kb import KbUrl, open_kb, user_errors

APP = Path(__file__).parent / "app" / "main.py"


def streamlit_command(port: int, address: str, headless: bool) -> list[str]:
    """The ``streamlit run`` command line for the app."""
    return [
        sys.executable,
        "-m",
        "streamlit",
        "run",
        str(APP),
        f"--server.port={port}",
        f"--server.address={address}",
        f"--server.headless={str(headless).lower()}",
        "--browser.gatherUsageStats=false",
        "--client.toolbarMode=minimal",
    ]


def ui(
    kb: KbUrl = None,
    port: Annotated[int, typer.Option(help="Port to serve the app on.")] = 8501,
    address: Annotated[
        str, typer.Option(help="Address to listen on (0.0.0.0 to share on the network).")
    ] = "127.0.0.1",
    headless: Annotated[
        bool, typer.Option("--headless", help="Do not open a browser window.")
    ] = False,
) -> None:
    """Start the expert app on the KB.

    Pages: Graph, Why, Inject, History, Export, Regress, See, Categories, Facts."""
    with user_errors(), open_kb(kb, create=True) as store:
        url = store.url
    env = {**os.environ, "SEEWHY_KB": url}
    command = streamlit_command(port, address, headless)
    os.execve(command[0], command, env)


def register(app: typer.Typer) -> None:
    """Add ``ui`` to the ``seewhy`` app."""
    app.command("ui")(ui)
