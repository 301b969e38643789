"""The executive's event log: append-only streams of opaque events, with group commit.

The package knows nothing of operations or protobuf: an event is a type name and bytes.
:mod:`eventstore.recorder` defines the interface, :func:`open_sqlite` opens the SQLite
backend, :func:`open_postgres` the PostgreSQL one, and :func:`open_store` either from a
path or a URL::

    async with await open_sqlite("executive.db") as store:
        await store.append("op-1", [NewEvent("op.Created", b"...")], NO_STREAM)

Every event is hash-chained to the previous one of the log and of its stream
(:mod:`eventstore.chain`); :func:`verify` checks the chains, against a remembered
:class:`Head` (``open_sqlite(..., head_file=...)``) to catch a cut-off tail too.
"""

from .audit import Problem, VerifyReport, read_head_file, verify
from .backends import describe_location, is_database_url, open_store
from .chain import GENESIS, Head
from .copy import CopyReport, copy_log
from .postgres import PostgresRecorder, open_postgres
from .postgres_lease import FencedError, Lease, LeaseHeldError
from .recorder import (
    ANY_VERSION,
    NO_STREAM,
    ConcurrencyError,
    EventStoreError,
    HeadMismatchError,
    NewEvent,
    Recorder,
    ScannedEvent,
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
    "GENESIS",
    "NO_STREAM",
    "ConcurrencyError",
    "CopyReport",
    "EventStoreError",
    "FencedError",
    "Head",
    "HeadMismatchError",
    "Lease",
    "LeaseHeldError",
    "NewEvent",
    "PostgresRecorder",
    "Problem",
    "Recorder",
    "SQLRecorder",
    "SQLiteRecorder",
    "ScannedEvent",
    "SchemaTooNewError",
    "StorageError",
    "StoreClosedError",
    "StoredEvent",
    "VerifyReport",
    "WriterStats",
    "copy_log",
    "describe_location",
    "is_database_url",
    "open_postgres",
    "open_sqlite",
    "open_store",
    "read_head_file",
    "verify",
]
