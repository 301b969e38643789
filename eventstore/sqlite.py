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
The writer keeps the driver's implicit BEGIN before the batch's INSERT; its
transactions hold nothing but that INSERT (the writer trusts its caches, being the
only writer). Readers run in autocommit, one statement each.

The writer's batches run on the aiosqlite connection's own thread, straight on the
sqlite3 connection underneath SQLAlchemy (:class:`_DriverThreadSession`): the writer
plans, inserts and commits there and answers the appenders with one callback per batch,
where going through SQLAlchemy's cursor adapter would cost four round trips (create,
execute, close, commit) and an awaiting task several turns of the loop. At group-commit
rates these hops, not SQLite, limit throughput. The SQL is still compiled by SQLAlchemy
Core, and driver errors are wrapped in SQLAlchemy's exception types, so the store
translates them as usual.
"""

from __future__ import annotations

import asyncio
import contextlib
import sqlite3
from collections.abc import Callable, Sequence
from pathlib import Path
from queue import SimpleQueue
from typing import Any

import aiosqlite
from sqlalchemy import Connection, Select, create_engine, event, pool
from sqlalchemy.engine.interfaces import DBAPIConnection
from sqlalchemy.exc import DBAPIError
from sqlalchemy.ext.asyncio import AsyncConnection, AsyncEngine, create_async_engine
from sqlalchemy.pool import ConnectionPoolEntry

from ._sql import translate_errors
from .chain import Head
from .session import (
    CoreWriteSession,
    Row,
    StreamHead,
    compile_insert,
    head_query,
    stream_head_query,
    to_head,
    to_stream_head,
)
from .sql import SQLRecorder

__all__ = ["SQLiteRecorder", "open_sqlite"]

_PRAGMA_NAMES = ("journal_mode", "synchronous", "busy_timeout")


# aiosqlite runs every call as a function on its connection's thread, taken from the
# queue ``_tx`` as ``(future, function)``; with no future it answers nothing. Putting our
# own job there lets the writer run its batches on that thread (see eventstore.writer).
# Both have been there since aiosqlite's first releases; without them the writer uses the
# public API through SQLAlchemy (CoreWriteSession).
def _driver_queue(driver: Any) -> SimpleQueue[Any] | None:
    queue = getattr(driver, "_tx", None)
    return queue if isinstance(queue, SimpleQueue) and hasattr(driver, "_conn") else None


def _direct_driver(driver: Any) -> aiosqlite.Connection | None:
    """The aiosqlite connection to read scan pages from directly, if the driver is one."""
    return driver if isinstance(driver, aiosqlite.Connection) else None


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


class _DriverThreadSession:
    """A :class:`~eventstore.session.DriverThreadSession` on aiosqlite's own thread."""

    def __init__(self, driver: aiosqlite.Connection, queue: SimpleQueue[Any], dialect: Any) -> None:
        self._driver = driver
        self._queue = queue
        self._insert_sql, positional = compile_insert(dialect)
        assert positional  # qmark
        self._head_sql = str(head_query().compile(dialect=dialect))
        stream_head = stream_head_query().compile(dialect=dialect)
        self._stream_head_sql = str(stream_head)
        self._stream_head_arity = len(stream_head.positiontup or ())

    @classmethod
    async def create(cls, connection: AsyncConnection) -> _DriverThreadSession | CoreWriteSession:
        """The session of the writer's connection: on aiosqlite's thread where possible."""
        raw = await connection.get_raw_connection()
        driver = raw.driver_connection
        queue = _driver_queue(driver)
        if queue is None:
            return CoreWriteSession(connection)
        return cls(driver, queue, connection.dialect)

    def submit(self, job: Callable[[], None]) -> None:
        self._queue.put_nowait((None, job))

    def load_now(self, streams: Sequence[str]) -> tuple[Head, dict[str, StreamHead]]:
        db: sqlite3.Connection = self._driver._conn
        head_sql, stream_sql, arity = self._head_sql, self._stream_head_sql, self._stream_head_arity
        try:
            # Plain SELECTs: the driver opens no transaction for them.
            head = to_head(db.execute(head_sql).fetchone())
            found = {
                s: to_stream_head(db.execute(stream_sql, (s,) * arity).fetchone()) for s in streams
            }
        except sqlite3.Error as exc:
            # As SQLAlchemy's own execution would: IntegrityError, OperationalError, ...
            raise DBAPIError.instance(head_sql, None, exc, sqlite3.Error) from exc
        return head, found

    def commit_now(self, rows: Sequence[Row]) -> None:
        db: sqlite3.Connection = self._driver._conn
        try:
            # The driver BEGINs before it. Plain tuples: sqlite3 binds a tuple subclass
            # (StoredEvent) through the generic sequence protocol, which costs more per
            # row than copying it.
            db.executemany(self._insert_sql, map(tuple, rows))
            db.commit()
        except sqlite3.Error as exc:
            # A failed row leaves the earlier ones in the open transaction.
            with contextlib.suppress(sqlite3.Error):
                if db.in_transaction:
                    db.rollback()
            raise DBAPIError.instance(self._insert_sql, None, exc, sqlite3.Error) from exc


Migrate = Callable[[Connection], None]
"""Upgrades the schema on a synchronous connection, inside the transaction it is given (the
caller's migrations: ``migrations.upgrade_to_head`` for the executive)."""


