"""The PostgreSQL backend: asyncpg engines, the append lock and :func:`open_postgres`.

This is the only module that knows it is talking to PostgreSQL. The schema is the same,
created and upgraded by the same Alembic migrations as on SQLite.

**Global order without gaps.** A ``seq`` taken from a sequence (or ``max(seq) + 1``)
under concurrent inserts is the known trap: a transaction that took 11 may commit before
the one that took 10, so a reader following the log sees 11, moves on, and never sees
10; a rolled-back insert leaves a hole. Here every append transaction starts with
``LOCK TABLE events IN EXCLUSIVE MODE`` (as the ``eventsourcing`` library does): the
mode conflicts with itself and with the ROW EXCLUSIVE lock of every INSERT, but not with
the ACCESS SHARE of a SELECT, so appends to the log are serialised across connections,
processes and machines while readers never wait. The head (last seq and hash) is read
*after* the lock is granted, in a statement of its own: under READ COMMITTED each
statement takes a new snapshot, so that read sees every append committed before ours,
and a statement that both locked and read would have taken its snapshot before waiting
for the lock. PostgreSQL makes a transaction visible before it releases its locks, so
seq N is visible to every snapshot that can see N + 1: a reader of ``seq > last`` never
skips an event that commits late, nothing rolled back leaves a hole, and the hash chain
stays linear because each batch links to the head read under the lock.

**Several writers.** The writer's session is a
:class:`~eventstore.session.SharedWriteSession`: it learns the head under the lock at
every batch and the writer drops its caches when another writer moved it. Each commit
also sends ``NOTIFY`` (delivered only once committed, in commit order); every store
listens, and has its subscriptions read from the table what other writers committed.

**The hot path** goes straight to the asyncpg connection under SQLAlchemy's
(``driver_connection``): ``BEGIN`` and the lock in one round trip, the head, the
executemany of the INSERT that SQLAlchemy Core compiles for asyncpg, then the NOTIFY
and ``COMMIT`` in one more; through SQLAlchemy's adapter each of these costs more.
With ``synchronous_commit`` on (PostgreSQL's default) a commit returns once its WAL is
flushed, which is what lets ``append`` promise durability.
"""

from __future__ import annotations

import asyncio
import contextlib
import secrets
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, Final

import asyncpg
from sqlalchemy import URL, Select, make_url, pool, text
from sqlalchemy.engine import Connection
from sqlalchemy.ext.asyncio import AsyncConnection, AsyncEngine, create_async_engine

from . import postgres_lease
from ._sql import copy_error, translate_errors
from .chain import Head
from .postgres_lease import FencedError, Lease
from .recorder import StorageError, StoreClosedError
from .session import (
    AfterCommit,
    Row,
    StreamHead,
    compile_insert,
    head_query,
    to_head,
    to_stream_head,
)
from .sql import Migrate, SQLRecorder

__all__ = ["CHANNEL", "PostgresRecorder", "is_postgres_url", "open_postgres", "postgres_url"]

CHANNEL: Final = "eventstore_events"
"""The NOTIFY channel of commits; the payload is ``TOKEN:SEQ`` of the committing store."""

_APPEND_LOCK: Final = "LOCK TABLE events IN EXCLUSIVE MODE"
_BEGIN_AND_LOCK: Final = "BEGIN; " + _APPEND_LOCK
# The last event of each stream named in $1, one index probe each (absent streams: no row).
# One round trip for a whole batch's streams: after another writer moved the head, the
# writer must learn every stream of its batch again.
_STREAM_HEADS: Final = (
    "SELECT s.stream, last.version, last.hash FROM unnest($1::varchar[]) AS s(stream)"
    " CROSS JOIN LATERAL (SELECT version, hash FROM events WHERE events.stream = s.stream"
    " ORDER BY version DESC LIMIT 1) AS last"
)
# Upgraders of one database wait for each other (two executives starting at once).
_MIGRATION_LOCK_KEY: Final = 0x65_76_65_6E_74_73  # "events"


def is_postgres_url(location: str | Path) -> bool:
    """Whether ``location`` names a PostgreSQL database rather than a SQLite file."""
    return isinstance(location, str) and location.split(":", 1)[0].split("+", 1)[0] in (
        "postgresql",
        "postgres",
    )


