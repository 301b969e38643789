"""Leases with fencing epochs on PostgreSQL: one writer at a time for a name, provably.

Several executives may share one log; a lease says which of them may append (its
*owner*) until when. Each takeover raises the lease's *epoch*, the fencing token. A store
fenced with a lease (:meth:`eventstore.PostgresRecorder.fence`) checks, inside every
append's own transaction and after the append lock, that the lease still has its epoch;
otherwise the append is refused with :class:`FencedError`, nothing of it is written,
and the store refuses every later append. So an owner that was paused or cut off past
its lease's expiry (a GC pause, SIGSTOP, a partition) cannot append once another has
taken over, however late it wakes: the check and the append are one transaction.

Takeovers also take the append lock (``LOCK TABLE events IN EXCLUSIVE MODE``), so they
wait for an append in flight and every append that commits after a takeover saw the new
epoch: the new owner, reading the log after taking over, sees every event the old owner
will ever have written.

Times are the database server's (``clock_timestamp()``), so owners on machines with
different clocks agree on when a lease expires; a lease is in microseconds since the
epoch, as ``recorded_at`` is.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Final

from .recorder import EventStoreError

__all__ = [
    "FencedError",
    "Lease",
    "LeaseHeldError",
    "acquire",
    "fence_query",
    "read",
    "release",
    "renew",
]

_NOW: Final = "(extract(epoch FROM clock_timestamp()) * 1000000)::bigint"


@dataclass(frozen=True, slots=True)
class Lease:
    """A lease as its holder knows it.

    Attributes:
        name: What it is for (e.g. ``"executive"``: appending to the log).
        owner: Who holds it.
        epoch: The fencing token: 1 for the first owner, one more at every takeover.
        expires_at_us: When it expires unless renewed, on the database's clock
            (microseconds since the epoch).
    """

    name: str
    owner: str
    epoch: int
    expires_at_us: int


class LeaseHeldError(EventStoreError):
    """Another owner holds the lease and it has not expired.

    Attributes:
        lease: The lease as the database has it.
    """

    def __init__(self, lease: Lease) -> None:
        self.lease = lease
        super().__init__(
            f"lease {lease.name!r} is held by {lease.owner!r} (epoch {lease.epoch}) until "
            f"{lease.expires_at_us} µs"
        )

    def __reduce__(self) -> tuple[type[LeaseHeldError], tuple[Lease]]:
        return (type(self), (self.lease,))


class FencedError(EventStoreError):
    """The store's lease was taken over: it may not append any more. Nothing of the
    refused append was written.

    Attributes:
        name: The lease.
        epoch: The epoch the store held.
        current: The lease's epoch now (0 if it is gone).
    """

    def __init__(self, name: str, epoch: int, current: int) -> None:
        self.name = name
        self.epoch = epoch
        self.current = current
        super().__init__(
            f"lease {name!r} was taken over (epoch {current}, this store held {epoch}): "
            f"appends are refused"
        )

    def __reduce__(self) -> tuple[type[FencedError], tuple[str, int, int]]:
        return (type(self), (self.name, self.epoch, self.current))


def _lease(row: Any) -> Lease:
    return Lease(row["name"], row["owner"], row["epoch"], row["expires_at"])


async def read(db: Any, name: str) -> Lease | None:
    """The lease ``name`` as the database has it now (None if never taken)."""
    row = await db.fetchrow(
        "SELECT name, owner, epoch, expires_at FROM leases WHERE name = $1", name
    )
    return None if row is None else _lease(row)


async def acquire(db: Any, name: str, owner: str, ttl_us: int) -> Lease:
    """Take the lease for ``owner`` if it is free, expired or already ``owner``'s.

    Taking it over (from another owner, or again after it expired) raises its epoch;
    renewing one's own live lease keeps it.

    Args:
        db: An asyncpg connection outside any transaction.

    Raises:
        LeaseHeldError: Another owner holds it.
    """
    async with db.transaction():
        # After any append in flight: see the module docstring.
        await db.execute("LOCK TABLE events IN EXCLUSIVE MODE")
        row = await db.fetchrow(
            f"SELECT name, owner, epoch, expires_at, {_NOW} AS now FROM leases "
            "WHERE name = $1 FOR UPDATE",
            name,
        )
        if row is None:
            inserted = await db.fetchrow(
                f"INSERT INTO leases VALUES ($1, $2, 1, {_NOW} + $3) "
                "RETURNING name, owner, epoch, expires_at",
                name,
                owner,
                ttl_us,
            )
            return _lease(inserted)
        live = row["expires_at"] > row["now"]
        if live and row["owner"] != owner:
            raise LeaseHeldError(_lease(row))
        epoch = row["epoch"] if live else row["epoch"] + 1
        updated = await db.fetchrow(
            f"UPDATE leases SET owner = $2, epoch = $3, expires_at = {_NOW} + $4 "
            "WHERE name = $1 RETURNING name, owner, epoch, expires_at",
            name,
            owner,
            epoch,
            ttl_us,
        )
        return _lease(updated)


async def renew(db: Any, lease: Lease, ttl_us: int) -> Lease:
    """Extend ``lease`` by ``ttl_us`` from now, if it still has this epoch (even expired:
    nobody took it over, so its holder never lost it).

    Raises:
        FencedError: It was taken over (the holder must stop appending).
    """
    row = await db.fetchrow(
        f"UPDATE leases SET expires_at = {_NOW} + $3 "
        "WHERE name = $1 AND epoch = $2 "
        "RETURNING name, owner, epoch, expires_at",
        lease.name,
        lease.epoch,
        ttl_us,
    )
    if row is None:
        current = await read(db, lease.name)
        raise FencedError(lease.name, lease.epoch, 0 if current is None else current.epoch)
    return _lease(row)


async def release(db: Any, lease: Lease) -> None:
    """Let ``lease`` expire now (if still this epoch's): a standby may take it at once."""
    await db.execute(
        f"UPDATE leases SET expires_at = {_NOW} WHERE name = $1 AND epoch = $2",
        lease.name,
        lease.epoch,
    )


def fence_query() -> str:
    """The head of the log and the epoch of the lease named ``$1``, in one row: what a
    fenced append reads after taking the append lock (one round trip for both)."""
    return (
        "SELECT e.seq, e.hash, (SELECT epoch FROM leases WHERE name = $1) AS epoch "
        "FROM (SELECT 1) AS one LEFT JOIN events AS e "
        "ON e.seq = (SELECT max(seq) FROM events)"
    )
