"""Optimistic concurrency, atomic appends, group commit and durability before the answer."""

from __future__ import annotations

import asyncio
import sqlite3
from dataclasses import dataclass
from pathlib import Path

import pytest
from es_helpers import raw_execute, raw_rows
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from eventstore import (
    ANY_VERSION,
    NO_STREAM,
    ConcurrencyError,
    NewEvent,
    SQLiteRecorder,
    StorageError,
)
from migrations import open_sqlite


def ev(n: int) -> NewEvent:
    return NewEvent("test.Event", f"payload-{n}".encode())


async def test_wrong_expected_version_names_stream_expected_and_actual(
    store: SQLiteRecorder, db_path: Path
) -> None:
    await store.append("s", [ev(1), ev(2)], NO_STREAM)
    with pytest.raises(ConcurrencyError) as caught:
        await store.append("s", [ev(3)], 1)
    error = caught.value
    assert (error.stream, error.expected_version, error.actual_version) == ("s", 1, 2)
    assert "'s'" in str(error) and "1" in str(error) and "2" in str(error)
    assert len(raw_rows(db_path)) == 2

    with pytest.raises(ConcurrencyError) as caught:
        await store.append("s", [ev(3)], 5)
    assert (caught.value.expected_version, caught.value.actual_version) == (5, 2)
    with pytest.raises(ConcurrencyError) as caught:
        await store.append("new", [ev(3)], 1)
    assert (caught.value.stream, caught.value.actual_version) == ("new", 0)
    assert await store.head_seq() == 2


async def test_no_stream_refuses_an_existing_stream(store: SQLiteRecorder) -> None:
    await store.append("s", [ev(1)], NO_STREAM)
    with pytest.raises(ConcurrencyError) as caught:
        await store.append("s", [ev(2)], NO_STREAM)
    assert (caught.value.expected_version, caught.value.actual_version) == (NO_STREAM, 1)
    assert await store.stream_version("s") == 1


async def test_any_version_appends_to_new_and_existing_streams(store: SQLiteRecorder) -> None:
    first = await store.append("s", [ev(1)], ANY_VERSION)
    second = await store.append("s", [ev(2), ev(3)], ANY_VERSION)
    assert [e.version for e in first + second] == [1, 2, 3]


async def test_empty_append_only_checks_the_version(store: SQLiteRecorder) -> None:
    await store.append("s", [ev(1)], NO_STREAM)
    assert await store.append("s", [], 1) == []
    with pytest.raises(ConcurrencyError):
        await store.append("s", [], 0)
    assert await store.head_seq() == 1


async def test_conflict_in_a_group_commit_fails_alone_and_writes_nothing(
    store: SQLiteRecorder, db_path: Path
) -> None:
    for i in range(10):
        await store.append(f"s{i}", [ev(i)], NO_STREAM)
    batches = store.stats.batches

    # Started in one loop turn, so the writer finds them all queued: one transaction.
    # s3 is appended twice with the same expected version: the second one conflicts,
    # as does s7 with a wrong version.
    requests = [(f"s{i}", [ev(100 + i), ev(200 + i)], 1) for i in range(10)]
    requests[7] = ("s7", [ev(107)], 0)
    requests.insert(5, ("s3", [ev(999), ev(998), ev(997)], 1))
    outcomes = await asyncio.gather(
        *(store.append(*request) for request in requests), return_exceptions=True
    )

    assert store.stats.batches == batches + 1, "expected one group commit"
    errors = [o for o in outcomes if isinstance(o, BaseException)]
    assert len(errors) == 2 and all(isinstance(e, ConcurrencyError) for e in errors)
    assert {(e.stream, e.expected_version, e.actual_version) for e in errors} == {
        ("s3", 1, 3),
        ("s7", 0, 1),
    }
    # The others committed, with gap-free seqs, and nothing of the rejected ones exists.
    log = await store.read_all(after_seq=10)
    assert [e.seq for e in log] == list(range(11, 11 + 2 * 9))
    assert b"payload-999" not in {e.data for e in log}
    assert b"payload-107" not in {e.data for e in log}
    assert {e.stream for e in log} == {f"s{i}" for i in range(10)} - {"s7"}
    assert len(raw_rows(db_path)) == 10 + 18


