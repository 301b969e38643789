"""Global order without gaps on PostgreSQL, with many writers on one log.

Writers on separate connections (stores in this process) and in separate processes
(``pg_writer.py``) append at once, while a slow raw writer holds the append lock across
a pause before it commits or rolls back. Followers read the global sequence the ways the
executive does (a subscription on a store that does not write, one on a store that
does, and a poller of ``read_all(after_seq=last)`` as ``log tail -f --db`` is), and each
must see every committed event exactly once, in seq order.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import sys
from collections.abc import Iterator
from pathlib import Path

import asyncpg
import pytest

from eventstore import (
    ANY_VERSION,
    NO_STREAM,
    ConcurrencyError,
    NewEvent,
    SQLRecorder,
    StoredEvent,
    verify,
)
from eventstore.chain import GENESIS, link
from migrations import open_postgres
from tests import pg

WRITER = Path(__file__).with_name("pg_writer.py")
PROCESSES, PROCESS_TASKS, PROCESS_APPENDS = 3, 4, 30
STORES, STORE_TASKS, STORE_MIN_APPENDS = 3, 6, 20


@pytest.fixture
def url() -> Iterator[str]:
    with pg.temporary_database() as database:
        yield database


END = "test.End"  # The last event of the test's log: followers stop at it.


async def follow_subscription(store: SQLRecorder, seen: list[StoredEvent]) -> None:
    async with contextlib.aclosing(store.subscribe()) as events:
        async for event in events:
            seen.append(event)
            if event.type == END:
                return


async def follow_table(store: SQLRecorder, seen: list[StoredEvent]) -> None:
    last = 0
    while not seen or seen[-1].type != END:
        page = await store.read_all(after_seq=last, limit=50)
        seen.extend(page)
        if page:
            last = page[-1].seq
        else:
            await asyncio.sleep(0.005)


class _RollBack(Exception):
    pass


async def test_followers_see_every_committed_event_once_in_order(url: str) -> None:
    readers = await open_postgres(url)
    writers = [await open_postgres(url) for _ in range(STORES)]
    await readers.append("start", [NewEvent("test.Start", b"")], NO_STREAM)
    try:
        seen: dict[str, list[StoredEvent]] = {"quiet": [], "writing": [], "table": []}
        followers = [
            asyncio.create_task(follow_subscription(readers, seen["quiet"])),
            asyncio.create_task(follow_subscription(writers[0], seen["writing"])),
            asyncio.create_task(follow_table(readers, seen["table"])),
        ]
        processes = [
            await asyncio.create_subprocess_exec(
                sys.executable,
                str(WRITER),
                url,
                f"p{i}",
                str(PROCESS_TASKS),
                str(PROCESS_APPENDS),
                stdout=asyncio.subprocess.PIPE,
            )
            for i in range(PROCESSES)
        ]
        outputs = asyncio.gather(*(p.communicate() for p in processes))
        stop = asyncio.Event()
        committed: list[StoredEvent] = []

        async def appender(store: SQLRecorder, name: str) -> None:
            n = 0
            while n < STORE_MIN_APPENDS or not stop.is_set():
                n += 1
                events = [
                    NewEvent("test.Order", f"{name} {n} {k}".encode()) for k in range(n % 3 + 1)
                ]
                stream = "shared" if n % 4 == 3 else name
                committed.extend(await store.append(stream, events, ANY_VERSION))

        appenders = [
            asyncio.create_task(appender(store, f"s{s}-{t}"))
            for s, store in enumerate(writers)
            for t in range(STORE_TASKS)
        ]
        raw = asyncio.create_task(slow_raw_writer(url, stop))
        results = await asyncio.wait_for(outputs, 90)
        stop.set()
        await asyncio.wait_for(asyncio.gather(*appenders), 30)
        raw_committed = await asyncio.wait_for(raw, 30)
        await writers[-1].append("end", [NewEvent(END, b"")], NO_STREAM)
        await asyncio.wait_for(asyncio.gather(*followers), 30)

        assert all(p.returncode == 0 for p in processes)
        from_processes = [tuple(e) for out, _ in results for e in json.loads(out)]
        log = await readers.read_all()
        total = len(log)
        assert [e.seq for e in log] == list(range(1, total + 1))
        # Everything every writer was told is committed is in the log, where it was told.
        by_seq = {e.seq: (e.seq, e.stream, e.version) for e in log}
        told = from_processes + [(e.seq, e.stream, e.version) for e in committed]
        assert len(told) == len(set(told))
        assert all(by_seq[t[0]] == t for t in told)
        raw_in_log = [e for e in log if e.stream == "raw"]
        assert len(raw_in_log) == raw_committed > 0
        # Nothing else (the first and the last event), nothing rolled back.
        assert total == 2 + len(told) + raw_committed
        for name, events in seen.items():
            assert [e.seq for e in events] == list(range(1, total + 1)), name
            assert events == log, name
        report = await verify(readers)
        assert report.ok and report.checked == total, report
        assert {e.stream for e in log} >= {"shared", "raw", "p0-0", "s0-0"}
    finally:
        for store in [readers, *writers]:
            await store.close()


async def slow_raw_writer(url: str, stop: asyncio.Event) -> int:
    """Appends as the backend does (the lock, the head read under it, a hash-chained
    insert) but pauses with the lock held before it ends; every other transaction rolls
    back. Returns how many events it committed."""
    connection = await asyncpg.connect(pg.plain_dsn(url))
    committed, attempt = 0, 0
    try:
        while not stop.is_set():
            attempt += 1
            with contextlib.suppress(_RollBack):
                async with connection.transaction():
                    await _insert_raw(connection, attempt)
                    await asyncio.sleep(0.03)  # Later seqs wait: this one commits late.
                    if attempt % 2:
                        raise _RollBack
                committed += 1
    finally:
        await connection.close()
    return committed


async def _insert_raw(connection: asyncpg.Connection, attempt: int) -> None:
    await connection.execute("LOCK TABLE events IN EXCLUSIVE MODE")
    head = await connection.fetchrow("SELECT seq, hash FROM events ORDER BY seq DESC LIMIT 1")
    seq, previous = (head["seq"], head["hash"]) if head else (0, GENESIS)
    last = await connection.fetchrow(
        "SELECT version, hash FROM events WHERE stream = 'raw' ORDER BY version DESC LIMIT 1"
    )
    version, in_stream = (last["version"], last["hash"]) if last else (0, GENESIS)
    data, at = f"raw {attempt}".encode(), 1_700_000_000_000_000 + attempt
    digest = link(previous, in_stream, seq + 1, b"raw", version + 1, b"test.Raw", at, data)
    await connection.execute(
        "INSERT INTO events VALUES ($1, 'raw', $2, 'test.Raw', $3, $4, $5)",
        seq + 1,
        version + 1,
        data,
        at,
        digest,
    )


async def test_stores_on_one_database_see_each_others_versions(url: str) -> None:
    async with await open_postgres(url) as first, await open_postgres(url) as second:
        await first.append("s", [NewEvent("t", b"1")], NO_STREAM)
        # The second store never saw "s": it learns its version under the lock.
        stored = await second.append("s", [NewEvent("t", b"2")], 1)
        assert [(e.seq, e.version) for e in stored] == [(2, 2)]
        # The first store's cache of "s" is stale now: it is dropped, and the conflict
        # is decided against the database, not the cache.
        with pytest.raises(ConcurrencyError) as caught:
            await first.append("s", [NewEvent("t", b"3")], 1)
        assert caught.value.actual_version == 2
        assert [e.seq for e in await first.append("s", [NewEvent("t", b"3")], 2)] == [3]
        assert (await verify(first)).ok
