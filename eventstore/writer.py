"""The group-commit writer: one task owns the write connection and batches appends.

``append`` calls enqueue a request and wait on its future. The writer takes whatever is
queued (up to a cap), checks each request's expected version against a cache of stream
versions (which accounts for the earlier requests of the same batch), inserts the events
of every accepted request with one executemany in one transaction, commits, and only
then resolves the futures and publishes the batch to subscribers. A request whose
version does not match fails alone; a failed commit fails the whole batch and drops the
caches, which are reloaded from the database by the next batch.

The writer also computes each event's hash (:mod:`eventstore.chain`) from the cached
hashes of the log's head and of each stream's last event, so tamper evidence costs one
SHA-256 digest per event and no extra query.

The writer assigns ``seq`` itself from the last committed seq, so it must be the only
writer of its database: one store per database file (or PostgreSQL database) at a time.
A second writer would not corrupt anything (the primary key and the unique
``(stream, version)`` constraint reject its rows) but its appends would fail.
"""

from __future__ import annotations

import asyncio
import contextlib
import hashlib
import time
from collections import deque
from collections.abc import Awaitable, Callable, Sequence
from dataclasses import dataclass
from functools import partial
from typing import Any, TypeVar

from sqlalchemy.exc import SQLAlchemyError
from sqlalchemy.ext.asyncio import AsyncConnection, AsyncEngine

from ._sql import copy_error, translate_errors
from .chain import HEADER, Head
from .recorder import (
    ANY_VERSION,
    ConcurrencyError,
    EventStoreError,
    NewEvent,
    StorageError,
    StoreClosedError,
    StoredEvent,
)
from .schema import from_micros
from .session import CoreWriteSession, Row, StreamHead, WriteSession, WriteSessionFactory
from .subscriptions import SubscriptionHub

__all__ = ["GroupCommitWriter", "WriterStats"]

T = TypeVar("T")


@dataclass(slots=True)
class WriterStats:
    """Counters of the writer, for benchmarks and tests.

    Attributes:
        batches: Transactions committed.
        requests: Appends answered with success.
        events: Events committed.
        conflicts: Appends rejected with :class:`ConcurrencyError`.
    """

    batches: int = 0
    requests: int = 0
    events: int = 0
    conflicts: int = 0


@dataclass(slots=True)
class _Append:
    stream: str
    events: Sequence[NewEvent]
    expected_version: int
    future: asyncio.Future[list[StoredEvent]]


@dataclass(slots=True)
class _Plan:
    # What a batch will do, decided before any row is written: the accepted requests
    # with the events they will have stored, the rejected ones with their error, the
    # rows to insert, and the head and stream heads once the batch is committed.
    accepted: list[tuple[_Append, list[StoredEvent]]]
    rejected: list[tuple[_Append, ConcurrencyError | ValueError]]
    rows: list[Row]
    head: Head
    streams: dict[str, StreamHead]


@dataclass(slots=True)
class _Call:
    # Runs on the write connection between batches (diagnostics such as PRAGMA queries).
    function: Callable[[AsyncConnection], Awaitable[Any]]
    future: asyncio.Future[Any]


