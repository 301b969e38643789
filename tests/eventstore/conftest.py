"""Fixtures of the event store tests: a real SQLite file in pytest's tmp_path.

``store`` runs every test that takes it twice: on :func:`open_sqlite` as shipped (the
writer commits through the aiosqlite connection itself) and on the backend-neutral
:class:`~eventstore.session.CoreWriteSession` that other backends start from.
"""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator
from pathlib import Path

import pytest
from sqlalchemy.ext.asyncio import create_async_engine

from eventstore import SQLiteRecorder
from eventstore.session import CoreWriteSession
from eventstore.sqlite import _install_pragmas, _migrate
from migrations import open_sqlite, upgrade_to_head


async def open_sqlite_core(path: Path, *, head_file: Path | None = None) -> SQLiteRecorder:
    """:func:`open_sqlite`, with the writer on plain SQLAlchemy Core."""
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
        head_file=head_file,
    )
    await store.start()
    return store


@pytest.fixture
def db_path(tmp_path: Path) -> Path:
    return tmp_path / "events.db"


@pytest.fixture(params=["aiosqlite", "core"])
async def store(request: pytest.FixtureRequest, db_path: Path) -> AsyncIterator[SQLiteRecorder]:
    opener = open_sqlite if request.param == "aiosqlite" else open_sqlite_core
    recorder = await opener(db_path)
    try:
        yield recorder
    finally:
        await recorder.close()
