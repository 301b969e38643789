"""A :class:`~eventstore.recorder.Recorder` on SQLAlchemy async Core, for any backend.

Backend modules (``eventstore.sqlite``; later ``eventstore.postgres``) create the
engines with their connection settings, migrate the schema, and construct a subclass of
:class:`SQLRecorder`. Everything here is plain SQLAlchemy Core on the backend-neutral
tables of :mod:`eventstore.schema`.

Writes go through one :class:`~eventstore.writer.GroupCommitWriter` on a dedicated
connection; reads use a separate engine (a pool of connections), each read a single
statement, so readers never wait for the writer (WAL on SQLite, MVCC on PostgreSQL).
"""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator, Awaitable, Callable, Collection, Sequence
from functools import partial
from pathlib import Path
from types import TracebackType
from typing import Any, ClassVar, Self

from sqlalchemy import Connection, Select, func, select
from sqlalchemy.ext.asyncio import AsyncConnection, AsyncEngine

from ._sql import translate_errors
from .audit import (
    VerifyReport,
    read_head_file,
    verify,
    write_head_file,
    write_head_file_quietly,
)
from .chain import Head
from .recorder import (
    ANY_VERSION,
    HeadMismatchError,
    NewEvent,
    ScannedEvent,
    StorageError,
    StoreClosedError,
    StoredEvent,
)
from .schema import events
from .session import (
    CoreWriteSession,
    Row,
    WriteSessionFactory,
    compile_insert,
    head_query,
    insert_parameters,
    to_head,
)
from .subscriptions import SubscriptionHub
from .writer import GroupCommitWriter, WriterStats

__all__ = ["Migrate", "SQLRecorder"]

Migrate = Callable[[Connection], None]
"""Upgrades the schema on a synchronous connection, inside the transaction it is given (the
caller's migrations: ``migrations.upgrade_to_head`` for the executive)."""

_COLUMNS = (
    events.c.seq,
    events.c.stream,
    events.c.version,
    events.c.type,
    events.c.data,
    events.c.recorded_at,
    events.c.hash,
)


