"""Subscriptions: history from a position, then live events, never skipped or repeated."""

from __future__ import annotations

import asyncio
import contextlib
from pathlib import Path

from eventstore import ANY_VERSION, NewEvent, SQLiteRecorder, StoredEvent
from migrations import open_sqlite


def ev(n: int) -> NewEvent:
    return NewEvent("test.Event", f"payload-{n}".encode())


async def collect(store: SQLiteRecorder, after_seq: int, until_seq: int) -> list[StoredEvent]:
    """Subscribe after ``after_seq`` and take events until ``until_seq`` is seen."""
    seen: list[StoredEvent] = []
    async with contextlib.aclosing(store.subscribe(after_seq=after_seq)) as events:
        async for event in events:
            seen.append(event)
            if event.seq >= until_seq:
                break
    return seen


async def test_catches_up_history_then_follows_live_appends(store: SQLiteRecorder) -> None:
    for i in range(30):
        await store.append(f"s{i % 3}", [ev(i)], ANY_VERSION)
    subscriber = asyncio.create_task(collect(store, after_seq=10, until_seq=230))

    async def appender(index: int) -> None:
        for i in range(20):
            await store.append(f"live{index}", [ev(i)], i)
            await asyncio.sleep(0)

    await asyncio.gather(*(appender(i) for i in range(10)))
    seen = await asyncio.wait_for(subscriber, 10)
    assert [e.seq for e in seen] == list(range(11, 231))
    assert seen == (await store.read_all(after_seq=10))


async def test_live_events_arrive_as_they_commit(store: SQLiteRecorder) -> None:
    events = store.subscribe()
    try:
        for i in range(5):
            stored = await store.append("s", [ev(i), ev(i + 10)], ANY_VERSION)
            # Each batch is delivered right after its append returned.
            got = [await asyncio.wait_for(anext(events), 5) for _ in range(2)]
            assert got == stored
    finally:
        await events.aclose()


async def test_slow_subscriber_falls_back_to_the_table(db_path: Path) -> None:
    # A buffer of 5 events overflows at once: the subscriber must re-read the table.
    async with await open_sqlite(db_path, subscriber_buffer=5) as store:
        await store.append("s", [ev(0)], ANY_VERSION)
        seen: list[int] = []
        async with contextlib.aclosing(store.subscribe()) as events:
            async for event in events:
                seen.append(event.seq)
                if event.seq == 1:
                    # While the subscriber is busy, many batches commit.
                    await asyncio.gather(
                        *(store.append(f"t{i}", [ev(i)] * 3, ANY_VERSION) for i in range(40))
                    )
                if event.seq == 121:
                    break
        assert seen == list(range(1, 122))


async def test_several_subscribers_from_different_positions(store: SQLiteRecorder) -> None:
    await store.append("s", [ev(i) for i in range(10)], ANY_VERSION)
    tasks = [asyncio.create_task(collect(store, after, 25)) for after in (0, 5, 10, 24)]
    for i in range(15):
        await store.append("t", [ev(i)], ANY_VERSION)
    results = await asyncio.wait_for(asyncio.gather(*tasks), 10)
    for after, seen in zip((0, 5, 10, 24), results, strict=True):
        assert [e.seq for e in seen] == list(range(after + 1, 26))


async def test_subscription_ends_when_the_store_closes(db_path: Path) -> None:
    store = await open_sqlite(db_path)
    await store.append("s", [ev(1)], ANY_VERSION)
    seen: list[int] = []
    caught_up = asyncio.Event()

    async def consume() -> None:
        async for event in store.subscribe():
            seen.append(event.seq)
            caught_up.set()

    task = asyncio.create_task(consume())
    await asyncio.wait_for(caught_up.wait(), 5)  # subscribed, and waiting for live events
    await store.close()
    await asyncio.wait_for(task, 5)  # Ends by itself, without being cancelled.
    assert seen == [1]


async def test_end_subscriptions_ends_every_subscription_and_the_store_goes_on(
    store: SQLiteRecorder,
) -> None:
    await store.append("s", [ev(1)], ANY_VERSION)
    seen: list[int] = []
    first = asyncio.Event()

    async def consume() -> None:
        async for event in store.subscribe():
            seen.append(event.seq)
            first.set()

    task = asyncio.create_task(consume())
    await asyncio.wait_for(first.wait(), 5)
    store.end_subscriptions()
    await asyncio.wait_for(task, 5)  # Ends by itself, without being cancelled.
    assert seen == [1]
    # A later subscription ends at once (a stopping server takes no new live streams),
    # while the store still appends and reads.
    assert [e.seq async for e in store.subscribe()] == []
    await store.append("s", [ev(2)], ANY_VERSION)
    assert [e.seq for e in await store.read_all()] == [1, 2]