class GroupCommitWriter:
    """Owns the write connection and commits queued appends in batches.

    Args:
        engine: The engine to take the write connection from.
        hub: Receives every committed batch.
        max_batch_requests: At most this many appends per transaction.
        max_batch_events: Stop adding appends to a batch once it has this many events
            (a single larger append still goes alone).
        session: Makes the :class:`~eventstore.session.WriteSession` of the connection.
        on_commit: Called with the new head after every batch that committed events,
            in commit order, off the event loop's thread (it may block on I/O). It
            must not raise.
    """

    def __init__(
        self,
        engine: AsyncEngine,
        hub: SubscriptionHub,
        *,
        max_batch_requests: int = 1000,
        max_batch_events: int = 10_000,
        session: WriteSessionFactory = CoreWriteSession.create,
        on_commit: Callable[[Head], None] | None = None,
    ) -> None:
        self._engine = engine
        self._hub = hub
        self._max_requests = max_batch_requests
        self._max_events = max_batch_events
        self._queue: deque[_Append | _Call] = deque()
        self._wakeup = asyncio.Event()
        self._closing = False
        self._connection: AsyncConnection | None = None
        self._make_session = session
        self._session: WriteSession | None = None
        self._task: asyncio.Task[None] | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        # Caches, valid only while this is the database's sole writer. None/absent
        # means "ask the database".
        self._head: Head | None = None
        self._streams: dict[str, StreamHead] = {}
        self._on_commit = on_commit
        self.stats = WriterStats()

    async def start(self) -> None:
        """Open the write connection and start the writer task.

        Raises:
            StorageError: The connection cannot be opened.
        """
        self._loop = asyncio.get_running_loop()
        with translate_errors("open the write connection"):
            self._connection = await self._engine.connect()
        self._task = asyncio.create_task(self._run(), name="eventstore-writer")

    def append(
        self, stream: str, batch: Sequence[NewEvent], expected_version: int
    ) -> asyncio.Future[list[StoredEvent]]:
        """Queue an append; the future resolves once it is durable (or failed).

        Raises:
            StoreClosedError: The writer is stopping or stopped.
        """
        loop = self._loop
        if loop is None:
            raise StoreClosedError("the event store is not open")
        future: asyncio.Future[list[StoredEvent]] = loop.create_future()
        self._enqueue(_Append(stream, batch, expected_version, future))
        return future

    async def call(self, function: Callable[[AsyncConnection], Awaitable[T]]) -> T:
        """Run ``function`` on the write connection between two batches.

        Raises:
            StoreClosedError: The writer is stopping or stopped.
        """
        future: asyncio.Future[T] = asyncio.get_running_loop().create_future()
        self._enqueue(_Call(function, future))
        return await future

    async def stop(self) -> None:
        """Commit everything queued, then stop the task and close the connection."""
        self._closing = True
        self._wakeup.set()
        try:
            if self._task is not None:
                await self._task
        finally:
            if self._connection is not None:
                await self._connection.close()
                self._connection = None

    def _enqueue(self, request: _Append | _Call) -> None:
        if self._closing or self._task is None or self._task.done():
            raise StoreClosedError("the event store is closed")
        self._queue.append(request)
        self._wakeup.set()

    async def _run(self) -> None:
        answered = False
        try:
            while True:
                if not self._queue:
                    if self._closing:
                        return
                    if answered:
                        # The appenders just answered are scheduled before this task:
                        # one turn lets those that append again at once queue their
                        # next appends, which are then taken without a wake-up's turn.
                        answered = False
                        await asyncio.sleep(0)
                        continue
                    self._wakeup.clear()
                    await self._wakeup.wait()
                    continue
                head = self._queue[0]
                if isinstance(head, _Call):
                    self._queue.popleft()
                    await self._run_call(head)
                else:
                    await self._commit(self._take_batch())
                    answered = True
        finally:
            # Only reached with requests left if the task failed or was cancelled.
            while self._queue:
                request = self._queue.popleft()
                if not request.future.done():
                    request.future.set_exception(StoreClosedError("the event store is closed"))

    def _take_batch(self) -> list[_Append]:
        batch: list[_Append] = []
        n_events = 0
        queue = self._queue
        while queue and len(batch) < self._max_requests:
            request = queue[0]
            if isinstance(request, _Call):
                break
            if batch and n_events + len(request.events) > self._max_events:
                break
            queue.popleft()
            # A caller that was cancelled before its turn is not written at all.
            if not request.future.done():
                batch.append(request)
                n_events += len(request.events)
        return batch

    async def _run_call(self, call: _Call) -> None:
        assert self._connection is not None
        try:
            result = await call.function(self._connection)
        except Exception as exc:
            if not call.future.done():
                call.future.set_exception(exc)
        else:
            if not call.future.done():
                call.future.set_result(result)

    async def _commit(self, batch: list[_Append]) -> None:
        if not batch:
            return
        try:
            session = self._session
            if session is None:
                assert self._connection is not None
                session = self._session = await self._make_session(self._connection)
            streams = self._streams
            missing = [r.stream for r in batch if r.stream not in streams]
            if missing or self._head is None:
                # The writer is the only one: what it reads stays true until it writes.
                head, found = await session.load(list(dict.fromkeys(missing)))
                self._head = head
                streams.update(found)
            plan = self._plan(batch)
            if plan.rows:
                on_commit = self._on_commit
                after = None if on_commit is None else partial(on_commit, plan.head)
                await session.commit(plan.rows, after)
        except Exception as exc:
            # Not only database errors: whatever went wrong, each waiter gets an answer
            # and the writer carries on with the next batch.
            if isinstance(exc, EventStoreError):
                error: EventStoreError = exc
            else:
                # str(exc) of a DBAPIError already names the driver error and the SQL.
                kind = "" if isinstance(exc, SQLAlchemyError) else f"{type(exc).__name__}: "
                error = StorageError(f"append failed: {kind}{exc}")
                error.__cause__ = exc
            await self._after_failure()
            for request in batch:
                if not request.future.done():
                    request.future.set_exception(copy_error(error))
            return
        except BaseException:
            # Cancelled (the loop is shutting down): whether the batch committed is unknown.
            for request in batch:
                if not request.future.done():
                    request.future.set_exception(StoreClosedError("the event store is closed"))
            raise
        self._answer(plan)

    def _answer(self, plan: _Plan) -> None:
        # Only once the batch is durable: take it into the caches and the counters,
        # resolve every waiter, publish the events.
        self._head = plan.head
        self._streams.update(plan.streams)
        stats = self.stats
        stats.batches += 1
        stats.requests += len(plan.accepted)
        stats.events += len(plan.rows)
        if plan.rejected:
            stats.conflicts += sum(isinstance(e, ConcurrencyError) for _, e in plan.rejected)
        for request, stored in plan.accepted:
            future = request.future
            if not future.done():
                future.set_result(stored)
        for request, error in plan.rejected:
            if not request.future.done():
                request.future.set_exception(error)
        if plan.rows and self._hub.active:
            self._hub.publish([event for _, stored in plan.accepted for event in stored])

    async def _after_failure(self) -> None:
        # The database may hold other than we believe (another writer?), and a failed
        # COMMIT can leave the driver connection mid-transaction: forget the caches and
        # replace the connection (SQLAlchemy reconnects on its next use).
        self._head = None
        self._streams.clear()
        self._session = None
        if self._connection is not None:
            with contextlib.suppress(SQLAlchemyError):
                await self._connection.invalidate()

    def _plan(self, batch: list[_Append]) -> _Plan:
        # Pure Python: decide each request against the versions as they will be after
        # the earlier requests of the batch, and build the rows and stored events with
        # their hashes (eventstore.chain.link, inlined: this loop runs for every event
        # at group-commit rates).
        assert self._head is not None
        seq, last_hash = self._head
        micros = time.time_ns() // 1000
        recorded_at = from_micros(micros)
        streams = self._streams
        in_batch: dict[str, StreamHead] = {}
        accepted: list[tuple[_Append, list[StoredEvent]]] = []
        rejected: list[tuple[_Append, ConcurrencyError | ValueError]] = []
        rows: list[Row] = []
        add_row = rows.append
        new_stored = tuple.__new__  # StoredEvent's own __new__ without its keyword handling.
        sha256, pack, join = hashlib.sha256, HEADER.pack, b"".join
        for request in batch:
            stream = request.stream
            version, stream_hash = in_batch.get(stream) or streams[stream]
            expected = request.expected_version
            if expected != ANY_VERSION and expected != version:
                rejected.append((request, ConcurrencyError(stream, expected, version)))
                continue
            before = seq, last_hash, len(rows)
            stored: list[StoredEvent] = []
            try:
                stream_bytes = stream.encode()
                n_stream = len(stream_bytes)
                for event in request.events:
                    seq += 1
                    version += 1
                    type_, data = event.type, event.data
                    type_bytes = type_.encode()
                    header = pack(seq, version, micros, n_stream, len(type_bytes), len(data))
                    stream_hash = last_hash = sha256(
                        join((last_hash, stream_hash, header, stream_bytes, type_bytes, data))
                    ).digest()
                    add_row((seq, stream, version, type_, data, micros, last_hash))
                    stored.append(
                        new_stored(
                            StoredEvent, (seq, stream, version, type_, data, recorded_at, last_hash)
                        )
                    )
            except UnicodeEncodeError as exc:
                # A lone surrogate: SQLite could not store the name either.
                seq, last_hash, n_rows = before
                del rows[n_rows:]
                rejected.append(
                    (request, ValueError(f"stream or event type is not valid Unicode: {exc}"))
                )
                continue
            accepted.append((request, stored))
            in_batch[stream] = (version, stream_hash)
        return _Plan(accepted, rejected, rows, Head(seq, last_hash), in_batch)
