"""Appending and reading: streams, the global sequence, payloads."""

from __future__ import annotations

import asyncio
from datetime import UTC, datetime, timedelta
from pathlib import Path

import pytest
from es_helpers import raw_rows
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from eventstore import NO_STREAM, NewEvent, SQLiteRecorder, StoredEvent
from migrations import open_sqlite


def ev(n: int, type_: str = "test.Event") -> NewEvent:
    return NewEvent(type_, f"payload-{n}".encode())


async def test_append_then_read_stream(store: SQLiteRecorder) -> None:
    before = datetime.now(UTC)
    stored = await store.append("s", [ev(1), ev(2, "test.Other"), ev(3)], NO_STREAM)
    after = datetime.now(UTC)

    assert [(e.seq, e.stream, e.version, e.type, e.data) for e in stored] == [
        (1, "s", 1, "test.Event", b"payload-1"),
        (2, "s", 2, "test.Other", b"payload-2"),
        (3, "s", 3, "test.Event", b"payload-3"),
    ]
    # One commit, one timestamp, taken while the append was in flight (µs precision).
    assert len({e.recorded_at for e in stored}) == 1
    assert before - timedelta(microseconds=1) <= stored[0].recorded_at <= after
    assert stored[0].recorded_at.tzinfo is not None

    assert await store.read_stream("s") == stored
    assert await store.read_stream("s", from_version=2) == stored[1:]
    assert await store.read_stream("s", from_version=4) == []
    assert await store.read_stream("absent") == []
    assert await store.stream_version("s") == 3
    assert await store.stream_version("absent") == 0


async def test_one_global_sequence_and_versions_per_stream(store: SQLiteRecorder) -> None:
    await store.append("a", [ev(1)], NO_STREAM)
    await store.append("b", [ev(2), ev(3)], NO_STREAM)
    await store.append("a", [ev(4)], 1)
    await store.append("c", [ev(5)], NO_STREAM)
    await store.append("b", [ev(6)], 2)

    log = await store.read_all()
    assert [(e.seq, e.stream, e.version) for e in log] == [
        (1, "a", 1),
        (2, "b", 1),
        (3, "b", 2),
        (4, "a", 2),
        (5, "c", 1),
        (6, "b", 3),
    ]
    assert [e.data for e in log] == [f"payload-{n}".encode() for n in range(1, 7)]
    assert [e.seq for e in await store.read_stream("b")] == [2, 3, 6]
    assert await store.list_streams() == [("a", 2), ("b", 3), ("c", 1)]
    assert await store.head_seq() == 6


async def test_read_all_from_position_with_limit(store: SQLiteRecorder) -> None:
    for i in range(10):
        await store.append(f"s{i % 3}", [ev(i)], -1)

    assert [e.seq for e in await store.read_all(after_seq=4)] == [5, 6, 7, 8, 9, 10]
    assert [e.seq for e in await store.read_all(after_seq=4, limit=3)] == [5, 6, 7]
    assert [e.seq for e in await store.read_all(limit=2)] == [1, 2]
    assert await store.read_all(after_seq=10) == []
    assert await store.read_all(after_seq=3, limit=0) == []
    with pytest.raises(ValueError):
        await store.read_all(limit=-1)


async def test_empty_log(store: SQLiteRecorder) -> None:
    assert await store.read_all() == []
    assert await store.head_seq() == 0
    assert await store.list_streams() == []


async def test_reopened_store_continues_the_sequence(db_path: Path) -> None:
    async with await open_sqlite(db_path) as first:
        await first.append("a", [ev(1), ev(2)], NO_STREAM)
        await first.append("b", [ev(3)], NO_STREAM)
    async with await open_sqlite(db_path) as second:
        # The writer's caches start empty: versions and head come from the file.
        stored = await second.append("a", [ev(4)], 2)
        assert [(e.seq, e.version) for e in stored] == [(4, 3)]
        assert [e.seq for e in await second.read_all()] == [1, 2, 3, 4]


async def test_bad_arguments_are_refused(store: SQLiteRecorder) -> None:
    with pytest.raises(ValueError):
        await store.append("", [ev(1)], NO_STREAM)
    with pytest.raises(ValueError):
        await store.append("s", [ev(1)], -2)
    with pytest.raises(TypeError):
        await store.append("s", [NewEvent("t", "text")], NO_STREAM)  # type: ignore[arg-type]
    assert await store.read_all() == []


# Payloads: any bytes (NUL, invalid UTF-8, empty) and any type name come back exactly.
payloads = st.lists(
    st.tuples(st.text(min_size=1, max_size=40), st.binary(max_size=300)), min_size=1, max_size=8
)


def test_payloads_round_trip_byte_exact(db_path: Path) -> None:
    loop = asyncio.new_event_loop()
    store = loop.run_until_complete(open_sqlite(db_path))
    streams = iter(range(10**6))
    try:

        @settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
        @given(payloads)
        def check(items: list[tuple[str, bytes]]) -> None:
            stream = f"p{next(streams)}"
            batch = [NewEvent(type_, data) for type_, data in items]
            stored = loop.run_until_complete(store.append(stream, batch, NO_STREAM))
            read = loop.run_until_complete(store.read_stream(stream))
            assert read == stored
            assert [(e.type, e.data) for e in read] == items
            assert all(type(e.data) is bytes for e in read)

        check()
        # What is in the file, read without the store: the same bytes, stored as BLOBs.
        rows = raw_rows(db_path, "type, data, typeof(data)")
        assert {kind for _, _, kind in rows} == {"blob"}
        everything = loop.run_until_complete(store.read_all())
        assert [(e.type, e.data) for e in everything] == [(t, d) for t, d, _ in rows]
    finally:
        loop.run_until_complete(store.close())
        loop.close()


async def test_returned_events_equal_what_is_read_back(store: SQLiteRecorder) -> None:
    results = await asyncio.gather(
        *(store.append(f"s{i}", [ev(i), ev(i + 100)], NO_STREAM) for i in range(30))
    )
    returned: list[StoredEvent] = sorted((e for r in results for e in r), key=lambda e: e.seq)
    assert returned == await store.read_all()