def postgres_url(location: str | URL) -> URL:
    """The SQLAlchemy URL of a PostgreSQL database, on the asyncpg driver.

    Accepts ``postgresql+asyncpg://``, ``postgresql://`` and ``postgres://`` URLs.

    Raises:
        ValueError: ``location`` is not a PostgreSQL URL.
    """
    if isinstance(location, str) and location.startswith("postgres://"):
        location = "postgresql://" + location.removeprefix("postgres://")
    url = make_url(location)
    if url.get_backend_name() != "postgresql":
        raise ValueError(f"not a PostgreSQL URL: {url.render_as_string()}")
    if url.database is None:
        raise ValueError(f"the URL names no database: {url.render_as_string()}")
    return url.set(drivername="postgresql+asyncpg")


class _Fence:
    """The lease a store's appends are checked against (see eventstore.postgres_lease)."""

    def __init__(self) -> None:
        self.lease: Lease | None = None
        self.lost: FencedError | None = None
        self.on_lost: Callable[[FencedError], None] | None = None

    def lose(self, error: FencedError) -> None:
        if self.lost is None:
            self.lost = error
            if self.on_lost is not None:
                self.on_lost(error)


class _AsyncpgWriteSession:
    """The writer's :class:`~eventstore.session.SharedWriteSession`, on the asyncpg
    connection under the writer's SQLAlchemy connection."""

    def __init__(self, driver: Any, dialect: Any, token: str, fence: _Fence) -> None:
        self._db = driver  # asyncpg.Connection
        self._token = token
        self._fence = fence
        self._fence_sql = postgres_lease.fence_query()
        self._insert_sql, positional = compile_insert(dialect)
        assert positional  # numeric_dollar: $1 .. $7 in ROW_KEYS order
        self._head_sql = str(head_query().compile(dialect=dialect))

    async def lock(self) -> Head:
        fence = self._fence
        if fence.lost is not None:
            raise copy_error(fence.lost)
        lease = fence.lease
        db = self._db
        await db.execute(_BEGIN_AND_LOCK)
        try:
            if lease is None:
                return to_head(await db.fetchrow(self._head_sql))
            # Fenced: the lease's epoch is read under the same lock as the head, in the
            # transaction that appends.
            seq, digest, epoch = await db.fetchrow(self._fence_sql, lease.name)
            if epoch != lease.epoch:
                fence.lose(FencedError(lease.name, lease.epoch, epoch or 0))
                assert fence.lost is not None
                raise copy_error(fence.lost)
            return to_head(None if seq is None else (seq, digest))
        except BaseException:
            await self._abort()
            raise

    async def load(self, streams: Sequence[str]) -> tuple[Head, dict[str, StreamHead]]:
        # Inside the transaction lock() began (the writer loads only after locking).
        db = self._db
        try:
            head = to_head(await db.fetchrow(self._head_sql))
            rows = await db.fetch(_STREAM_HEADS, list(streams)) if streams else []
        except BaseException:
            await self._abort()
            raise
        found = dict.fromkeys(streams, to_stream_head(None))
        found.update((stream, (version, digest)) for stream, version, digest in rows)
        return head, found

    async def commit(self, rows: Sequence[Row], after_commit: AfterCommit | None) -> None:
        db = self._db
        try:
            await db.executemany(self._insert_sql, rows)
            # Payload and channel are ours (hex and an int): nothing to quote.
            await db.execute(f"NOTIFY {CHANNEL}, '{self._token}:{rows[-1][0]}'; COMMIT")
        except BaseException:
            await self._abort()
            raise
        if after_commit is not None:
            await asyncio.to_thread(after_commit)

    async def rollback(self) -> None:
        await self._db.execute("ROLLBACK")

    async def _abort(self) -> None:
        # The writer also invalidates the connection after a failure; rolling back here
        # releases the lock at once when the connection is still alive.
        with contextlib.suppress(Exception):
            if not self._db.is_closed() and self._db.is_in_transaction():
                await self._db.execute("ROLLBACK")


