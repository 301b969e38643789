"""The group-commit writer: the sole owner of the write connection, it batches appends.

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

Where batches run depends on the session (:mod:`eventstore.session`):

* a :class:`~eventstore.session.DriverThreadSession` (SQLite) has a thread that owns
  the connection. The writer runs the whole batch there (take what is
  queued, plan, insert, commit, take what was queued meanwhile, ...) and answers the
  appenders with one callback on their event loop per batch: the same single hop a
  dedicated writer thread would cost, where a task on the loop awaiting the driver took
  several turns of the loop per commit. The caches then belong to that thread.
* any other :class:`~eventstore.session.WriteSession` is driven by a task on the loop
  that awaits the session's ``commit``.

The writer assigns ``seq`` itself from the last committed seq. With a plain
:class:`~eventstore.session.WriteSession` it trusts its caches, so it must be the only
writer of its database (one store per SQLite file): a second writer would not corrupt
anything (the primary key and the unique ``(stream, version)`` constraint reject its
rows) but its appends would fail. A :class:`~eventstore.session.SharedWriteSession`
(PostgreSQL) takes the log's lock at the start of every batch's transaction and tells the
writer the head found under it, so several stores may append to one database.
"""

from __future__ import annotations

import asyncio
import contextlib
import threading
from collections import deque
from collections.abc import Awaitable, Callable, Sequence
from dataclasses import dataclass
from functools import partial
from typing import Any, TypeVar

from sqlalchemy.exc import SQLAlchemyError
from sqlalchemy.ext.asyncio import AsyncConnection, AsyncEngine

from ._sql import copy_error, translate_errors
from .batch import Append, Plan, append_error, plan_batch
from .chain import Head
from .recorder import (
    ConcurrencyError,
    EventStoreError,
    NewEvent,
    StorageError,
    StoreClosedError,
    StoredEvent,
)
from .session import (
    CoreWriteSession,
    DriverThreadSession,
    SharedWriteSession,
    StreamHead,
    WriteSession,
    WriteSessionFactory,
)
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
class _Call:
    # Runs on the write connection between batches (diagnostics such as PRAGMA queries,
    # or a copy of a whole log into this one).
    function: Callable[[AsyncConnection], Awaitable[Any]]
    future: asyncio.Future[Any]
    writes: bool = False  # It writes events: drop the caches once it has run.


