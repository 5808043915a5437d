"""``seewhy ui``: what it refuses before it hands over to Streamlit."""

from __future__ import annotations

import socket

from typer.testing import CliRunner

from ui.cli import app

runner = CliRunner()


def test_a_port_in_use_is_refused_before_streamlit_starts(tmp_path):
    """Streamlit itself would log "Port … is not available" and exit 1; and no KB is
    made for an app that cannot start."""
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        kb = f"sqlite:///{tmp_path / 'kb.db'}"
        result = runner.invoke(app, ["ui", "--port", str(port), "--headless", "--kb", kb])
    text = " ".join(result.output.replace("│", " ").split())
    assert result.exit_code == 2 and f"127.0.0.1:{port}: in use" in text, text
    assert not (tmp_path / "kb.db").exists()
    result = runner.invoke(app, ["ui", "--port", "70000", "--kb", kb])
    assert result.exit_code == 2 and "no port 70000" in " ".join(result.output.split())