class PostgresRecorder(SQLRecorder):
    """The event store on a PostgreSQL database. Create it with :func:`open_postgres`."""

    append_lock = _APPEND_LOCK

    def __init__(
        self,
        url: URL,
        write_engine: AsyncEngine,
        read_engine: AsyncEngine,
        listen_engine: AsyncEngine,
        **kwargs: Any,
    ) -> None:
        self._token = secrets.token_hex(8)
        self._fence = _Fence()
        super().__init__(write_engine, read_engine, session=self._make_session, **kwargs)
        self.url = url
        self._listen_engine = listen_engine
        self._listen_connection: AsyncConnection | None = None

    async def _make_session(self, connection: AsyncConnection) -> _AsyncpgWriteSession:
        raw = await connection.get_raw_connection()
        return _AsyncpgWriteSession(
            raw.driver_connection, connection.dialect, self._token, self._fence
        )

    # --- leases (eventstore.postgres_lease) ---------------------------------------------

    async def acquire_lease(self, name: str, owner: str, ttl: float) -> Lease:
        """Take the lease ``name`` for ``owner`` for ``ttl`` seconds, if it is free or
        expired (a takeover raises its epoch); see :func:`postgres_lease.acquire`.

        Raises:
            LeaseHeldError: Another owner holds it.
            StorageError: The database failed.
        """

        async def take(connection: AsyncConnection) -> Lease:
            raw = await connection.get_raw_connection()
            return await postgres_lease.acquire(raw.driver_connection, name, owner, _us(ttl))

        with _driver_errors("acquire a lease"):
            return await self._writer.call(take)

    async def renew_lease(self, lease: Lease, ttl: float) -> Lease:
        """Extend the lease ``ttl`` seconds from now.

        Raises:
            FencedError: It was taken over; if this store is fenced with it, the store
                refuses appends from now on.
            StorageError: The database failed (the lease may still expire: retry).
        """
        try:
            return await self._on_read_connection(postgres_lease.renew, lease, _us(ttl))
        except FencedError as exc:
            if self._fence.lease is not None and self._fence.lease.epoch == lease.epoch:
                self._fence.lose(exc)
            raise

    async def release_lease(self, lease: Lease) -> None:
        """Let the lease expire now, so that a standby takes it at once."""
        await self._on_read_connection(postgres_lease.release, lease)

    async def lease(self, name: str) -> Lease | None:
        """The lease ``name`` as the database has it (None if nobody ever took it)."""
        return await self._on_read_connection(postgres_lease.read, name)  # type: ignore[no-any-return]

    def fence(self, lease: Lease, *, on_lost: Callable[[FencedError], None] | None = None) -> None:
        """Check every later append against ``lease``'s epoch, inside its transaction: once
        the lease is taken over, appends are refused with :class:`FencedError` and
        ``on_lost`` is called (once, on the event loop)."""
        self._fence.lease = lease
        self._fence.lost = None
        self._fence.on_lost = on_lost

    @property
    def fenced_out(self) -> FencedError | None:
        """Why appends are refused, once the fencing lease was taken over."""
        return self._fence.lost

    async def _on_read_connection(self, function: Any, *args: Any) -> Any:
        if self.closed:
            raise StoreClosedError("the event store is closed")
        with _driver_errors("lease"):
            async with self._read_engine.connect() as connection:
                raw = await connection.get_raw_connection()
                return await function(raw.driver_connection, *args)

    async def start(self) -> None:
        """Listen for other writers' commits, then start the writer.

        Raises:
            HeadMismatchError: The log does not contain the head in ``head_file``.
            StorageError: The database failed.
        """
        with translate_errors("listen for commits"):
            self._listen_connection = await self._listen_engine.connect()
            raw = await self._listen_connection.get_raw_connection()
            await raw.driver_connection.add_listener(CHANNEL, self._on_notify)
        await super().start()

    def _on_notify(self, connection: Any, pid: int, channel: str, payload: str) -> None:
        # Our own commits are published by our writer; others' only reach the table.
        if not payload.startswith(self._token + ":"):
            self._hub.committed_elsewhere()

    async def close(self) -> None:
        """Commit what is queued, stop the writer and the listener, dispose engines."""
        try:
            await super().close()
        finally:
            connection, self._listen_connection = self._listen_connection, None
            if connection is not None:
                with contextlib.suppress(Exception):
                    await connection.close()
            await self._listen_engine.dispose()

    async def _fetch_page(self, connection: AsyncConnection, query: Select[Any]) -> list[Any]:
        # Straight from asyncpg, its Records made tuples: SQLAlchemy's Row per event
        # costs more than the database's work when a million events are scanned.
        raw = await connection.get_raw_connection()
        compiled = query.compile(
            dialect=connection.dialect, compile_kwargs={"render_postcompile": True}
        )
        params = [compiled.params[name] for name in compiled.positiontup or ()]
        records = await raw.driver_connection.fetch(str(compiled), *params)
        return [tuple(record) for record in records]