async def test_failed_commit_writes_nothing_of_the_batch(
    store: SQLiteRecorder, db_path: Path
) -> None:
    await store.append("s", [ev(1)], NO_STREAM)
    # A row the store does not know of takes seq 4: the batch below would write seqs
    # 2..5, so its third row violates the primary key and the transaction must roll
    # back its first two rows too.
    raw_execute(db_path, "INSERT INTO events VALUES (4, 'other', 1, 't', x'00', 0, x'00')")
    with pytest.raises(StorageError) as caught:
        await store.append("s", [ev(2), ev(3), ev(4), ev(5)], 1)
    assert isinstance(caught.value.__cause__, Exception)
    assert [r[0] for r in raw_rows(db_path)] == [1, 4]

    # The writer forgot its caches: the next append is planned from the file again.
    stored = await store.append("s", [ev(2)], 1)
    assert [(e.seq, e.version) for e in stored] == [(5, 2)]


async def test_failed_commit_fails_every_append_of_its_batch(
    store: SQLiteRecorder, db_path: Path
) -> None:
    await store.append("a", [ev(1)], NO_STREAM)
    await store.append("b", [ev(2)], NO_STREAM)
    raw_execute(db_path, "INSERT INTO events VALUES (4, 'other', 1, 't', x'00', 0, x'00')")
    outcomes = await asyncio.gather(
        store.append("a", [ev(3)], 1),
        store.append("b", [ev(4)], 1),
        return_exceptions=True,
    )
    assert all(isinstance(o, StorageError) for o in outcomes)
    assert outcomes[0] is not outcomes[1]  # Each waiter gets its own exception object.
    assert [r[0] for r in raw_rows(db_path)] == [1, 2, 4]


async def test_answer_comes_only_after_commit(store: SQLiteRecorder, db_path: Path) -> None:
    observer = sqlite3.connect(db_path)
    try:
        for i in range(20):
            stored = await store.append(f"s{i % 4}", [ev(i), ev(i + 1)], ANY_VERSION)
            # An independent connection (its own snapshot) already sees both rows.
            seen = observer.execute(
                "SELECT seq, data FROM events WHERE seq >= ? ORDER BY seq", (stored[0].seq,)
            ).fetchall()
            assert seen == [(e.seq, e.data) for e in stored]
    finally:
        observer.close()


async def test_concurrent_appenders_share_transactions(store: SQLiteRecorder) -> None:
    appenders, calls = 50, 20

    async def appender(index: int) -> None:
        for version in range(calls):
            await store.append(f"s{index}", [ev(version)], version)

    await asyncio.gather(*(appender(i) for i in range(appenders)))
    stats = store.stats
    assert stats.requests == appenders * calls
    assert stats.events == appenders * calls
    assert stats.conflicts == 0
    # Without group commit there would be one transaction per append.
    assert stats.batches <= stats.requests // 10, stats
    assert [e.seq for e in await store.read_all()] == list(range(1, appenders * calls + 1))


async def test_batch_limits_are_respected(db_path: Path) -> None:
    async with await open_sqlite(db_path, max_batch_requests=3) as store:
        await asyncio.gather(*(store.append(f"s{i}", [ev(i)], NO_STREAM) for i in range(9)))
        assert store.stats.batches >= 3
    async with await open_sqlite(db_path, max_batch_events=4) as store:
        before = store.stats.batches
        await asyncio.gather(*(store.append(f"t{i}", [ev(i)] * 3, NO_STREAM) for i in range(4)))
        # At most one append of 3 events fits under 4 events, except when it is alone.
        assert store.stats.batches - before == 4


