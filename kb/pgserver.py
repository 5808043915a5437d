"""A throw-away PostgreSQL server for the KB tests and benchmarks (not used at run time).

:class:`PostgresServer` runs Debian's ``postgresql`` server binaries on a free
loopback port, with its data directory and unix socket in a fresh temporary
directory, as a non-root user (``postgres``, via ``runuser``, when started as
root: PostgreSQL refuses to run as root).  Durability settings are those of
a real server except ``fsync=off``: the tests kill KB *clients*, never the
server.  ``stop()`` shuts it down and deletes the directory.
"""

from __future__ import annotations

import glob
import os
import shutil
import socket
import subprocess
import tempfile
import uuid
from pathlib import Path

SERVER_USER = "postgres"


BACKENDS = ("sqlite", "postgresql")
"""The KB backends a benchmark can measure."""


def chosen_backends(text: str) -> list[str]:
    """The comma-separated backends of a benchmark's ``--backends``; one that is not
    among :data:`BACKENDS` is a ``ValueError`` naming them (no backend is skipped
    silently)."""
    chosen = [b.strip() for b in text.split(",") if b.strip()]
    unknown = [b for b in chosen if b not in BACKENDS]
    if unknown or not chosen:
        raise ValueError(f"--backends: {', '.join(unknown) or 'none given'}; "
                         f"choose from {', '.join(BACKENDS)}")  # fmt: skip
    return chosen


def find_bindir() -> Path | None:
    """The newest installed PostgreSQL server's ``bin`` directory, or None."""
    candidates = sorted(
        glob.glob("/usr/lib/postgresql/*/bin/postgres"),
        key=lambda p: (
            int(Path(p).parent.parent.name) if Path(p).parent.parent.name.isdigit() else 0
        ),
    )
    if candidates:
        return Path(candidates[-1]).parent
    found = shutil.which("postgres")
    return Path(found).parent if found else None


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


class PostgresServer:
    """A PostgreSQL server in a temporary directory; ``url(schema)`` gives KB URLs."""

    def __init__(self, bindir: Path) -> None:
        self.bindir = bindir
        self.root = Path(tempfile.mkdtemp(prefix="seewhy-pg-"))
        self.data = self.root / "data"
        self.port = _free_port()
        self._as_user: list[str] = []
        if os.geteuid() == 0:
            shutil.chown(self.root, SERVER_USER)
            self._as_user = ["runuser", "-u", SERVER_USER, "--"]

    def _run(self, *args: str) -> None:
        subprocess.run(
            [*self._as_user, *args], check=True, capture_output=True, text=True, timeout=120
        )

    def start(self) -> PostgresServer:
        self._run(
            str(self.bindir / "initdb"), "-D", str(self.data), "-U", "postgres",
            "--auth=trust", "-E", "UTF8", "--locale=C", "-N",
        )  # fmt: skip
        options = (
            f"-p {self.port} -k {self.root} -c listen_addresses=127.0.0.1 "
            "-c fsync=off -c max_connections=200 -c shared_buffers=256MB "
            "-c max_wal_size=4GB -c maintenance_work_mem=256MB"
        )
        self._run(
            str(self.bindir / "pg_ctl"), "-D", str(self.data), "-l", str(self.root / "log"),
            "-w", "-t", "60", "-o", options, "start",
        )  # fmt: skip
        return self

    def stop(self) -> None:
        try:
            self._run(str(self.bindir / "pg_ctl"), "-D", str(self.data), "-m", "fast", "-w", "stop")
        finally:
            shutil.rmtree(self.root, ignore_errors=True)

    def admin_url(self) -> str:
        return f"postgresql+psycopg://postgres@127.0.0.1:{self.port}/postgres"

    def new_schema_url(self) -> tuple[str, str]:
        """A fresh, empty schema and the KB URL whose ``search_path`` is that schema."""
        import psycopg

        schema = f"kb_{uuid.uuid4().hex[:12]}"
        with psycopg.connect(self.admin_url().replace("+psycopg", ""), autocommit=True) as conn:
            conn.execute(f"CREATE SCHEMA {schema}")
        return schema, f"{self.admin_url()}?options=-csearch_path%3D{schema}"

    def drop_schema(self, schema: str) -> None:
        import psycopg

        with psycopg.connect(self.admin_url().replace("+psycopg", ""), autocommit=True) as conn:
            conn.execute("SET lock_timeout = '30s'")  # a leaked connection fails, not hangs
            conn.execute(f"DROP SCHEMA IF EXISTS {schema} CASCADE")
