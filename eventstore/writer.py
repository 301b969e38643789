"""The group-commit writer: one task owns the write connection and batches appends.

``append`` calls enqueue a request and wait on its future. The writer takes whatever is
queued (up to a cap), checks each request's expected version against a cache of stream
versions (which accounts for the earlier requests of the same batch), inserts the events
of every accepted request with one executemany in one transaction, commits, and only
then resolves the futures and publishes the batch to subscribers. A request whose
version does not match fails alone; a failed commit fails the whole batch and drops the
caches, which are reloaded from the database by the next batch.

The writer assigns ``seq`` itself from the last committed seq, so it must be the only
writer of its database: one store per database file (or PostgreSQL database) at a time.
A second writer would not corrupt anything (the primary key and the unique
``(stream, version)`` constraint reject its rows) but its appends would fail.
"""

from __future__ import annotations

import asyncio
import contextlib
import time
from collections import deque
from collections.abc import Awaitable, Callable, Sequence
from dataclasses import dataclass
from datetime import datetime
from typing import Any, TypeVar

from sqlalchemy import func, select
from sqlalchemy.exc import SQLAlchemyError
from sqlalchemy.ext.asyncio import AsyncConnection, AsyncEngine

from ._sql import copy_error, transaction, translate_errors
from .bulk import BulkInsert, BulkInsertFactory, Row, core_bulk_insert
from .recorder import (
    ANY_VERSION,
    ConcurrencyError,
    EventStoreError,
    NewEvent,
    StoreClosedError,
    StoredEvent,
)
from .schema import events, from_micros
from .subscriptions import SubscriptionHub

__all__ = ["GroupCommitWriter", "WriterStats"]

T = TypeVar("T")

# SQLite allows 32766 bound parameters per statement; PostgreSQL 65535.
_IN_CHUNK = 500

_HEAD = select(func.coalesce(func.max(events.c.seq), 0))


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
    # What a batch will do, decided before any row is written. An accepted request is
    # (request, seq of its first event); its events' versions follow from ``versions``.
    accepted: list[tuple[_Append, int, int]]
    rejected: list[tuple[_Append, ConcurrencyError]]
    rows: list[Row]
    head: int
    versions: dict[str, int]
    recorded_at: datetime

    def results(self) -> list[list[StoredEvent]]:
        """Build the StoredEvents of every accepted request (in ``accepted`` order)."""
        recorded_at = self.recorded_at
        results: list[list[StoredEvent]] = []
        for request, first_seq, first_version in self.accepted:
            stream = request.stream
            results.append(
                [
                    StoredEvent(
                        first_seq + i, stream, first_version + i, e.type, e.data, recorded_at
                    )
                    for i, e in enumerate(request.events)
                ]
            )
        return results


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
        bulk_insert: Makes the function that inserts a batch's rows.
    """

    def __init__(
        self,
        engine: AsyncEngine,
        hub: SubscriptionHub,
        *,
        max_batch_requests: int = 1000,
        max_batch_events: int = 10_000,
        bulk_insert: BulkInsertFactory = core_bulk_insert,
    ) -> None:
        self._engine = engine
        self._hub = hub
        self._max_requests = max_batch_requests
        self._max_events = max_batch_events
        self._queue: deque[_Append | _Call] = deque()
        self._wakeup = asyncio.Event()
        self._closing = False
        self._connection: AsyncConnection | None = None
        self._make_bulk_insert = bulk_insert
        self._insert: BulkInsert | None = None
        self._task: asyncio.Task[None] | None = None
        # Caches, valid only while this is the database's sole writer. None/absent
        # means "ask the database".
        self._head: int | None = None
        self._versions: dict[str, int] = {}
        self.stats = WriterStats()

    async def start(self) -> None:
        """Open the write connection and start the writer task.

        Raises:
            StorageError: The connection cannot be opened.
        """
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
        future: asyncio.Future[list[StoredEvent]] = asyncio.get_running_loop().create_future()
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
        try:
            while True:
                if not self._queue:
                    if self._closing:
                        return
                    self._wakeup.clear()
                    await self._wakeup.wait()
                    continue
                head = self._queue[0]
                if isinstance(head, _Call):
                    self._queue.popleft()
                    await self._run_call(head)
                else:
                    await self._commit(self._take_batch())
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
        connection = self._connection
        assert connection is not None
        try:
            async with transaction(connection, "append") as tx:
                await self._load_caches(connection, batch)
                plan = self._plan(batch)
                if plan.rows:
                    if self._insert is None:
                        self._insert = await self._make_bulk_insert(connection)
                    await self._insert(plan.rows)
                # Building the results is pure CPU: do it while the disk syncs.
                tx.while_committing = plan.results
        except EventStoreError as exc:
            await self._after_failure(connection)
            for request in batch:
                if not request.future.done():
                    request.future.set_exception(copy_error(exc))
            return
        results: list[list[StoredEvent]] = tx.result
        self._head = plan.head
        self._versions.update(plan.versions)
        committed: list[StoredEvent] = []
        for (request, _, _), stored in zip(plan.accepted, results, strict=True):
            committed.extend(stored)
            if not request.future.done():
                request.future.set_result(stored)
        for request, error in plan.rejected:
            if not request.future.done():
                request.future.set_exception(error)
        stats = self.stats
        stats.batches += 1
        stats.requests += len(plan.accepted)
        stats.events += len(committed)
        stats.conflicts += len(plan.rejected)
        if committed:
            self._hub.publish(committed)

    async def _after_failure(self, connection: AsyncConnection) -> None:
        # The database may hold other than we believe (another writer?), and a failed
        # COMMIT can leave the driver connection mid-transaction: forget the caches and
        # replace the connection (SQLAlchemy reconnects on its next use).
        self._head = None
        self._versions.clear()
        self._insert = None
        with contextlib.suppress(SQLAlchemyError):
            await connection.invalidate()

    async def _load_caches(self, connection: AsyncConnection, batch: list[_Append]) -> None:
        if self._head is None:
            self._head = (await connection.execute(_HEAD)).scalar_one()
        versions = self._versions
        missing = list({r.stream for r in batch if r.stream not in versions})
        for start in range(0, len(missing), _IN_CHUNK):
            chunk = missing[start : start + _IN_CHUNK]
            query = (
                select(events.c.stream, func.max(events.c.version))
                .where(events.c.stream.in_(chunk))
                .group_by(events.c.stream)
            )
            found = {row[0]: row[1] for row in await connection.execute(query)}
            for stream in chunk:
                versions[stream] = found.get(stream, 0)

    def _plan(self, batch: list[_Append]) -> _Plan:
        # Pure Python: decide each request against the versions as they will be after
        # the earlier requests of the batch, and build the rows.
        assert self._head is not None
        seq = self._head
        micros = time.time_ns() // 1000
        versions = self._versions
        in_batch: dict[str, int] = {}
        accepted: list[tuple[_Append, int, int]] = []
        rejected: list[tuple[_Append, ConcurrencyError]] = []
        rows: list[Row] = []
        for request in batch:
            stream = request.stream
            version = in_batch.get(stream)
            if version is None:
                version = versions[stream]
            expected = request.expected_version
            if expected != ANY_VERSION and expected != version:
                rejected.append((request, ConcurrencyError(stream, expected, version)))
                continue
            accepted.append((request, seq + 1, version + 1))
            for event in request.events:
                seq += 1
                version += 1
                rows.append((seq, stream, version, event.type, event.data, micros))
            in_batch[stream] = version
        return _Plan(accepted, rejected, rows, seq, in_batch, from_micros(micros))