async def test_cancelled_append_before_its_turn_writes_nothing(store: SQLiteRecorder) -> None:
    await store.append("s", [ev(0)], NO_STREAM)
    # A call on the write connection holds the writer: what is queued behind it waits.
    holding, release = asyncio.Event(), asyncio.Event()

    async def hold(connection: object) -> None:
        holding.set()
        await release.wait()

    held = asyncio.ensure_future(store._writer.call(hold))
    await holding.wait()
    task = asyncio.ensure_future(store.append("s", [ev(1)], 1))
    await asyncio.sleep(0)  # Queued behind the call.
    task.cancel()
    with pytest.raises(asyncio.CancelledError):
        await task
    release.set()
    await held
    assert [e.version for e in await store.append("s", [ev(2)], 1)] == [2]
    assert [e.data for e in await store.read_stream("s")] == [b"payload-0", b"payload-2"]


# The model: a dict of streams to the list of their payloads, and the global log.
@dataclass(frozen=True)
class Op:
    stream: int
    choice: str  # right | wrong | any | no_stream
    count: int


ops = st.builds(
    Op,
    stream=st.integers(0, 3),
    choice=st.sampled_from(["right", "right", "wrong", "any", "no_stream"]),
    count=st.integers(0, 3),
)
# Rounds of appends started together, so that they meet in one group commit.
rounds = st.lists(st.lists(ops, min_size=1, max_size=6), min_size=1, max_size=6)


def test_random_interleavings_match_a_model(tmp_path: Path) -> None:
    loop = asyncio.new_event_loop()
    counter = iter(range(10**6))
    try:

        @settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
        @given(rounds)
        def check(plan: list[list[Op]]) -> None:
            loop.run_until_complete(run_against_model(tmp_path / f"m{next(counter)}.db", plan))

        check()
    finally:
        loop.close()


async def run_against_model(path: Path, plan: list[list[Op]]) -> None:
    streams: dict[str, list[bytes]] = {}
    log: list[tuple[str, int, bytes]] = []
    payloads = iter(range(10**6))
    async with await open_sqlite(path) as store:
        for round_ in plan:
            # Expected versions are chosen from the state before the round; appends of
            # a round to the same stream then race, as concurrent commands would.
            requests = []
            for op in round_:
                name = f"s{op.stream}"
                version = len(streams.get(name, []))
                expected = {
                    "right": version,
                    "wrong": version + 1,
                    "any": ANY_VERSION,
                    "no_stream": NO_STREAM,
                }[op.choice]
                data = [f"{next(payloads)}".encode() for _ in range(op.count)]
                requests.append((name, expected, data))
            outcomes = await asyncio.gather(
                *(store.append(n, [NewEvent("m", d) for d in data], e) for n, e, data in requests),
                return_exceptions=True,
            )
            # The writer serves a round in the order the appends were made.
            for (name, expected, data), outcome in zip(requests, outcomes, strict=True):
                history = streams.setdefault(name, [])
                actual = len(history)
                if expected not in (ANY_VERSION, actual):
                    assert isinstance(outcome, ConcurrencyError), outcome
                    assert (outcome.stream, outcome.expected_version) == (name, expected)
                    assert outcome.actual_version == actual
                    continue
                assert isinstance(outcome, list), outcome
                assert [(e.seq, e.version, e.data) for e in outcome] == [
                    (len(log) + 1 + i, actual + 1 + i, d) for i, d in enumerate(data)
                ]
                history.extend(data)
                log.extend((name, actual + 1 + i, d) for i, d in enumerate(data))
        stored = await store.read_all()
        assert [(e.stream, e.version, e.data) for e in stored] == log
        assert [e.seq for e in stored] == list(range(1, len(log) + 1))
        for name, history in streams.items():
            assert [e.data for e in await store.read_stream(name)] == history
