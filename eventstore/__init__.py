"""The executive's event log: append-only streams of opaque events, with group commit.

The package knows nothing of operations or protobuf: an event is a type name and bytes.
:mod:`eventstore.recorder` defines the interface, :func:`open_sqlite` opens the SQLite
backend, upgrading the schema with the migrations its caller hands in (the package imports
nothing of the project; ``migrations.open_sqlite`` passes the project's)::

    async with await open_sqlite("executive.db", migrate=upgrade_to_head) as store:
        await store.append("op-1", [NewEvent("op.Created", b"...")], NO_STREAM)

Every event is hash-chained to the previous one of the log and of its stream
(:mod:`eventstore.chain`); :func:`verify` checks the chains, against a remembered
:class:`Head` (``open_sqlite(..., head_file=...)``) to catch a cut-off tail too.

The SQL backend (SQLAlchemy, aiosqlite) is imported when first named, so that a program that
only handles events (a command-line client reading them over gRPC) does not load it.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from .audit import Problem, VerifyReport, read_head_file, verify
from .chain import GENESIS, Head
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
    from .sql import SQLRecorder
    from .sqlite import SQLiteRecorder, open_sqlite
    from .writer import WriterStats

# Name -> the module that defines it, imported on first use (PEP 562).
_BACKEND = {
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
    "EventStoreError",
    "Head",
    "HeadMismatchError",
    "NewEvent",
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
    "open_sqlite",
    "read_head_file",
    "verify",
]


def __getattr__(name: str) -> object:
    if name not in _BACKEND:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(_BACKEND[name], __name__), name)
    globals()[name] = value
    return value
