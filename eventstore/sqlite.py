"""The SQLite backend: aiosqlite engines, connection PRAGMAs and :func:`open_sqlite`.

This is the only module that knows it is talking to SQLite. Every connection, whether
it writes, reads or migrates, runs with

* ``PRAGMA busy_timeout``: wait for a lock instead of failing at once;
* ``PRAGMA journal_mode=WAL``: readers do not block the writer nor it them;
* ``PRAGMA synchronous=FULL``: a commit is on disk (the WAL fsynced) before it returns,
  which is what lets ``append`` promise durability.

Transactions: migrations switch the sqlite3 driver's own transaction handling off (it
does not BEGIN before DDL) and emit ``BEGIN IMMEDIATE``, so that a migration's check
and upgrade are one transaction, serialised against other processes opening the file.
The writer keeps the driver's implicit BEGIN, which it issues in the same call as the
batch's INSERT, saving a round trip to the driver's thread per commit: its transactions
hold nothing but that INSERT (the writer trusts its caches, being the only writer).
Readers run in autocommit, one statement each.

The writer's INSERT goes straight to aiosqlite's ``Connection.executemany`` (one round
trip to the connection's thread) rather than through SQLAlchemy's cursor adapter
(three: create, execute, close): at group-commit rates these hops, not SQLite, are
what limit throughput. The SQL is still compiled by SQLAlchemy Core, and driver errors
are wrapped in SQLAlchemy's exception types, so the store translates them as usual.
"""

from __future__ import annotations

import asyncio
import sqlite3
from pathlib import Path
from typing import Any

import aiosqlite
from sqlalchemy import Connection, create_engine, event, pool
from sqlalchemy.engine.interfaces import DBAPIConnection
from sqlalchemy.exc import DBAPIError
from sqlalchemy.ext.asyncio import AsyncConnection, AsyncEngine, create_async_engine
from sqlalchemy.pool import ConnectionPoolEntry

from ._sql import translate_errors
from .bulk import BulkInsert, Row, compile_insert
from .migrate import upgrade_to_head
from .sql import SQLRecorder

__all__ = ["SQLiteRecorder", "open_sqlite"]

_PRAGMA_NAMES = ("journal_mode", "synchronous", "busy_timeout")


def _install_pragmas(engine: Any, busy_timeout_ms: int, *, explicit_begin: bool) -> None:
    """Make every new DBAPI connection of ``engine`` (a sync Engine) use our PRAGMAs.

    Args:
        engine: A synchronous engine (``AsyncEngine.sync_engine`` for async ones).
        busy_timeout_ms: Lock wait in milliseconds.
        explicit_begin: Disable the driver's implicit BEGIN and emit ``BEGIN IMMEDIATE``
            at the start of every SQLAlchemy transaction.
    """

    @event.listens_for(engine, "connect")
    def _on_connect(dbapi_connection: DBAPIConnection, record: ConnectionPoolEntry) -> None:
        if explicit_begin:
            dbapi_connection.isolation_level = None  # type: ignore[attr-defined]
        cursor = dbapi_connection.cursor()
        try:
            # busy_timeout first, so that switching to WAL waits for other connections.
            cursor.execute(f"PRAGMA busy_timeout = {int(busy_timeout_ms)}")
            cursor.execute("PRAGMA journal_mode = WAL")
            mode = cursor.fetchone()
            if mode is None or str(mode[0]).lower() != "wal":
                raise RuntimeError(f"SQLite refused journal_mode=WAL (got {mode!r})")
            cursor.execute("PRAGMA synchronous = FULL")
        finally:
            cursor.close()

    if explicit_begin:

        @event.listens_for(engine, "begin")
        def _on_begin(connection: Connection) -> None:
            connection.exec_driver_sql("BEGIN IMMEDIATE")


async def _aiosqlite_bulk_insert(connection: AsyncConnection) -> BulkInsert:
    """Return a :data:`~eventstore.bulk.BulkInsert` on the aiosqlite connection itself."""
    sql, positional = compile_insert(connection.dialect)
    assert positional  # qmark
    driver: aiosqlite.Connection = (await connection.get_raw_connection()).driver_connection

    async def insert_rows(rows: list[Row]) -> None:
        try:
            # The returned cursor is dropped unclosed: closing it would cost another
            # round trip, and a sqlite3 cursor holds nothing after executemany.
            await driver.executemany(sql, rows)
        except sqlite3.Error as exc:
            # As SQLAlchemy's own execution would: IntegrityError, OperationalError, ...
            raise DBAPIError.instance(sql, None, exc, sqlite3.Error) from exc

    return insert_rows


