"""What a group commit will write, decided in pure Python before any row is written.

:func:`plan_batch` takes the queued appends of one batch and the writer's caches (the log's
head and each stream's version and last hash), decides each append against the versions as
they will be after the earlier appends of the same batch, and builds the rows to insert and
the stored events to answer with, hash-chained (:mod:`eventstore.chain`). It touches no
database and no event loop, so the writer may run it wherever it commits.
"""

from __future__ import annotations

import asyncio
import hashlib
import time
from collections.abc import Sequence
from dataclasses import dataclass

from sqlalchemy.exc import SQLAlchemyError

from .chain import HEADER, Head
from .recorder import (
    ANY_VERSION,
    ConcurrencyError,
    EventStoreError,
    NewEvent,
    StorageError,
    StoredEvent,
)
from .session import StreamHead

__all__ = ["Append", "Plan", "append_error", "plan_batch"]


@dataclass(slots=True)
class Append:
    """One queued ``append`` call and the future its caller waits on."""

    stream: str
    events: Sequence[NewEvent]
    expected_version: int
    future: asyncio.Future[list[StoredEvent]]


@dataclass(slots=True)
class Plan:
    """A batch decided: the accepted appends with the events they will have stored, the
    rejected ones with their error, the rows to insert, and the head and stream heads
    once the batch is committed."""

    accepted: list[tuple[Append, list[StoredEvent]]]
    rejected: list[tuple[Append, ConcurrencyError | ValueError]]
    rows: list[StoredEvent]  # Every accepted event, in seq order.
    head: Head
    streams: dict[str, StreamHead]


def plan_batch(batch: list[Append], head: Head, streams: dict[str, StreamHead]) -> Plan:
    """Decide ``batch`` against ``head`` and ``streams`` (which must know every stream of
    the batch); neither is changed.

    The hash of eventstore.chain.link is inlined: this loop runs for every event at
    group-commit rates.
    """
    seq, last_hash = head
    micros = time.time_ns() // 1000
    in_batch: dict[str, StreamHead] = {}
    accepted: list[tuple[Append, list[StoredEvent]]] = []
    rejected: list[tuple[Append, ConcurrencyError | ValueError]] = []
    # The stored events are the rows: one tuple per event, inserted and answered with.
    rows: list[StoredEvent] = []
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
        before, n_rows = (seq, last_hash), len(rows)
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
                add_row(
                    new_stored(StoredEvent, (seq, stream, version, type_, data, micros, last_hash))
                )
        except UnicodeEncodeError as exc:
            # A lone surrogate: SQLite could not store the name either.
            seq, last_hash = before
            del rows[n_rows:]
            rejected.append(
                (request, ValueError(f"stream or event type is not valid Unicode: {exc}"))
            )
            continue
        accepted.append((request, rows[n_rows:]))
        in_batch[stream] = (version, stream_hash)
    return Plan(accepted, rejected, rows, Head(seq, last_hash), in_batch)


def append_error(exc: Exception) -> EventStoreError:
    """The error every append of a failed batch gets: not only database errors (whatever
    went wrong, each waiter gets an answer)."""
    if isinstance(exc, EventStoreError):
        return exc
    # str(exc) of a DBAPIError already names the driver error and the SQL.
    kind = "" if isinstance(exc, SQLAlchemyError) else f"{type(exc).__name__}: "
    error = StorageError(f"append failed: {kind}{exc}")
    error.__cause__ = exc
    return error