def _migrate(path: Path, busy_timeout_ms: int, migrate: Migrate) -> None:
    """Upgrade the database file to the head revision (synchronously, in a thread)."""
    engine = create_engine(f"sqlite:///{path}", poolclass=pool.NullPool)
    _install_pragmas(engine, busy_timeout_ms, explicit_begin=True)
    try:
        with translate_errors("schema migration"), engine.begin() as connection:
            migrate(connection)
    finally:
        engine.dispose()


class SQLiteRecorder(SQLRecorder):
    """The event store on one SQLite file. Create it with :func:`open_sqlite`."""

    def __init__(
        self,
        path: Path,
        write_engine: AsyncEngine,
        read_engine: AsyncEngine,
        *,
        read_pool_size: int,
        **kwargs: Any,
    ) -> None:
        super().__init__(write_engine, read_engine, **kwargs)
        self.path = path
        self._read_pool_size = read_pool_size

    async def _fetch_page(self, connection: AsyncConnection, query: Select[Any]) -> list[Any]:
        # Straight from the driver, one call on its connection's thread, the rows as the
        # sqlite3 module makes them: at a million events SQLAlchemy's Row per event costs
        # more than SQLite's own work.
        raw = await connection.get_raw_connection()
        driver = _direct_driver(raw.driver_connection)
        if driver is None:
            return await super()._fetch_page(connection, query)
        compiled = query.compile(
            dialect=connection.dialect, compile_kwargs={"render_postcompile": True}
        )
        sql = str(compiled)
        params = tuple(compiled.params[name] for name in compiled.positiontup or ())
        try:
            rows = list(await driver.execute_fetchall(sql, params))
        except sqlite3.Error as exc:
            raise DBAPIError.instance(sql, params, exc, sqlite3.Error) from exc
        if rows and type(rows[0]) is not tuple:  # a row_factory was set on the connection
            rows = [tuple(row) for row in rows]
        return rows  # type: ignore[return-value]

    async def pragmas(self) -> dict[str, Any]:
        """Report the PRAGMAs in force on the writer's connection and on every read one.

        Returns:
            ``{"writer": {...}, "readers": [{...}, ...]}``, each mapping
            ``journal_mode``, ``synchronous`` (2 is FULL) and ``busy_timeout`` (ms) to
            its value; one reader entry per connection of the read pool.
        """

        async def query(connection: AsyncConnection) -> dict[str, Any]:
            values: dict[str, Any] = {}
            for name in _PRAGMA_NAMES:
                result = await connection.exec_driver_sql(f"PRAGMA {name}")
                values[name] = result.scalar_one()
            await connection.rollback()  # End the transaction the first statement began.
            return values

        async def reader(held: asyncio.Barrier) -> dict[str, Any]:
            async with self._read_engine.connect() as connection:
                values = await query(connection)
                # Keep this connection until every reader has one: all differ.
                await held.wait()
                return values

        with translate_errors("pragma query"):
            writer = await self._writer.call(query)
            held = asyncio.Barrier(self._read_pool_size)
            readers = await asyncio.gather(*(reader(held) for _ in range(self._read_pool_size)))
        return {"writer": writer, "readers": list(readers)}


async def open_sqlite(
    path: str | Path,
    *,
    migrate: Migrate,
    busy_timeout: float = 5.0,
    read_pool_size: int = 4,
    max_batch_requests: int = 1000,
    max_batch_events: int = 10_000,
    subscriber_buffer: int = 10_000,
    head_file: str | Path | None = None,
) -> SQLiteRecorder:
    """Open (creating if needed) an event store in a SQLite file.

    Upgrades the schema with ``migrate``, then starts the writer.

    Args:
        path: The database file. Its directory must exist.
        migrate: Upgrades the schema to the caller's head, on a synchronous connection in
            the transaction it is given (``migrations.upgrade_to_head``).
        busy_timeout: Seconds a connection waits for a lock before failing.
        read_pool_size: Connections kept for concurrent reads.
        max_batch_requests: At most this many appends per transaction.
        max_batch_events: Close a batch once it holds this many events.
        subscriber_buffer: Live events buffered per subscription.
        head_file: Keep the log's head (last seq and hash) in this small JSON file,
            replaced atomically after every commit, for :func:`eventstore.verify`'s
            ``expect_head``; best kept where whoever could edit the database cannot.
            If it exists on opening, the log must still contain that head.

    Returns:
        The open store; close it with ``await store.close()`` or ``async with``.

    Raises:
        SchemaTooNewError: The file was migrated by a newer version of the executive.
        HeadMismatchError: The log no longer contains the head in ``head_file``.
        StorageError: The file cannot be opened or migrated.
    """
    path = await asyncio.to_thread(Path(path).resolve)
    if head_file is not None:
        head_file = await asyncio.to_thread(Path(head_file).resolve)
    busy_timeout_ms = int(busy_timeout * 1000)
    await asyncio.to_thread(_migrate, path, busy_timeout_ms, migrate)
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
        read_pool_size=read_pool_size,
        max_batch_requests=max_batch_requests,
        max_batch_events=max_batch_events,
        subscriber_buffer=subscriber_buffer,
        session=_DriverThreadSession.create,
        head_file=head_file,
    )
    try:
        await store.start()
    except BaseException:
        await store.close()
        raise
    return store
