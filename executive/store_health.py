"""Whether the log can be written, and what waits for it to be writable again.

One `StoreHealth` per executive. An append that fails because the store cannot write (disk
full, I/O errors, a closed or lost connection) marks the store down: from then on commands are
answered UNAVAILABLE at once (naming the store's error), nothing new starts (every start is an
append first), queries keep answering from committed state, and the gRPC health service says
NOT_SERVING. A probe appends the record of the outage (`StoreOutageEnded`) with backoff until
the store takes it; then the store is up again and everything waiting for it (held skill
results, runs whose next step could not be recorded) carries on from the log.

Errors are sorted here, in one place:

- `unavailable`: the store could not write (`StorageError`, `StoreClosedError`); retried.
- `refused`: the store refused this append for what it is (an expected-version conflict, or a
  request it cannot take); the caller decides again from the log, and is not retried as is.
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Callable

from executive_pb.executive.v1 import events_pb2 as ev
from google.protobuf import timestamp_pb2

from eventstore import ANY_VERSION, ConcurrencyError, Recorder, StorageError, StoreClosedError
from executive import codec
from executive.errors import StoreUnavailableError
from executive.streams import EXECUTIVE_STREAM

log = logging.getLogger("executive.store")

Clock = Callable[[], timestamp_pb2.Timestamp]

FIRST_BACKOFF = 0.05  # seconds
MAX_BACKOFF = 2.0


def cannot_write(exc: BaseException) -> bool:
    """Whether `exc` says the store cannot write at all (rather than refusing one append)."""
    return isinstance(exc, StorageError | StoreClosedError)


def refused(exc: BaseException) -> bool:
    """Whether `exc` refuses one append for what it is (retrying it as is cannot succeed)."""
    return isinstance(exc, ConcurrencyError | ValueError)


class StoreHealth:
    """The writability of one log, shared by everything that appends to it."""

    def __init__(self, store: Recorder, clock: Clock) -> None:
        self._store = store
        self._clock = clock
        self._up = asyncio.Event()
        self._up.set()
        self._error = ""
        self._began: timestamp_pb2.Timestamp | None = None
        self._failed_writes = 0
        self._probe: asyncio.Task[None] | None = None
        self._listeners: list[Callable[[bool], None]] = []
        self._closed = False

    @property
    def up(self) -> bool:
        return self._up.is_set()

    @property
    def error(self) -> str:
        """The error that began the current outage ("" while the store is up)."""
        return self._error

    def on_change(self, listener: Callable[[bool], None]) -> None:
        """Call `listener(up)` whenever the store goes down or comes back."""
        self._listeners.append(listener)

    def check(self) -> None:
        """Raise StoreUnavailableError while the store is down (what commands do first)."""
        if not self.up:
            raise StoreUnavailableError(self._error)

    def failed(self, exc: BaseException) -> None:
        """An append failed because the store cannot write: down until the probe succeeds."""
        self._failed_writes += 1
        if not self.up or self._closed:
            return
        self._error = f"{type(exc).__name__}: {exc}"
        self._began = self._clock()
        self._up.clear()
        log.error("the event log cannot be written (%s); retrying with backoff", self._error)
        self._notify(False)
        self._probe = asyncio.create_task(self._probe_until_up(), name="store-probe")

    async def writable(self) -> None:
        """Wait until the store can be written (at once while it is up)."""
        await self._up.wait()

    async def close(self) -> None:
        """Stop probing (the executive is stopping; what was not written stays unwritten)."""
        self._closed = True
        if self._probe is not None:
            self._probe.cancel()
            await asyncio.gather(self._probe, return_exceptions=True)

    async def _probe_until_up(self) -> None:
        delay = FIRST_BACKOFF
        while True:
            await asyncio.sleep(delay)
            assert self._began is not None
            record = ev.StoreOutageEnded(
                error=self._error,
                began=self._began,
                at=self._clock(),
                failed_writes=self._failed_writes,
            )
            try:
                await self._store.append(EXECUTIVE_STREAM, codec.encode_all([record]), ANY_VERSION)
            except Exception as exc:
                self._failed_writes += 1
                if not cannot_write(exc):
                    log.exception("the store probe was refused")
                delay = min(delay * 2, MAX_BACKOFF)
                continue
            log.warning("the event log can be written again (down since: %s)", self._error)
            self._error, self._began, self._failed_writes = "", None, 0
            self._up.set()
            self._notify(True)
            return

    def _notify(self, up: bool) -> None:
        for listener in self._listeners:
            listener(up)
