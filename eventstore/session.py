"""The writer's access to the database: look up what its caches miss, commit a batch.

The group-commit writer plans every batch in Python from caches of the head and of
stream versions, so per batch it needs the database for just one thing: insert the
rows and commit. :class:`WriteSession` is that narrow interface. :class:`CoreWriteSession`
implements it with SQLAlchemy Core on any dialect; a backend may supply a faster one for
its driver (the SQLite backend does: one hop to the driver's thread per batch).

Rows are inserted with an executemany of the INSERT that Core compiles for the
dialect, fed with plain tuples: Core's per-row parameter processing would cost more
than the insert itself at group-commit rates, and the values need none (``int``,
``str``, ``bytes``).
"""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable, Sequence
from typing import Any, Protocol, runtime_checkable

from sqlalchemy import Select, bindparam, func, insert, select
from sqlalchemy.engine import Dialect
from sqlalchemy.ext.asyncio import AsyncConnection

from .chain import GENESIS, Head
from .schema import events

__all__ = [
    "ROW_KEYS",
    "AfterCommit",
    "CoreWriteSession",
    "DriverThreadSession",
    "Row",
    "SharedWriteSession",
    "StreamHead",
    "WriteSession",
    "WriteSessionFactory",
    "compile_insert",
    "head_query",
    "insert_parameters",
    "stream_head_query",
    "to_head",
    "to_stream_head",
]

ROW_KEYS = ("seq", "stream", "version", "type", "data", "recorded_at", "hash")
"""Column order of a :data:`Row`."""

Row = tuple[int, str, int, str, bytes, int, bytes]
"""One event as inserted: values in :data:`ROW_KEYS` order."""

StreamHead = tuple[int, bytes]
"""A stream's version and the hash of its last event (``(0, GENESIS)`` if none)."""

AfterCommit = Callable[[], None]
"""Blocking work to run once a batch is durable (never on the event loop's thread)."""


class WriteSession(Protocol):
    """What the writer needs of its connection."""

    async def load(self, streams: Sequence[str]) -> tuple[Head, dict[str, StreamHead]]:
        """Return the head of the log and the :data:`StreamHead` of each stream.

        Args:
            streams: Streams the writer does not know yet (absent ones: version 0).
        """
        ...

    async def commit(self, rows: Sequence[Row], after_commit: AfterCommit | None) -> None:
        """Insert ``rows`` (in seq order) and commit, all or nothing; then call
        ``after_commit`` off the event loop.

        Raises:
            sqlalchemy.exc.SQLAlchemyError: The insert or the commit failed; nothing of
                the rows is in the database (and ``after_commit`` is not called).
        """
        ...


@runtime_checkable
class DriverThreadSession(Protocol):
    """A session whose driver runs its connection on a thread of its own, which can then
    run the writer's whole batch (plan, insert, commit) and answer the appenders from
    there: one hop per batch, as a writer thread of its own would take.

    ``load_now`` and ``commit_now`` are :class:`WriteSession`'s ``load`` and ``commit``,
    to be called only on that thread, from a job passed to ``submit``.
    """

    def submit(self, job: Callable[[], None]) -> None:
        """Run ``job`` on the connection's thread after the driver's queued calls.

        Nothing is answered: ``job`` must not raise.
        """
        ...

    def load_now(self, streams: Sequence[str]) -> tuple[Head, dict[str, StreamHead]]:
        """:meth:`WriteSession.load`, on the connection's thread."""
        ...

    def commit_now(self, rows: Sequence[Row]) -> None:
        """Insert ``rows`` and commit, all or nothing, on the connection's thread.

        Raises:
            sqlalchemy.exc.SQLAlchemyError: Nothing of the rows is in the database.
        """
        ...

    async def close(self) -> None:
        """End the thread and close its connection, after the jobs submitted before."""
        ...


