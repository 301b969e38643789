"""A real SQLite log that fails one chosen append, the way real stores fail.

`FaultyLog` wraps an open store and, once armed, fails the Nth append to an operation stream
in one of these flavours:

- ``before``: the append raises a StorageError and writes nothing (an I/O error, a full disk);
- ``after``: the append commits, then raises a StorageError (the connection died during
  COMMIT: the caller cannot tell whether it was written);
- ``closed``: the append raises StoreClosedError and writes nothing;
- ``conflict``: the append raises ConcurrencyError and writes nothing (the store refuses it).

Everything else goes to the real store unchanged.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from eventstore import (
    ConcurrencyError,
    NewEvent,
    Recorder,
    StorageError,
    StoreClosedError,
    StoredEvent,
)

FLAVOURS = ("before", "after", "closed", "conflict")


class FaultyLog:
    def __init__(self, store: Recorder, flavour: str = "before", fail_at: int = -1) -> None:
        assert flavour in FLAVOURS
        self._store = store
        self.flavour = flavour
        self.fail_at = fail_at
        self.armed = False
        self.appends = 0  # appends to operation streams since arming
        self.failed: list[str] = []  # what was injected, for the assertions

    def arm(self) -> None:
        self.armed, self.appends = True, 0

    def __getattr__(self, name: str) -> Any:
        return getattr(self._store, name)

    async def append(
        self, stream: str, events: Sequence[NewEvent], expected_version: int
    ) -> list[StoredEvent]:
        if not (self.armed and stream.startswith("operation-")):
            return await self._store.append(stream, events, expected_version)
        n, self.appends = self.appends, self.appends + 1
        if n != self.fail_at:
            return await self._store.append(stream, events, expected_version)
        self.failed.append(f"{self.flavour} at append {n}: {[e.type for e in events]}")
        if self.flavour == "after":
            await self._store.append(stream, events, expected_version)
            raise StorageError("append failed: injected: connection lost during COMMIT")
        if self.flavour == "closed":
            raise StoreClosedError("injected: the store is closed")
        if self.flavour == "conflict":
            raise ConcurrencyError(stream, expected_version, expected_version + 1)
        raise StorageError("append failed: injected: disk I/O error")