def _migrate(path: Path, busy_timeout_ms: int) -> None:
    """Upgrade the database file to the head revision (synchronously, in a thread)."""
    engine = create_engine(f"sqlite:///{path}", poolclass=pool.NullPool)
    _install_pragmas(engine, busy_timeout_ms, explicit_begin=True)
    try:
        with translate_errors("schema migration"), engine.begin() as connection:
            upgrade_to_head(connection)
    finally:
        engine.dispose()


class SQLiteRecorder(SQLRecorder):
    """The event store on one SQLite file. Create it with :func:`open_sqlite`."""

    def __init__(
        self, path: Path, write_engine: AsyncEngine, read_engine: AsyncEngine, **kwargs: Any
    ) -> None:
        super().__init__(write_engine, read_engine, **kwargs)
        self.path = path

    async def pragmas(self) -> dict[str, dict[str, Any]]:
        """Report the PRAGMAs in force on the writer's connection and on a read one.

        Returns:
            ``{"writer": {...}, "reader": {...}}``, each mapping ``journal_mode``,
            ``synchronous`` (2 is FULL) and ``busy_timeout`` (ms) to its value.
        """

        async def query(connection: AsyncConnection) -> dict[str, Any]:
            values: dict[str, Any] = {}
            for name in _PRAGMA_NAMES:
                result = await connection.exec_driver_sql(f"PRAGMA {name}")
                values[name] = result.scalar_one()
            await connection.rollback()  # End the transaction the first statement began.
            return values

        with translate_errors("pragma query"):
            writer = await self._writer.call(query)
            async with self._read_engine.connect() as connection:
                reader = await query(connection)
        return {"writer": writer, "reader": reader}


async def open_sqlite(
    path: str | Path,
    *,
    busy_timeout: float = 5.0,
    read_pool_size: int = 4,
    max_batch_requests: int = 1000,
    max_batch_events: int = 10_000,
    subscriber_buffer: int = 10_000,
) -> SQLiteRecorder:
    """Open (creating if needed) an event store in a SQLite file.

    Upgrades the schema to the head migration, then starts the writer.

    Args:
        path: The database file. Its directory must exist.
        busy_timeout: Seconds a connection waits for a lock before failing.
        read_pool_size: Connections kept for concurrent reads.
        max_batch_requests: At most this many appends per transaction.
        max_batch_events: Close a batch once it holds this many events.
        subscriber_buffer: Live events buffered per subscription.

    Returns:
        The open store; close it with ``await store.close()`` or ``async with``.

    Raises:
        SchemaTooNewError: The file was migrated by a newer version of the executive.
        StorageError: The file cannot be opened or migrated.
    """
    path = await asyncio.to_thread(Path(path).resolve)
    busy_timeout_ms = int(busy_timeout * 1000)
    await asyncio.to_thread(_migrate, path, busy_timeout_ms)
    url = f"sqlite+aiosqlite:///{path}"
    write_engine = create_async_engine(url, pool_size=1, max_overflow=0)
    _install_pragmas(write_engine.sync_engine, busy_timeout_ms, explicit_begin=False)
    # Reads are single statements: AUTOCOMMIT keeps no transaction (and so no WAL
    # snapshot) open between them.
    read_engine = create_async_engine(
        url, pool_size=read_pool_size, max_overflow=0, isolation_level="AUTOCOMMIT"
    )
    _install_pragmas(read_engine.sync_engine, busy_timeout_ms, explicit_begin=False)
    store = SQLiteRecorder(
        path,
        write_engine,
        read_engine,
        max_batch_requests=max_batch_requests,
        max_batch_events=max_batch_events,
        subscriber_buffer=subscriber_buffer,
        bulk_insert=_aiosqlite_bulk_insert,
    )
    try:
        await store.start()
    except BaseException:
        await store.close()
        raise
    return store
