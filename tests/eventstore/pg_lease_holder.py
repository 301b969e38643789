"""A lease holder process for the PostgreSQL lease tests.

    python tests/eventstore/pg_lease_holder.py URL TTL

takes the lease "executive" as owner "holder", fences its store with it, and appends one
event to stream "holder" every 20 ms, renewing the lease every TTL / 4 seconds. It prints
"ready EPOCH" once it holds the lease, "appended SEQ" after each commit, and, when its
append or renewal is refused because the lease was taken over, "fenced" and exits 3.
"""

from __future__ import annotations

import asyncio
import sys
import time

from eventstore import ANY_VERSION, FencedError, NewEvent, StorageError
from migrations import open_postgres


async def hold(url: str, ttl: float) -> int:
    async with await open_postgres(url, stalled_transaction_timeout=1.0) as store:
        lease = await store.acquire_lease("executive", "holder", ttl)
        store.fence(lease)
        print(f"ready {lease.epoch}", flush=True)
        renewed = time.monotonic()
        while True:
            try:
                if time.monotonic() - renewed > ttl / 4:
                    lease = await store.renew_lease(lease, ttl)
                    renewed = time.monotonic()
                stored = await store.append("holder", [NewEvent("test.Held", b"")], ANY_VERSION)
                print(f"appended {stored[0].seq}", flush=True)
            except FencedError:
                print("fenced", flush=True)
                return 3
            except StorageError as exc:  # the server ended a stalled transaction: go on
                print(f"storage error {exc!r}"[:200], flush=True)
            await asyncio.sleep(0.02)


if __name__ == "__main__":
    sys.exit(asyncio.run(hold(sys.argv[1], float(sys.argv[2]))))
