"""``seewhy ui``: start the Streamlit app (:mod:`ui.app`) on a knowledge base.

``register(app)`` adds the command to the top-level ``seewhy`` app.  The KB URL
reaches the app as ``$SEEWHY_KB``, the variable the CLI reads too, so both
work on the same KB.  The process becomes the Streamlit server (``exec``), so
stopping it stops the app.
"""

from __future__ import annotations

import errno
import os
import socket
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


def require_free_port(address: str, port: int) -> None:
    """Refuse a port that something already listens on at ``address`` (Streamlit would
    log it and exit 1), or an address this machine does not have, before starting."""
    try:
        with socket.socket(socket.AF_INET6 if ":" in address else socket.AF_INET) as probe:
            probe.bind((address, port))
    except OverflowError:
        raise typer.BadParameter(f"no port {port} (0 to 65535)", param_hint="--port") from None
    except OSError as exc:
        problem = "in use" if exc.errno == errno.EADDRINUSE else (exc.strerror or str(exc))
        raise typer.BadParameter(f"{address}:{port}: {problem}", param_hint="--port") from None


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
    require_free_port(address, port)
    with user_errors(), open_kb(kb, create=True) as store:
        url = store.url
    env = {**os.environ, "SEEWHY_KB": url}
    command = streamlit_command(port, address, headless)
    os.execve(command[0], command, env)


def register(app: typer.Typer) -> None:
    """Add ``ui`` to the ``seewhy`` app."""
    app.command("ui")(ui)
