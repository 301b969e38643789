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

The writer's batch goes straight to the aiosqlite connection underneath SQLAlchemy:
INSERT and COMMIT run as one function on the connection's thread, one round trip per
batch, where SQLAlchemy's cursor adapter would take four (create, execute, close,
commit). At group-commit rates these hops, not SQLite, limit throughput. The SQL is
still compiled by SQLAlchemy Core, and driver errors are wrapped in SQLAlchemy's
exception types, so the store translates them as usual.
"""

from __future__ import annotations

import asyncio
import contextlib
import sqlite3
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any, TypeVar

import aiosqlite
from sqlalchemy import Connection, create_engine, event, pool
from sqlalchemy.engine.interfaces import DBAPIConnection
from sqlalchemy.exc import DBAPIError
from sqlalchemy.ext.asyncio import AsyncConnection, AsyncEngine, create_async_engine
from sqlalchemy.pool import ConnectionPoolEntry

from ._sql import translate_errors
from .chain import Head
from .migrate import upgrade_to_head
from .session import (
    AfterCommit,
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

T = TypeVar("T")

# aiosqlite runs every call as a function on its connection's thread; its private
# ``_execute`` lets us send our own function (INSERT + COMMIT) as one call. It has been
# there since aiosqlite's first release; without it we fall back to the public calls.
_HAS_EXECUTE = callable(getattr(aiosqlite.Connection, "_execute", None))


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


def _first(rows: Iterable[Any]) -> Any:
    return next(iter(rows), None)


class _AiosqliteWriteSession:
    """A :class:`~eventstore.session.WriteSession` on the aiosqlite connection itself."""

    def __init__(self, driver: aiosqlite.Connection, dialect: Any) -> None:
        self._driver = driver
        self._insert_sql, positional = compile_insert(dialect)
        assert positional  # qmark
        self._head_sql = str(head_query().compile(dialect=dialect))
        stream_head = stream_head_query().compile(dialect=dialect)
        self._stream_head_sql = str(stream_head)
        self._stream_head_arity = len(stream_head.positiontup or ())

    @classmethod
    async def create(cls, connection: AsyncConnection) -> _AiosqliteWriteSession:
        raw = await connection.get_raw_connection()
        return cls(raw.driver_connection, connection.dialect)

    async def load(self, streams: Sequence[str]) -> tuple[Head, dict[str, StreamHead]]:
        head_sql, stream_sql = self._head_sql, self._stream_head_sql
        arity = self._stream_head_arity
        if not _HAS_EXECUTE:
            driver = self._driver
            try:
                head = to_head(_first(await driver.execute_fetchall(head_sql)))
                found = {
                    s: to_stream_head(
                        _first(await driver.execute_fetchall(stream_sql, (s,) * arity))
                    )
                    for s in streams
                }
            except sqlite3.Error as exc:
                raise DBAPIError.instance(head_sql, None, exc, sqlite3.Error) from exc
            return head, found

        def work(db: sqlite3.Connection) -> tuple[Head, dict[str, StreamHead]]:
            # Plain SELECTs: the driver opens no transaction for them.
            head = to_head(db.execute(head_sql).fetchone())
            found = {
                s: to_stream_head(db.execute(stream_sql, (s,) * arity).fetchone()) for s in streams
            }
            return head, found

        return await self._run(work, head_sql)

    async def commit(self, rows: list[Row], after_commit: AfterCommit | None) -> None:
        sql = self._insert_sql
        if not _HAS_EXECUTE:
            await self._commit_with_public_calls(rows, after_commit)
            return
        driver = self._driver

        def work() -> None:
            db = driver._conn
            try:
                db.executemany(sql, rows)  # The driver BEGINs before it.
                db.commit()
            except BaseException:
                # A failed row leaves the earlier ones in the open transaction. Should
                # the rollback fail too, the writer replaces the connection anyway.
                with contextlib.suppress(sqlite3.Error):
                    if db.in_transaction:
                        db.rollback()
                raise
            if after_commit is not None:
                after_commit()

        try:
            await driver._execute(work)
        except sqlite3.Error as exc:
            raise DBAPIError.instance(sql, None, exc, sqlite3.Error) from exc

    async def _commit_with_public_calls(
        self, rows: list[Row], after_commit: AfterCommit | None
    ) -> None:
        driver, sql = self._driver, self._insert_sql
        try:
            await driver.executemany(sql, rows)
            await driver.commit()
        except sqlite3.Error as exc:
            with contextlib.suppress(sqlite3.Error):
                if driver.in_transaction:
                    await driver.rollback()
            raise DBAPIError.instance(sql, None, exc, sqlite3.Error) from exc
        if after_commit is not None:
            await asyncio.to_thread(after_commit)

    async def _run(self, work: Callable[[sqlite3.Connection], T], sql: str) -> T:
        driver = self._driver
        try:
            return await driver._execute(lambda: work(driver._conn))
        except sqlite3.Error as exc:
            # As SQLAlchemy's own execution would: IntegrityError, OperationalError, ...
            raise DBAPIError.instance(sql, None, exc, sqlite3.Error) from exc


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
    busy_timeout: float = 5.0,
    read_pool_size: int = 4,
    max_batch_requests: int = 1000,
    max_batch_events: int = 10_000,
    subscriber_buffer: int = 10_000,
    head_file: str | Path | None = None,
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
        read_pool_size=read_pool_size,
        max_batch_requests=max_batch_requests,
        max_batch_events=max_batch_events,
        subscriber_buffer=subscriber_buffer,
        session=_AiosqliteWriteSession.create,
        head_file=head_file,
    )
    try:
        await store.start()
    except BaseException:
        await store.close()
        raise
    return store
