"""The executive's event log: append-only streams of opaque events, with group commit.

The package knows nothing of operations or protobuf: an event is a type name and bytes.
:mod:`eventstore.recorder` defines the interface, :func:`open_sqlite` opens the SQLite
backend::

    async with await open_sqlite("executive.db") as store:
        await store.append("op-1", [NewEvent("op.Created", b"...")], NO_STREAM)
"""

from .recorder import (
    ANY_VERSION,
    NO_STREAM,
    ConcurrencyError,
    EventStoreError,
    NewEvent,
    Recorder,
    SchemaTooNewError,
    StorageError,
    StoreClosedError,
    StoredEvent,
)
from .sql import SQLRecorder
from .sqlite import SQLiteRecorder, open_sqlite
from .writer import WriterStats

__all__ = [
    "ANY_VERSION",
    "NO_STREAM",
    "ConcurrencyError",
    "EventStoreError",
    "NewEvent",
    "Recorder",
    "SQLRecorder",
    "SQLiteRecorder",
    "SchemaTooNewError",
    "StorageError",
    "StoreClosedError",
    "StoredEvent",
    "WriterStats",
    "open_sqlite",
]