@contextlib.contextmanager
def _driver_errors(action: str) -> Iterator[None]:
    """:func:`translate_errors` for calls straight to asyncpg (whose errors SQLAlchemy
    never saw)."""
    try:
        with translate_errors(action):
            yield
    except (asyncpg.PostgresError, asyncpg.InterfaceError, OSError) as exc:
        raise StorageError(f"{action} failed: {type(exc).__name__}: {exc}") from exc


def _us(seconds: float) -> int:
    return int(seconds * 1_000_000)


def _upgrade_locked(connection: Connection, migrate: Migrate) -> None:
    """Upgrade with ``migrate``, after any other upgrader of the database."""
    connection.execute(text("SELECT pg_advisory_xact_lock(:key)"), {"key": _MIGRATION_LOCK_KEY})
    migrate(connection)


async def _migrate(url: URL, migrate: Migrate) -> None:
    engine = create_async_engine(url, poolclass=pool.NullPool)
    try:
        with translate_errors("schema migration"):
            async with engine.begin() as connection:
                # PostgreSQL's DDL is transactional: the check and upgrade are one step.
                await connection.run_sync(_upgrade_locked, migrate)
    finally:
        await engine.dispose()


async def open_postgres(
    url: str | URL,
    *,
    migrate: Migrate,
    read_pool_size: int = 4,
    max_batch_requests: int = 1000,
    max_batch_events: int = 10_000,
    subscriber_buffer: int = 10_000,
    head_file: str | Path | None = None,
    stalled_transaction_timeout: float = 5.0,
) -> PostgresRecorder:
    """Open an event store in a PostgreSQL database (which must exist).

    Upgrades the schema with ``migrate``, then starts the writer. Several stores
    (in one process or many, on one machine or many) may append to one database.

    Args:
        url: ``postgresql+asyncpg://USER[:PASSWORD]@HOST[:PORT]/DATABASE`` (also
            ``postgresql://``); query options are passed to asyncpg.
        migrate: Upgrades the schema to the caller's head, on a synchronous connection in
            the transaction it is given (``migrations.upgrade_to_head``).
        read_pool_size: Connections kept for concurrent reads.
        max_batch_requests: At most this many appends per transaction.
        max_batch_events: Close a batch once it holds this many events.
        subscriber_buffer: Live events buffered per subscription.
        head_file: As for :func:`eventstore.open_sqlite`.
        stalled_transaction_timeout: Seconds after which the server ends a transaction
            of the writer that waits for its client (``idle_in_transaction_session_timeout``):
            a writer paused mid-append (a stopped process, a partition) would otherwise hold
            the append lock, and every other writer and a lease takeover would wait for it.

    Returns:
        The open store; close it with ``await store.close()`` or ``async with``.

    Raises:
        ValueError: ``url`` is not a PostgreSQL URL.
        SchemaTooNewError: The database was migrated by a newer version of the executive.
        HeadMismatchError: The log no longer contains the head in ``head_file``.
        StorageError: The database cannot be reached or migrated.
    """
    database = postgres_url(url)
    if head_file is not None:
        head_file = await asyncio.to_thread(Path(head_file).resolve)
    await _migrate(database, migrate)
    # The server ends a transaction its client stalls in (milliseconds).
    stalled_ms = str(int(stalled_transaction_timeout * 1000))
    write_engine = create_async_engine(
        database,
        pool_size=1,
        max_overflow=0,
        connect_args={"server_settings": {"idle_in_transaction_session_timeout": stalled_ms}},
    )
    # Reads are single statements: AUTOCOMMIT keeps no transaction open between them.
    read_engine = create_async_engine(
        database, pool_size=read_pool_size, max_overflow=0, isolation_level="AUTOCOMMIT"
    )
    listen_engine = create_async_engine(
        database, poolclass=pool.NullPool, isolation_level="AUTOCOMMIT"
    )
    store = PostgresRecorder(
        database,
        write_engine,
        read_engine,
        listen_engine,
        max_batch_requests=max_batch_requests,
        max_batch_events=max_batch_events,
        subscriber_buffer=subscriber_buffer,
        head_file=head_file,
    )
    try:
        await store.start()
    except BaseException:
        await store.close()
        raise
    return store
