"""The recorder interface: the event log's contract, independent of any database.

A recorder stores events in streams. Every event gets a 1-based ``version`` within its
stream and a global, gap-free ``seq`` that orders all events of the store by commit.
Payloads are opaque bytes tagged with a type name; the log knows nothing of their
meaning.

Backends (``eventstore.sqlite`` now, PostgreSQL later) implement :class:`Recorder`; the
contract tests in ``tests/eventstore`` run against every backend.
"""

from __future__ import annotations

from collections.abc import AsyncIterator, Collection, Sequence
from dataclasses import dataclass
from datetime import datetime
from typing import Final, NamedTuple, Protocol, TypeAlias, runtime_checkable

from .timestamps import from_micros

__all__ = [
    "ANY_VERSION",
    "NO_STREAM",
    "ConcurrencyError",
    "EventStoreError",
    "HeadMismatchError",
    "NewEvent",
    "Recorder",
    "ScannedEvent",
    "SchemaTooNewError",
    "StorageError",
    "StoreClosedError",
    "StoredEvent",
]

ANY_VERSION: Final = -1
"""``expected_version`` sentinel: append without checking the stream's version."""

NO_STREAM: Final = 0
"""``expected_version`` for a stream that must not exist yet."""


@dataclass(frozen=True, slots=True)
class NewEvent:
    """An event to append.

    Attributes:
        type: The payload's type name (for example a protobuf full name).
        data: The opaque payload.
    """

    type: str
    data: bytes


class StoredEvent(NamedTuple):
    """An event as committed to the log.

    A named tuple rather than a frozen dataclass: the writer creates one per event at
    group-commit rates, and a tuple is created several times faster. Its fields are the
    stored row's columns, in their order, so the writer inserts the very tuples it
    answers with, and a read makes each event of its row as it is.

    Attributes:
        seq: Global sequence number: gap-free, starting at 1, in commit order.
        stream: The stream the event belongs to.
        version: 1-based position of the event within its stream.
        type: The payload's type name.
        data: The opaque payload.
        recorded_at_us: When the event was committed, in integer microseconds since the
            Unix epoch (what the hash covers); :attr:`recorded_at` as a datetime.
        hash: SHA-256 linking the event to the previous one in the log and to the
            previous one of its stream (:mod:`eventstore.chain`).
    """

    seq: int
    stream: str
    version: int
    type: str
    data: bytes
    recorded_at_us: int
    hash: bytes

    @property
    def recorded_at(self) -> datetime:
        """When the event was committed (timezone-aware, UTC)."""
        return from_micros(self.recorded_at_us)


ScannedEvent: TypeAlias = tuple[int, str, int, str, bytes]
"""An event as :meth:`Recorder.scan` yields it: ``(seq, stream, version, type, data)``."""


class EventStoreError(Exception):
    """Base class of every error the event store raises."""


class ConcurrencyError(EventStoreError):
    """An append's ``expected_version`` did not match the stream's version.

    Nothing of the rejected append was written.

    Attributes:
        stream: The stream appended to.
        expected_version: The version the caller expected.
        actual_version: The stream's version when the append was checked.
    """

    def __init__(self, stream: str, expected_version: int, actual_version: int) -> None:
        self.stream = stream
        self.expected_version = expected_version
        self.actual_version = actual_version
        super().__init__(
            f"stream {stream!r}: expected version {expected_version}, "
            f"but the stream is at version {actual_version}"
        )

    def __reduce__(self) -> tuple[type[ConcurrencyError], tuple[str, int, int]]:
        # Exceptions with a custom __init__ signature do not pickle without this.
        return (type(self), (self.stream, self.expected_version, self.actual_version))


class SchemaTooNewError(EventStoreError):
    """The database was migrated by a newer version of the code than this one.

    Attributes:
        revision: The unknown schema revision found in the database.
    """

    def __init__(self, revision: str) -> None:
        self.revision = revision
        super().__init__(
            f"the database was written by a newer version of the executive: its schema "
            f"revision {revision!r} is unknown to this version; upgrade the executive"
        )

    def __reduce__(self) -> tuple[type[SchemaTooNewError], tuple[str]]:
        return (type(self), (self.revision,))