class GroupCommitWriter:
    """Owns the write connection and commits queued appends in batches.

    Args:
        engine: The engine to take the write connection from.
        hub: Receives every committed batch.
        max_batch_requests: At most this many appends per transaction.
        max_batch_events: Stop adding appends to a batch once it has this many events
            (a single larger append still goes alone).
        session: Makes the session of the connection.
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
        self._queue: deque[Append | _Call] = deque()
        self._closing = False
        self._connection: AsyncConnection | None = None
        self._make_session = session
        self._session: WriteSession | DriverThreadSession | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._on_commit = on_commit
        # Caches, valid only while this is the database's sole writer. None/absent
        # means "ask the database".
        self._head: Head | None = None
        self._streams: dict[str, StreamHead] = {}
        self.stats = WriterStats()
        # Driven by a task on the loop:
        self._task: asyncio.Task[None] | None = None
        self._wakeup = asyncio.Event()
        # Driven on the driver's thread: whether a drain job is submitted or a call runs
        # (one at a time), guarded by the lock with the queue it empties.
        self._driver: DriverThreadSession | None = None
        self._lock = threading.Lock()
        self._busy = False
        self._idle: asyncio.Future[None] | None = None

    async def start(self) -> None:
        """Open the write connection and start writing.

        Raises:
            StorageError: The connection cannot be opened.
        """
        self._loop = asyncio.get_running_loop()
        with translate_errors("open the write connection"):
            self._connection = await self._engine.connect()
            session = await self._make_session(self._connection)
        if isinstance(session, DriverThreadSession):
            self._driver = session
        else:
            self._session = session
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
        self._enqueue(Append(stream, batch, expected_version, future))
        return future

    async def call(
        self, function: Callable[[AsyncConnection], Awaitable[T]], *, writes: bool = False
    ) -> T:
        """Run ``function`` on the write connection between two batches.

        Args:
            function: What to run; no batch runs meanwhile.
            writes: ``function`` writes events (in a transaction of its own): the writer
                forgets what it knew of the log once it has run, whatever the outcome.

        Raises:
            StoreClosedError: The writer is stopping or stopped.
        """
        future: asyncio.Future[T] = asyncio.get_running_loop().create_future()
        self._enqueue(_Call(function, future, writes))
        return await future

    async def stop(self) -> None:
        """Commit everything queued, then stop writing and close the connection."""
        self._closing = True
        try:
            if self._driver is not None:
                with self._lock:
                    if self._busy:
                        assert self._loop is not None
                        self._idle = self._loop.create_future()
                if self._idle is not None:
                    await self._idle
            elif self._task is not None:
                self._wakeup.set()
                await self._task
        finally:
            if self._driver is not None:
                await self._driver.close()
            if self._connection is not None:
                await self._connection.close()
                self._connection = None

    def _enqueue(self, request: Append | _Call) -> None:
        if self._closing or self._loop is None:
            raise StoreClosedError("the event store is closed")
        driver = self._driver
        if driver is None:
            if self._task is None or self._task.done():
                raise StoreClosedError("the event store is closed")
            self._queue.append(request)
            self._wakeup.set()
            return
        with self._lock:
            self._queue.append(request)
            if self._busy:
                return  # The running drain (or the call's end) takes it.
            self._busy = True
        driver.submit(self._drain)

    def _take_batch(self) -> list[Append]:
        batch: list[Append] = []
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

    def _to_load(self, batch: list[Append]) -> list[str] | None:
        # The streams of `batch` the caches do not know (once each), or None when nothing
        # need be read. The writer is the only one: what it reads stays true until it writes.
        streams = self._streams
        missing = [r.stream for r in batch if r.stream not in streams]
        if missing:
            return list(dict.fromkeys(missing))
        return [] if self._head is None else None

    def _take_loaded(self, head: Head, found: dict[str, StreamHead]) -> None:
        self._head = head
        self._streams.update(found)

    def _take_caches(self, plan: Plan) -> None:
        # Only once the batch is durable.
        self._take_loaded(plan.head, plan.streams)

    def _forget_caches(self) -> None:
        # After a failure the database may hold other than we believe (another writer?).
        self._head = None
        self._streams.clear()

    def _answer(self, plan: Plan) -> None:
        # On the loop, once the batch is durable: count it, resolve every waiter,
        # publish the events.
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

    @staticmethod
    def _fail(requests: Sequence[Append | _Call], error: EventStoreError) -> None:
        for request in requests:
            if not request.future.done():
                request.future.set_exception(copy_error(error))

    # --- on the driver's thread -----------------------------------------------------------

    def _drain(self) -> None:
        # Submitted with _busy set; runs batches until the queue is empty or a call is
        # next (which then runs on the loop, and submits the next drain when it is done).
        assert self._driver is not None and self._loop is not None
        try:
            self._drain_batches(self._loop, self._driver)
        except BaseException as exc:
            # A bug, since batches catch their errors: answer what is queued, not hang it.
            with self._lock:
                stranded, idle = list(self._queue), self._idle
                self._queue.clear()
                self._busy = False
            error = StorageError(f"the writer failed: {exc!r}")
            self._loop.call_soon_threadsafe(self._strand, stranded, error, idle)

    def _strand(
        self, requests: list[Append | _Call], error: StorageError, idle: asyncio.Future[None] | None
    ) -> None:
        self._fail(requests, error)
        if idle is not None:
            _resolve(idle)

    def _drain_batches(self, loop: asyncio.AbstractEventLoop, driver: DriverThreadSession) -> None:
        answer: Callable[[], None] | None = None
        while True:
            with self._lock:
                queue = self._queue
                if not queue or isinstance(queue[0], _Call):
                    call = queue.popleft() if queue else None
                    assert call is None or isinstance(call, _Call)
                    if call is None:
                        self._busy = False
                    idle = None if call is not None else self._idle
                    break
                batch = self._take_batch()
            if answer is not None:
                loop.call_soon_threadsafe(answer)  # More is queued: answer at once.
            answer = self._commit_on_thread(driver, batch) if batch else None
        # The last thing before this thread waits again: the loop's thread, woken by it,
        # then finds the interpreter free instead of waiting for it a second time.
        loop.call_soon_threadsafe(self._after_drain, answer, call, idle)

    def _commit_on_thread(
        self, driver: DriverThreadSession, batch: list[Append]
    ) -> Callable[[], None]:
        # Returns what answers the batch, to be called on the loop.
        try:
            if (to_load := self._to_load(batch)) is not None:
                self._take_loaded(*driver.load_now(to_load))
            assert self._head is not None
            plan = plan_batch(batch, self._head, self._streams)
            if plan.rows:
                driver.commit_now(plan.rows)
                if self._on_commit is not None:
                    self._on_commit(plan.head)
        except Exception as exc:
            self._forget_caches()  # The session has rolled back what the batch began.
            return partial(self._fail, batch, append_error(exc))
        self._take_caches(plan)
        return partial(self._answer, plan)

    # --- on the loop ----------------------------------------------------------------------

    def _after_drain(
        self,
        answer: Callable[[], None] | None,
        call: _Call | None,
        idle: asyncio.Future[None] | None,
    ) -> None:
        if answer is not None:
            answer()
        if call is not None:
            # The drain stopped before this call; _busy stays set until it has run.
            task = asyncio.ensure_future(self._run_call(call))
            task.add_done_callback(lambda _: self._after_call())
        if idle is not None:
            _resolve(idle)

    def _after_call(self) -> None:
        assert self._driver is not None
        with self._lock:
            if self._queue:
                self._driver.submit(self._drain)
                return
            self._busy = False
            idle = self._idle
        if idle is not None:
            _resolve(idle)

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
            self._fail(list(self._queue), StoreClosedError("the event store is closed"))
            self._queue.clear()

    async def _run_call(self, call: _Call) -> None:
        assert self._connection is not None
        try:
            result = await call.function(self._connection)
        except Exception as exc:
            if call.writes:
                self._forget_caches()
            if not call.future.done():
                call.future.set_exception(exc)
        else:
            if call.writes:
                self._forget_caches()
            if not call.future.done():
                call.future.set_result(result)

    async def _commit(self, batch: list[Append]) -> None:
        if not batch:
            return
        try:
            session = self._session
            if session is None:
                assert self._connection is not None
                made = await self._make_session(self._connection)
                assert not isinstance(made, DriverThreadSession)
                session = self._session = made
            shared = session if isinstance(session, SharedWriteSession) else None
            if shared is not None and await shared.lock() != self._head:
                self._forget_caches()  # Another writer appended since our last batch.
            if (to_load := self._to_load(batch)) is not None:
                self._take_loaded(*await session.load(to_load))
            assert self._head is not None
            plan = plan_batch(batch, self._head, self._streams)
            if plan.rows:
                on_commit = self._on_commit
                after = None if on_commit is None else partial(on_commit, plan.head)
                await session.commit(plan.rows, after)
            elif shared is not None:
                await shared.rollback()
        except Exception as exc:
            await self._after_failure()
            self._fail(batch, append_error(exc))
            return
        except BaseException:
            # Cancelled (the loop is shutting down): whether the batch committed is unknown.
            self._fail(batch, StoreClosedError("the event store is closed"))
            raise
        self._take_caches(plan)
        self._answer(plan)

    async def _after_failure(self) -> None:
        # The database may hold other than we believe (another writer?), and a failed
        # COMMIT can leave the driver connection mid-transaction: forget the caches and
        # replace the connection (SQLAlchemy reconnects on its next use).
        self._forget_caches()
        self._session = None
        if self._connection is not None:
            with contextlib.suppress(SQLAlchemyError):
                await self._connection.invalidate()


def _resolve(future: asyncio.Future[None]) -> None:
    if not future.done():
        future.set_result(None)
