"""The executive's event log: append-only streams of opaque events, with group commit.

The package knows nothing of operations or protobuf: an event is a type name and bytes.
:mod:`eventstore.recorder` defines the interface, :func:`open_sqlite` opens the SQLite
backend, :func:`open_postgres` the PostgreSQL one, and :func:`open_store` either from a
path or a URL, each upgrading the schema with the migrations its caller hands in (the
package imports nothing of the project; ``migrations.open_sqlite``, ``open_postgres`` and
``open_store`` pass the project's)::

    async with await open_sqlite("executive.db", migrate=upgrade_to_head) as store:
        await store.append("op-1", [NewEvent("op.Created", b"...")], NO_STREAM)

Every event is hash-chained to the previous one of the log and of its stream
(:mod:`eventstore.chain`); :func:`verify` checks the chains, against a remembered
:class:`Head` (``open_sqlite(..., head_file=...)``) to catch a cut-off tail too.

The SQL backends (SQLAlchemy, aiosqlite, asyncpg) are imported when first named, so that a
program that only handles events (a command-line client reading them over gRPC) loads none.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from .audit import Problem, VerifyReport, read_head_file, verify
from .chain import GENESIS, Head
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

if TYPE_CHECKING:
    from .backends import describe_location, is_database_url, open_store
    from .copy import CopyReport, copy_log
    from .postgres import PostgresRecorder, open_postgres
    from .sql import Migrate, SQLRecorder
    from .sqlite import SQLiteRecorder, open_sqlite
    from .writer import WriterStats

# Name -> the module that defines it, imported on first use (PEP 562).
_BACKEND = {
    "describe_location": ".backends",
    "is_database_url": ".backends",
    "open_store": ".backends",
    "CopyReport": ".copy",
    "copy_log": ".copy",
    "PostgresRecorder": ".postgres",
    "open_postgres": ".postgres",
    "Migrate": ".sql",
    "SQLRecorder": ".sql",
    "SQLiteRecorder": ".sqlite",
    "open_sqlite": ".sqlite",
    "WriterStats": ".writer",
}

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
    "Migrate",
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


def __getattr__(name: str) -> object:
    if name not in _BACKEND:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(_BACKEND[name], __name__), name)
    globals()[name] = value
    return value