class SQLRecorder:
    """The event store on a write engine and a read engine.

    Construct through a backend's ``open_*`` function, which also migrates the schema
    and calls :meth:`start`.

    Args:
        write_engine: Engine of the writer's single connection.
        read_engine: Engine for reads; may be the same engine as ``write_engine`` if its
            pool has room for the writer's connection and the readers.
        max_batch_requests: At most this many appends per transaction.
        max_batch_events: Close a batch once it holds this many events.
        subscriber_buffer: Live events buffered per subscription before it falls back
            to reading the table.
        session: Makes the writer's :class:`~eventstore.session.WriteSession`;
            backends may pass a faster one for their driver.
        head_file: Keep the log's head in this file, rewritten after every commit;
            on :meth:`start`, refuse a log that no longer contains the head found
            there (:class:`~eventstore.recorder.HeadMismatchError`).
    """

    append_lock: ClassVar[str | None] = None
    """SQL that serialises appends across writers, first in every transaction that appends
    (None where the store is the only writer)."""

    def __init__(
        self,
        write_engine: AsyncEngine,
        read_engine: AsyncEngine,
        *,
        max_batch_requests: int = 1000,
        max_batch_events: int = 10_000,
        subscriber_buffer: int = 10_000,
        session: WriteSessionFactory = CoreWriteSession.create,
        head_file: Path | None = None,
    ) -> None:
        self._write_engine = write_engine
        self._read_engine = read_engine
        self._hub = SubscriptionHub(self._read_for_subscription, buffer_capacity=subscriber_buffer)
        self._writer = GroupCommitWriter(
            write_engine,
            self._hub,
            max_batch_requests=max_batch_requests,
            max_batch_events=max_batch_events,
            session=session,
            on_commit=None if head_file is None else partial(write_head_file_quietly, head_file),
        )
        self._head_file = head_file
        self._closed = False
        self._close_lock = asyncio.Lock()
        self._reads_in_flight = 0
        self._reads_idle = asyncio.Event()
        self._reads_idle.set()

    async def start(self) -> None:
        """Start the writer (called once by the backend's ``open_*`` function).

        Raises:
            HeadMismatchError: The log does not contain the head in ``head_file``.
            StorageError: The database failed.
        """
        if self._head_file is not None:
            await self._check_head_file(self._head_file)
        await self._writer.start()

    async def _check_head_file(self, path: Path) -> None:
        current = await self.head()
        try:
            remembered = await asyncio.to_thread(read_head_file, path)
        except FileNotFoundError:
            try:
                await asyncio.to_thread(write_head_file, path, current)
            except OSError as exc:
                raise StorageError(f"cannot write the head file {path}: {exc}") from exc
            return
        except (OSError, ValueError) as exc:
            raise HeadMismatchError(str(path), f"unreadable: {exc}") from exc
        if remembered.seq == 0:
            return
        if remembered.seq > current.seq:
            raise HeadMismatchError(
                str(path),
                f"the log ends at seq {current.seq}, before the remembered head at seq "
                f"{remembered.seq}: its tail was cut off",
            )
        rows = await self._read(select(events.c.hash).where(events.c.seq == remembered.seq))
        if not rows or rows[0][0] != remembered.hash:
            raise HeadMismatchError(
                str(path),
                f"event {remembered.seq} of the log has another hash than the remembered "
                f"head: the log was rewritten",
            )

    async def head(self) -> Head:
        """Return the seq and hash of the last committed event (``Head(0, GENESIS)``)."""
        rows = await self._read(head_query())
        return to_head(rows[0] if rows else None)

    async def verify(self, *, expect_head: Head | None = None) -> VerifyReport:
        """Check the log's hash chains; see :func:`eventstore.audit.verify`."""
        return await verify(self, expect_head=expect_head)

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has been called."""
        return self._closed

    @property
    def stats(self) -> WriterStats:
        """The writer's counters (batches, requests, events, conflicts)."""
        return self._writer.stats

    async def append(
        self, stream: str, events: Sequence[NewEvent], expected_version: int
    ) -> list[StoredEvent]:
        """Append events to a stream atomically; see :meth:`Recorder.append`."""
        if not isinstance(stream, str) or not stream:
            raise ValueError("stream must be a non-empty string")
        if not isinstance(expected_version, int) or expected_version < ANY_VERSION:
            raise ValueError(f"invalid expected_version {expected_version!r}")
        # A tuple: the caller may not mutate the batch while it waits in the queue.
        batch = tuple(events)
        for event in batch:
            if not isinstance(event.data, bytes) or not isinstance(event.type, str):
                raise TypeError(
                    f"event type and data must be str and bytes, not "
                    f"{type(event.type).__name__} and {type(event.data).__name__}"
                )
        if self._closed:
            raise StoreClosedError("the event store is closed")
        # Names that are not valid Unicode (lone surrogates) are refused by the writer,
        # which encodes them anyway to hash them.
        return await self._writer.append(stream, batch, expected_version)

    async def read_stream(self, stream: str, *, from_version: int = 1) -> list[StoredEvent]:
        """Return a stream's events from ``from_version`` on, in version order."""
        query = (
            select(*_COLUMNS)
            .where(events.c.stream == stream, events.c.version >= from_version)
            .order_by(events.c.version)
        )
        return await self._read_events(query)

    async def read_all(self, *, after_seq: int = 0, limit: int | None = None) -> list[StoredEvent]:
        """Return events with ``seq > after_seq`` in seq order, at most ``limit``."""
        if limit is not None and limit < 0:
            raise ValueError("limit must be >= 0")
        query = select(*_COLUMNS).where(events.c.seq > after_seq).order_by(events.c.seq)
        if limit is not None:
            query = query.limit(limit)
        return await self._read_events(query)

    async def scan(
        self,
        *,
        after_seq: int = 0,
        types: Collection[str] | None = None,
        page_size: int = 10_000,
    ) -> AsyncIterator[list[ScannedEvent]]:
        """Yield the events after ``after_seq`` in pages of plain tuples; see
        :meth:`Recorder.scan`.

        Raises:
            StoreClosedError: The store is closed (also between pages).
            StorageError: The database failed a read.
        """
        columns = (events.c.seq, events.c.stream, events.c.version, events.c.type, events.c.data)
        async for page in self._scan(columns, after_seq, types, page_size):
            yield page

    async def scan_rows(
        self, *, after_seq: int = 0, page_size: int = 10_000
    ) -> AsyncIterator[list[Row]]:
        """Yield the events after ``after_seq`` in pages of rows as stored; see
        :meth:`Recorder.scan_rows`.

        Raises:
            StoreClosedError: The store is closed (also between pages).
            StorageError: The database failed a read.
        """
        async for page in self._scan(tuple(events.c), after_seq, None, page_size):
            yield page

    async def _scan(
        self,
        columns: tuple[Any, ...],
        after_seq: int,
        types: Collection[str] | None,
        page_size: int,
    ) -> AsyncIterator[list[Any]]:
        if page_size < 1:
            raise ValueError("page_size must be >= 1")
        wanted = None if types is None else sorted(set(types))
        if wanted == []:
            return
        while True:
            query = select(*columns).where(events.c.seq > after_seq)
            if wanted is not None:
                query = query.where(events.c.type.in_(wanted))
            page = await self._read(query.order_by(events.c.seq).limit(page_size), self._fetch_page)
            if page:
                yield page
            if len(page) < page_size:
                return
            after_seq = page[-1][0]

    async def restore(self, pages: AsyncIterator[Sequence[Row]]) -> int:
        """Insert events exactly as another log stores them (seq, time and hash too) into
        this empty log, all in one transaction: a copy of that log.

        Args:
            pages: The rows, in seq order from seq 1 (as :meth:`scan_rows` yields them).

        Returns:
            How many events were inserted.

        Raises:
            ValueError: This log is not empty (nothing was written).
            StoreClosedError: The store is closed.
            StorageError: The database failed (nothing was written).
        """
        if self._closed:
            raise StoreClosedError("the event store is closed")

        async def insert_all(connection: AsyncConnection) -> int:
            sql, positional = compile_insert(connection.dialect)
            count = 0
            async with connection.begin():
                if self.append_lock is not None:
                    await connection.exec_driver_sql(self.append_lock)
                if (await connection.execute(head_query())).first() is not None:
                    raise ValueError("the log to copy into is not empty")
                async for page in pages:
                    if page:
                        await connection.exec_driver_sql(sql, insert_parameters(page, positional))
                        count += len(page)
            return count

        with translate_errors("restore"):
            count = await self._writer.call(insert_all, writes=True)
        self._hub.committed_elsewhere()  # Subscriptions find the events in the table.
        return count

    async def subscribe(self, *, after_seq: int = 0) -> AsyncIterator[StoredEvent]:
        """Yield every committed event after ``after_seq``; see :meth:`Recorder.subscribe`.

        Raises:
            StoreClosedError: The store was already closed when iteration began.
        """
        if self._closed:
            raise StoreClosedError("the event store is closed")
        async for event in self._hub.subscribe(after_seq):
            yield event

    def end_subscriptions(self) -> None:
        """End every subscription, and later ones at once; see
        :meth:`Recorder.end_subscriptions`."""
        self._hub.close()

    async def stream_version(self, stream: str) -> int:
        """Return the stream's version (0 if it does not exist)."""
        query = select(func.coalesce(func.max(events.c.version), 0)).where(
            events.c.stream == stream
        )
        return int(await self._read_scalar(query))

    async def list_streams(self) -> list[tuple[str, int]]:
        """Return ``(stream, version)`` of every stream, ordered by stream name."""
        query = (
            select(events.c.stream, func.max(events.c.version))
            .group_by(events.c.stream)
            .order_by(events.c.stream)
        )
        rows = await self._read(query)
        return [(stream, int(version)) for stream, version in rows]

    async def head_seq(self) -> int:
        """Return the last committed seq (0 if the store is empty)."""
        return int(await self._read_scalar(select(func.coalesce(func.max(events.c.seq), 0))))

    async def close(self) -> None:
        """Commit what is queued, stop the writer, end subscriptions, dispose engines.

        Idempotent. Appends and reads after close raise :class:`StoreClosedError`.
        """
        async with self._close_lock:
            if self._closed:
                return
            self._closed = True
            try:
                await self._writer.stop()
            finally:
                self._hub.close()
                # Reads already running finish on their connections before disposal.
                await self._reads_idle.wait()
                await self._write_engine.dispose()
                if self._read_engine is not self._write_engine:
                    await self._read_engine.dispose()

    async def __aenter__(self) -> Self:
        return self

    async def __aexit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        await self.close()

    async def _fetch_page(self, connection: AsyncConnection, query: Select[Any]) -> list[Any]:
        """The rows of a :meth:`scan` page as tuples; backends may fetch them faster."""
        return [tuple(row) for row in await connection.execute(query)]  # type: ignore[misc]

    async def _read(
        self,
        query: Select[Any],
        fetch: Callable[[AsyncConnection, Select[Any]], Awaitable[list[Any]]] | None = None,
    ) -> list[Any]:
        if self._closed:
            raise StoreClosedError("the event store is closed")
        self._reads_in_flight += 1
        self._reads_idle.clear()
        try:
            with translate_errors("read"):
                async with self._read_engine.connect() as connection:
                    if fetch is not None:
                        return await fetch(connection, query)
                    return [tuple(row) for row in await connection.execute(query)]
        finally:
            self._reads_in_flight -= 1
            if not self._reads_in_flight:
                self._reads_idle.set()

    async def _read_scalar(self, query: Select[Any]) -> Any:
        return (await self._read(query))[0][0]

    async def _read_events(self, query: Select[Any]) -> list[StoredEvent]:
        # The columns are StoredEvent's fields in order; tuple.__new__ is StoredEvent's
        # own without its keyword handling.
        new = tuple.__new__
        return [new(StoredEvent, row) for row in await self._read(query)]

    async def _read_for_subscription(self, after_seq: int, limit: int) -> list[StoredEvent]:
        # A subscription that reads while the store closes just ends (it sees the
        # hub closed next), rather than failing with StoreClosedError.
        if self._closed:
            return []
        return await self.read_all(after_seq=after_seq, limit=limit)
