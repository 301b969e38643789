"""Fixtures of the event store tests: every backend, through one parametrised fixture.

``backend`` runs every test that uses ``log`` or ``store`` once per backend:

* ``aiosqlite``: :func:`open_sqlite` as shipped (the writer commits on the aiosqlite
  connection's own thread), on a real SQLite file in pytest's tmp_path;
* ``core``: the same file with the writer on the backend-neutral
  :class:`~eventstore.session.CoreWriteSession`;
* ``postgres``: :func:`open_postgres` on a database of the test's own
  (:mod:`tests.pg`), dropped after it.

Tests about SQLite itself are marked ``sqlite_only``; ``log`` lets a test look at the
table behind the store's back on either backend.
"""

from __future__ import annotations

import asyncio
import re
import sqlite3
from collections.abc import AsyncIterator, Iterator
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy.ext.asyncio import create_async_engine

from eventstore import SQLiteRecorder, SQLRecorder
from eventstore.session import CoreWriteSession
from eventstore.sqlite import _install_pragmas, _migrate
from migrations import open_postgres, open_sqlite, upgrade_to_head
from tests import pg

BACKENDS = ("aiosqlite", "core", "postgres")


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "sqlite_only: a test of the SQLite backend itself")


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    if "backend" in metafunc.fixturenames:
        sqlite_only = metafunc.definition.get_closest_marker("sqlite_only") is not None
        kinds = [k for k in BACKENDS if not (sqlite_only and k == "postgres")]
        metafunc.parametrize("backend", kinds, indirect=True)


async def open_sqlite_core(path: Path, **options: Any) -> SQLiteRecorder:
    """:func:`open_sqlite`, with the writer on plain SQLAlchemy Core (``options`` as the
    store's own)."""
    await asyncio.to_thread(_migrate, path, 5000, upgrade_to_head)
    url = f"sqlite+aiosqlite:///{path}"
    write_engine = create_async_engine(url, pool_size=1, max_overflow=0)
    read_engine = create_async_engine(
        url, pool_size=2, max_overflow=0, isolation_level="AUTOCOMMIT"
    )
    for engine in (write_engine, read_engine):
        _install_pragmas(engine.sync_engine, 5000, explicit_begin=False)
    store = SQLiteRecorder(
        path,
        write_engine,
        read_engine,
        read_pool_size=2,
        session=CoreWriteSession.create,
        **options,
    )
    await store.start()
    return store


class Log:
    """The log of one test on one backend: open stores on it, and look at its table with
    a connection of its own, as someone with access to the database would."""

    def __init__(self, kind: str, location: Path | str) -> None:
        self.kind = kind
        self.location = location

    @property
    def postgres(self) -> bool:
        return self.kind == "postgres"

    async def open(self, **options: Any) -> SQLRecorder:
        if self.postgres:
            return await open_postgres(str(self.location), **options)
        if self.kind == "core":
            return await open_sqlite_core(Path(self.location), **options)
        return await open_sqlite(self.location, **options)

    def rows(self, columns: str = "seq, stream, version, type, data") -> list[tuple[Any, ...]]:
        """The table's rows (by seq), read without the store."""
        sql = f"SELECT {columns} FROM events ORDER BY seq"
        if self.postgres:
            return pg.run_blocking(pg.fetch(str(self.location), sql))
        connection = sqlite3.connect(self.location)
        try:
            return connection.execute(sql).fetchall()
        finally:
            connection.close()

    def execute(self, sql: str, parameters: tuple[Any, ...] = ()) -> None:
        """Run one statement (``?`` placeholders) without the store, and commit."""
        if self.postgres:
            numbered = iter(range(1, len(parameters) + 1))
            sql = re.sub(r"\?", lambda _: f"${next(numbered)}", sql)
            pg.run_blocking(pg.execute(str(self.location), sql, *parameters))
            return
        connection = sqlite3.connect(self.location)
        try:
            with connection:
                connection.execute(sql, parameters)
        finally:
            connection.close()


@pytest.fixture
def db_path(tmp_path: Path) -> Path:
    return tmp_path / "events.db"


@pytest.fixture
def backend(request: pytest.FixtureRequest) -> str:
    return str(request.param)


@pytest.fixture
def log(backend: str, db_path: Path) -> Iterator[Log]:
    if backend == "postgres":
        with pg.temporary_database() as url:
            yield Log(backend, url)
    else:
        yield Log(backend, db_path)


@pytest.fixture
async def store(log: Log) -> AsyncIterator[SQLRecorder]:
    recorder = await log.open()
    try:
        yield recorder
    finally:
        await recorder.close()
