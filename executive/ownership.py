"""One active executive per shared log: the log's lease, a standby that waits for it, and
stopping when it is lost.

Executives that share a PostgreSQL log (``serve --db postgresql+asyncpg://... --lease-ttl
S``) take turns: the one holding the lease ``executive`` serves and appends, with its store
fenced by the lease's epoch (``eventstore.postgres_lease``); the others wait as standbys
and take the lease once it expires (its holder died, or froze). The new holder then starts
as after a crash: it reads the log only now, so it sees every event the old holder will ever
have committed, and recovers the interrupted runs as ``--on-recovery`` says (suspend by
default: a robot never moves after a failover until an operator resumes it). An old holder
that wakes finds its appends refused and its renewal failing; it stops.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import os
import secrets
import socket
from collections.abc import Callable

from eventstore import (
    FencedError,
    Lease,
    LeaseHeldError,
    PostgresRecorder,
    Recorder,
    StorageError,
)

__all__ = ["LOG_LEASE", "LeaseKeeper", "default_owner", "take_log_lease"]

LOG_LEASE = "executive"
"""The lease whose holder may append to the log."""

log = logging.getLogger("executive")


def default_owner() -> str:
    """This process as a lease owner: host, pid and a nonce (a restarted executive is a new
    owner, so it never inherits a lease its previous run held)."""
    return f"{socket.gethostname()}:{os.getpid()}:{secrets.token_hex(3)}"


class LeaseKeeper:
    """Renews the log's lease every third of its time to live; calls ``on_lost`` (once)
    when it was taken over, or when a fenced append found it so."""

    def __init__(
        self, store: PostgresRecorder, lease: Lease, ttl: float, on_lost: Callable[[str], None]
    ) -> None:
        self.lease = lease
        self._store = store
        self._ttl = ttl
        self._on_lost = on_lost
        self._lost = False
        store.fence(lease, on_lost=lambda error: self._lose(str(error)))
        self._task = asyncio.create_task(self._renew(), name="executive-lease")

    def _lose(self, why: str) -> None:
        if not self._lost:
            self._lost = True
            log.error("lost the log's lease: %s; stopping", why)
            self._on_lost(why)

    async def _renew(self) -> None:
        while True:
            await asyncio.sleep(self._ttl / 3)
            try:
                self.lease = await self._store.renew_lease(self.lease, self._ttl)
            except FencedError as exc:
                self._lose(str(exc))
                return
            except StorageError as exc:  # the database away for a moment: try again
                log.warning("could not renew the log's lease: %s", exc)

    async def release(self) -> None:
        """Stop renewing and hand the lease over at once (a graceful stop)."""
        self._task.cancel()
        with contextlib.suppress(asyncio.CancelledError):
            await self._task
        if not self._lost:
            with contextlib.suppress(StorageError):
                await self._store.release_lease(self.lease)


async def take_log_lease(
    store: Recorder, ttl: float, owner: str, on_lost: Callable[[str], None]
) -> LeaseKeeper:
    """Wait until this executive holds the log's lease (as a standby while another does),
    fence the store with it and keep it renewed.

    Raises:
        ValueError: The log is not on PostgreSQL (a SQLite file has one writer anyway).
    """
    if not isinstance(store, PostgresRecorder):
        raise ValueError("--lease-ttl needs a PostgreSQL log (postgresql+asyncpg://...)")
    said = False
    while True:
        try:
            lease = await store.acquire_lease(LOG_LEASE, owner, ttl)
        except LeaseHeldError as exc:
            if not said:
                holder = exc.lease.owner
                print(f"standby: the log is served by {holder}; waiting for its lease", flush=True)
                said = True
            await asyncio.sleep(min(ttl / 4, 0.5))
            continue
        log.info("holding the log's lease as %s (epoch %d)", owner, lease.epoch)
        return LeaseKeeper(store, lease, ttl, on_lost)
