"""copy_log: a whole log into an empty one of another backend, as stored, verified."""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import AsyncIterator
from pathlib import Path

import pytest
from conftest import Log

from eventstore import ANY_VERSION, NewEvent, SQLRecorder, StoredEvent, copy_log
from migrations import open_postgres, open_sqlite
from tests import pg


@contextlib.asynccontextmanager
async def other_backend(log: Log, tmp_path: Path) -> AsyncIterator[SQLRecorder]:
    """An empty log on the other kind of database than ``log``'s."""
    if log.postgres:
        async with await open_sqlite(tmp_path / "copy.db") as store:
            yield store
        return
    with pg.temporary_database() as url:
        async with await open_postgres(url) as store:
            yield store


async def test_a_copy_is_the_same_log_and_verifies(
    store: SQLRecorder, log: Log, tmp_path: Path
) -> None:
    for i in range(30):
        await store.append(f"s{i % 4}", [NewEvent("t", bytes([i]) * i)] * (i % 3 + 1), ANY_VERSION)
    original = await store.read_all()
    async with other_backend(log, tmp_path) as target:
        seen: list[StoredEvent] = []

        async def follow() -> None:
            async with contextlib.aclosing(target.subscribe()) as events:
                async for event in events:
                    seen.append(event)
                    if event.seq == len(original):
                        return

        follower = asyncio.create_task(follow())
        await asyncio.sleep(0.05)  # subscribed before the copy
        report = await copy_log(store, target, page_size=7)
        assert report.ok and report.events == len(original), report
        assert report.copy.head == report.source.head == await store.head()
        assert await target.read_all() == original  # seq, time and hash as stored
        await asyncio.wait_for(follower, 10)
        assert seen == original
        # The copy goes on where the original ended.
        more = await target.append("s0", [NewEvent("t", b"next")], ANY_VERSION)
        assert more[0].seq == len(original) + 1
        assert (await target.verify()).ok
        # Not into a log that has events: nothing is written.
        with pytest.raises(ValueError, match="not empty"):
            await copy_log(store, target)
        assert await target.head_seq() == len(original) + 1
