"""KB fixtures: every KB test runs on SQLite and on a real PostgreSQL server.

The PostgreSQL server (:class:`kb.pgserver.PostgresServer`) starts once per
session, on a free loopback port in a temporary directory, and is stopped at
the end; each test gets its own empty schema.  Without the server binaries
the PostgreSQL cases are skipped with the reason, except under CI
(``CI=true``), where that is a failure.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator

import pytest
from sqlalchemy import create_engine, inspect, select, table, text

from kb.pgserver import BACKENDS, PostgresServer, find_bindir


@pytest.fixture(scope="session")
def postgres_server() -> Iterator[PostgresServer]:
    bindir = find_bindir()
    if bindir is None:
        reason = "PostgreSQL server binaries not found (install Debian's postgresql package)"
        if os.environ.get("CI") == "true":
            pytest.fail(f"{reason}; CI must run the PostgreSQL backend", pytrace=False)
        pytest.skip(reason)
    server = PostgresServer(bindir).start()
    yield server
    server.stop()


@pytest.fixture(params=BACKENDS)
def kb_url(request, tmp_path) -> Iterator[str]:
    """An empty KB URL, on each backend in turn."""
    if request.param == "sqlite":
        yield f"sqlite:///{tmp_path / 'kb.db'}"
        return
    server: PostgresServer = request.getfixturevalue("postgres_server")
    schema, url = server.new_schema_url()
    yield url
    server.drop_schema(schema)


def dump(url: str) -> dict[str, list[tuple]]:
    """Every row of every table at ``url``, for content comparisons."""
    engine = create_engine(url)
    try:
        with engine.connect() as conn:
            if conn.dialect.name == "sqlite":
                conn.execute(text("PRAGMA busy_timeout = 30000"))
            names = inspect(conn).get_table_names()
            return {
                name: sorted(map(tuple, conn.execute(select(text("*")).select_from(table(name)))))
                for name in names
            }
    finally:
        engine.dispose()


@pytest.fixture
def content(kb_url) -> Callable[[], dict[str, list[tuple]]]:
    """``content()``: the KB's whole content now (every row of every table)."""
    return lambda: dump(kb_url)