class HeadMismatchError(EventStoreError):
    """The log does not contain the head remembered in the store's head file.

    Raised on opening, before anything is appended: appending would chain new events
    to whatever the log now ends with and overwrite the only evidence of the change.
    Check the log with :func:`eventstore.verify`; delete the head file to accept the
    log as it is.

    Attributes:
        path: The head file.
        detail: What does not match.
    """

    def __init__(self, path: str, detail: str) -> None:
        self.path = path
        self.detail = detail
        super().__init__(f"head file {path}: {detail}")

    def __reduce__(self) -> tuple[type[HeadMismatchError], tuple[str, str]]:
        return (type(self), (self.path, self.detail))


class StoreClosedError(EventStoreError):
    """The store was used after :meth:`Recorder.close`."""


class StorageError(EventStoreError):
    """The database failed an operation (I/O error, lock timeout, constraint violation).

    The driver's exception is chained as ``__cause__``.
    """


@runtime_checkable
class Recorder(Protocol):
    """An append-only event log with optimistic concurrency and live subscriptions."""

    async def append(
        self, stream: str, events: Sequence[NewEvent], expected_version: int
    ) -> list[StoredEvent]:
        """Append events to a stream atomically.

        All events of one call are committed together or not at all, and the call
        returns only once the commit is durable.

        Args:
            stream: The stream to append to.
            events: The events, in order. May be empty (then only the version is checked).
            expected_version: The stream's current version as the caller believes it,
                :data:`NO_STREAM` if the stream must not exist, or :data:`ANY_VERSION`.

        Returns:
            The stored events, in order.

        Raises:
            ConcurrencyError: The stream is not at ``expected_version``.
            StoreClosedError: The store is closed.
            StorageError: The database failed the commit.
        """
        ...

    async def read_stream(self, stream: str, *, from_version: int = 1) -> list[StoredEvent]:
        """Return a stream's events with ``version >= from_version``, in version order."""
        ...

    async def read_all(self, *, after_seq: int = 0, limit: int | None = None) -> list[StoredEvent]:
        """Return events with ``seq > after_seq`` in seq order, at most ``limit`` of them."""
        ...

    def scan(
        self,
        *,
        after_seq: int = 0,
        types: Collection[str] | None = None,
        page_size: int = 10_000,
    ) -> AsyncIterator[list[ScannedEvent]]:
        """Iterate over the events with ``seq > after_seq`` (and a type in ``types``, if
        given) in seq order, in pages of at most ``page_size``, as plain tuples.

        For reading much of the log at once: each page is one read, and its events are
        :data:`ScannedEvent` tuples, without ``recorded_at`` or ``hash``. No page is empty;
        the iteration ends at the end of the log as the last page found it (events
        committed during a scan may be in it: the log only grows at its end).
        """
        ...

    def scan_rows(
        self, *, after_seq: int = 0, page_size: int = 10_000
    ) -> AsyncIterator[list[tuple[int, str, int, str, bytes, int, bytes]]]:
        """:meth:`scan`, every event, as the rows are stored: ``(seq, stream, version, type,
        data, recorded_at, hash)`` with ``recorded_at`` in integer microseconds since the
        epoch (what the hash covers), for checking the chain (:func:`eventstore.verify`)."""
        ...

    def subscribe(self, *, after_seq: int = 0) -> AsyncIterator[StoredEvent]:
        """Iterate over every committed event with ``seq > after_seq``, in seq order.

        First the backlog from the table, then live events as they commit; no event is
        skipped or repeated. The iteration ends when the store closes (or
        :meth:`end_subscriptions` ends it). Close the iterator (``contextlib.aclosing``)
        when leaving it early.
        """
        ...

    def end_subscriptions(self) -> None:
        """End every subscription after what it has yielded, and later ones at once, as
        closing would, while appends and reads go on. For a server that stops: its live
        streams end while the store still serves the calls that are finishing."""
        ...

    async def stream_version(self, stream: str) -> int:
        """Return the stream's version: its number of events, 0 if it does not exist."""
        ...

    async def list_streams(self) -> list[tuple[str, int]]:
        """Return ``(stream, version)`` for every stream, ordered by stream name."""
        ...

    async def head_seq(self) -> int:
        """Return the seq of the last committed event, 0 if the store is empty."""
        ...

    async def close(self) -> None:
        """Commit what is queued, stop the writer, end subscriptions, release connections."""
        ...