@runtime_checkable
class SharedWriteSession(WriteSession, Protocol):
    """A :class:`WriteSession` on a log that other writers may append to as well (other
    executives, other processes on one PostgreSQL database).

    The writer's caches are then only hints: every batch first takes the log's append
    lock in its own transaction (:meth:`lock`) and learns the head as it is under that
    lock; if another writer moved it, the writer drops its caches. ``load`` and
    ``commit`` then run in that same transaction, so the seqs and the previous hash the
    batch is planned from cannot change before it commits.
    """

    async def lock(self) -> Head:
        """Begin the batch's transaction, take the log's append lock, return the head.

        Raises:
            sqlalchemy.exc.SQLAlchemyError: The database failed (nothing is held).
        """
        ...

    async def rollback(self) -> None:
        """End the transaction :meth:`lock` began without writing (a batch of rejects)."""
        ...


WriteSessionFactory = Callable[[AsyncConnection], Awaitable[WriteSession | DriverThreadSession]]
"""Makes the session of the writer's connection (a :class:`DriverThreadSession` where the
driver allows it)."""


def compile_insert(dialect: Dialect) -> tuple[str, bool]:
    """Compile the events INSERT for a dialect.

    Returns:
        The SQL text, and whether it takes positional parameters in
        :data:`ROW_KEYS` order (else it takes a dict per row).

    Raises:
        RuntimeError: The dialect is positional but orders the parameters otherwise.
    """
    compiled = insert(events).compile(dialect=dialect)
    order = list(compiled.positiontup or ())
    if dialect.positional and order != list(ROW_KEYS):
        raise RuntimeError(f"unexpected parameter order {order!r} for {dialect.name}")
    return str(compiled), bool(dialect.positional)


def insert_parameters(rows: Sequence[Row], positional: bool) -> list[Any]:
    """``rows`` as the many parameter sets of the INSERT of :func:`compile_insert`.

    A list, which SQLAlchemy takes as many parameter sets (a tuple would be one).
    """
    if positional:
        return list(rows)
    return [dict(zip(ROW_KEYS, row, strict=True)) for row in rows]


def head_query() -> Select[Any]:
    """``seq, hash`` of the last event (no row on an empty log)."""
    last = select(func.max(events.c.seq)).scalar_subquery()
    return select(events.c.seq, events.c.hash).where(events.c.seq == last)


def stream_head_query() -> Select[Any]:
    """``version, hash`` of the last event of the stream bound as ``stream``.

    No row if the stream does not exist.
    """
    stream = bindparam("stream")
    last = select(func.max(events.c.version)).where(events.c.stream == stream)
    return select(events.c.version, events.c.hash).where(
        events.c.stream == stream, events.c.version == last.scalar_subquery()
    )


def to_head(row: Sequence[Any] | None) -> Head:
    """The :class:`Head` of a :func:`head_query` result row."""
    return Head(0, GENESIS) if row is None else Head(row[0], row[1])


def to_stream_head(row: Sequence[Any] | None) -> StreamHead:
    """The :data:`StreamHead` of a :func:`stream_head_query` result row."""
    return (0, GENESIS) if row is None else (row[0], row[1])


class CoreWriteSession:
    """A :class:`WriteSession` on a SQLAlchemy async connection (any dialect)."""

    def __init__(self, connection: AsyncConnection) -> None:
        self._connection = connection
        self._insert_sql, self._positional = compile_insert(connection.dialect)
        self._head = head_query()
        self._stream_head = stream_head_query()

    @classmethod
    async def create(cls, connection: AsyncConnection) -> CoreWriteSession:
        """The :data:`WriteSessionFactory` of this class."""
        return cls(connection)

    async def load(self, streams: Sequence[str]) -> tuple[Head, dict[str, StreamHead]]:
        connection = self._connection
        async with connection.begin():
            head = to_head((await connection.execute(self._head)).first())
            found = {
                stream: to_stream_head(
                    (await connection.execute(self._stream_head, {"stream": stream})).first()
                )
                for stream in streams
            }
        return head, found

    async def commit(self, rows: Sequence[Row], after_commit: AfterCommit | None) -> None:
        connection = self._connection
        parameters = insert_parameters(rows, self._positional)
        async with connection.begin():
            await connection.exec_driver_sql(self._insert_sql, parameters)
        if after_commit is not None:
            await asyncio.to_thread(after_commit)
