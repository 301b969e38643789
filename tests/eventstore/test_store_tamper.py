"""Tamper evidence: the hash chain, verify(), the remembered head and the head file.

Every test tampers with a real SQLite file through an independent sqlite3 connection,
the way someone with access to the file would, and checks that verify() names the first
bad seq.
"""

from __future__ import annotations

import asyncio
import logging
import sqlite3
from pathlib import Path

import pytest
from es_helpers import check_chain, raw_execute, raw_rows
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from eventstore import (
    ANY_VERSION,
    GENESIS,
    Head,
    HeadMismatchError,
    NewEvent,
    Problem,
    SQLiteRecorder,
    StorageError,
    StoredEvent,
    read_head_file,
    verify,
)
from eventstore.chain import link
from migrations import open_sqlite

# (stream, number of events) of the appends that build the test log: 3 interleaved
# streams, 14 events, several events per append.
APPENDS = [("a", 2), ("b", 1), ("c", 3), ("a", 1), ("b", 2), ("a", 2), ("c", 1), ("b", 2)]
N = sum(n for _, n in APPENDS)


async def build_log(store: SQLiteRecorder) -> list[StoredEvent]:
    counter = 0
    for stream, n in APPENDS:
        batch = []
        for _ in range(n):
            counter += 1
            batch.append(NewEvent(f"t.{stream}", f"payload {counter} of {stream}".encode()))
        await store.append(stream, batch, ANY_VERSION)
    return await store.read_all()


def swap_columns(path: Path, seq_a: int, seq_b: int, columns: list[str]) -> None:
    """Exchange the given columns of two rows (the unique index forbids a plain swap)."""
    connection = sqlite3.connect(path)
    try:
        with connection:
            names = ", ".join(columns)
            row_a = connection.execute(f"SELECT {names} FROM events WHERE seq = ?", (seq_a,))
            values_a = row_a.fetchone()
            row_b = connection.execute(f"SELECT {names} FROM events WHERE seq = ?", (seq_b,))
            values_b = row_b.fetchone()
            assignments = ", ".join(f"{c} = ?" for c in columns)
            if "stream" in columns:  # Out of the unique index's way first.
                connection.execute("UPDATE events SET stream = '~' WHERE seq = ?", (seq_a,))
            connection.execute(f"UPDATE events SET {assignments} WHERE seq = ?", (*values_a, seq_b))
            connection.execute(f"UPDATE events SET {assignments} WHERE seq = ?", (*values_b, seq_a))
    finally:
        connection.close()


async def test_every_event_is_hashed_as_documented(store: SQLiteRecorder) -> None:
    returned = []
    for stream, n in APPENDS:
        returned += await store.append(stream, [NewEvent("t", b"x")] * n, ANY_VERSION)
    log = await store.read_all()
    assert log == returned  # The writer's hashes are the stored ones.
    check_chain(log)
    assert len({e.hash for e in log}) == N


async def test_an_untouched_log_verifies(store: SQLiteRecorder) -> None:
    empty = await verify(store)
    assert (empty.ok, empty.head, empty.checked) == (True, Head(0, GENESIS), 0)

    log = await build_log(store)
    report = await verify(store)
    assert report.ok, report
    assert report.head == Head(N, log[-1].hash) == await store.head()
    assert report.checked == N
    assert report.first_bad_seq is None and report.problem is None
    # Pages end in the middle of the log: the walk carries the chain across them.
    assert await verify(store, page_size=3) == report
    assert (await store.verify(expect_head=Head(5, log[4].hash))).ok


@pytest.mark.parametrize(
    ("column", "value"),
    [
        ("data", "CAST('payload 7 of c!' AS BLOB)"),
        ("type", "'t.forged'"),
        ("recorded_at", "recorded_at + 1"),
        ("hash", "zeroblob(32)"),
        # The same bytes in another storage class: SQLite hands back text, not bytes.
        ("data", "CAST(data AS TEXT)"),
        ("hash", "hex(hash)"),
        ("recorded_at", "'yesterday'"),  # Not a number: the column keeps it as text.
        ("type", "CAST(type AS BLOB)"),
        ("stream", "CAST(stream AS BLOB)"),
    ],
)
async def test_a_changed_event_is_found(
    store: SQLiteRecorder, db_path: Path, column: str, value: str
) -> None:
    await build_log(store)
    raw_execute(db_path, f"UPDATE events SET {column} = {value} WHERE seq = 7")
    report = await verify(store)
    assert not report.ok
    assert (report.first_bad_seq, report.problem) == (7, Problem.CHANGED), report
    assert report.checked == 6 and report.head.seq == 6
    assert "event 7" in report.detail


async def test_one_flipped_payload_bit_is_found(store: SQLiteRecorder, db_path: Path) -> None:
    await build_log(store)
    data = raw_rows(db_path, "data")[9][0]
    flipped = bytes([data[0] ^ 0x01]) + data[1:]
    raw_execute(db_path, "UPDATE events SET data = ? WHERE seq = 10", (flipped,))
    report = await verify(store)
    assert (report.first_bad_seq, report.problem) == (10, Problem.CHANGED)


@pytest.mark.parametrize("seq", [1, 6, N - 1])
async def test_a_deleted_event_is_found(store: SQLiteRecorder, db_path: Path, seq: int) -> None:
    await build_log(store)
    raw_execute(db_path, "DELETE FROM events WHERE seq = ?", (seq,))
    report = await verify(store)
    assert (report.first_bad_seq, report.problem) == (seq, Problem.DELETED), report


async def test_a_deleted_event_with_renumbered_seqs_is_found(
    store: SQLiteRecorder, db_path: Path
) -> None:
    await build_log(store)
    # Event 3 (version 1 of "b") goes, and the later seqs move down to close the gap.
    raw_execute(db_path, "DELETE FROM events WHERE seq = 3")
    raw_execute(db_path, "UPDATE events SET seq = -(seq - 1) WHERE seq > 3")
    raw_execute(db_path, "UPDATE events SET seq = -seq WHERE seq < 0")
    report = await verify(store)
    assert report.first_bad_seq == 3 and not report.ok, report


async def test_a_forged_event_after_the_head_is_found(store: SQLiteRecorder, db_path: Path) -> None:
    log = await build_log(store)
    remembered = await store.head()
    raw_execute(
        db_path,
        "INSERT INTO events VALUES (?, 'a', 6, 't.a', x'666f72676564', ?, randomblob(32))",
        (N + 1, 1_700_000_000_000_000),
    )
    alone = await verify(store)
    assert alone.first_bad_seq == N + 1 and not alone.ok
    report = await verify(store, expect_head=remembered)
    assert (report.first_bad_seq, report.problem) == (N + 1, Problem.INSERTED), report
    assert report.head == Head(N, log[-1].hash)


async def test_a_forged_event_inserted_in_the_middle_is_found(
    store: SQLiteRecorder, db_path: Path
) -> None:
    await build_log(store)
    # Make room at seq 5 by moving every later event up one (via negatives: the primary
    # key must stay unique at every step), then forge an event there.
    raw_execute(db_path, "UPDATE events SET seq = -(seq + 1) WHERE seq >= 5")
    raw_execute(db_path, "UPDATE events SET seq = -seq WHERE seq < 0")
    raw_execute(
        db_path,
        "INSERT INTO events VALUES (5, 'intruder', 1, 't', x'00', 1700000000000000, zeroblob(32))",
    )
    report = await verify(store)
    assert (report.first_bad_seq, report.problem) == (5, Problem.INSERTED), report


async def test_swapped_payloads_are_found(store: SQLiteRecorder, db_path: Path) -> None:
    await build_log(store)
    swap_columns(db_path, 4, 11, ["type", "data"])
    report = await verify(store)
    assert (report.first_bad_seq, report.problem) == (4, Problem.CHANGED), report


async def test_swapped_events_are_found(store: SQLiteRecorder, db_path: Path) -> None:
    log = await build_log(store)
    everything_but_seq = ["stream", "version", "type", "data", "recorded_at", "hash"]
    # Neighbours in different streams: each intact, in the other's place.
    assert log[1].stream != log[2].stream
    swap_columns(db_path, 2, 3, everything_but_seq)
    report = await verify(store)
    assert (report.first_bad_seq, report.problem) == (2, Problem.REORDERED), report


async def test_reordered_events_of_one_stream_are_found(
    store: SQLiteRecorder, db_path: Path
) -> None:
    log = await build_log(store)
    first, later = log[0], next(e for e in log[3:] if e.stream == "a")
    everything_but_seq = ["stream", "version", "type", "data", "recorded_at", "hash"]
    swap_columns(db_path, first.seq, later.seq, everything_but_seq)
    report = await verify(store)
    assert (report.first_bad_seq, report.problem) == (1, Problem.REORDERED), report


async def test_a_cut_off_tail_is_found_against_the_remembered_head(
    store: SQLiteRecorder, db_path: Path
) -> None:
    log = await build_log(store)
    remembered = (await verify(store)).head
    raw_execute(db_path, "DELETE FROM events WHERE seq > ?", (N - 3,))
    # The chain alone cannot tell: what is left is a valid, shorter log.
    assert (await verify(store)).ok
    report = await verify(store, expect_head=remembered)
    assert (report.first_bad_seq, report.problem) == (N - 2, Problem.TRUNCATED), report
    assert report.head == Head(N - 3, log[N - 4].hash)


async def test_a_rewritten_log_is_found_against_the_remembered_head(
    store: SQLiteRecorder, db_path: Path
) -> None:
    log = await build_log(store)
    remembered = await store.head()
    # Someone who knows the algorithm changes event 3 and recomputes every hash.
    raw_execute(db_path, "UPDATE events SET data = x'00' WHERE seq = 3")
    previous, last = GENESIS, {}
    connection = sqlite3.connect(db_path)
    try:
        with connection:
            for seq, stream, version, type_, data, at in connection.execute(
                "SELECT seq, stream, version, type, data, recorded_at FROM events ORDER BY seq"
            ).fetchall():
                in_stream = last.get(stream, GENESIS)
                encoded = stream.encode(), type_.encode()
                previous = link(previous, in_stream, seq, encoded[0], version, encoded[1], at, data)
                last[stream] = previous
                connection.execute("UPDATE events SET hash = ? WHERE seq = ?", (previous, seq))
    finally:
        connection.close()
    assert (await verify(store)).ok
    report = await verify(store, expect_head=remembered)
    assert (report.first_bad_seq, report.problem) == (N, Problem.CHANGED), report
    assert log[-1].hash != (await store.head()).hash


# Random single tamperings: the first bad seq is always the tampered one.
tamperings = st.tuples(
    st.integers(1, N), st.sampled_from(["data", "type", "recorded_at", "hash", "delete"])
)


def test_random_tampering_names_the_tampered_seq(db_path: Path) -> None:
    loop = asyncio.new_event_loop()
    store = loop.run_until_complete(open_sqlite(db_path))
    try:
        loop.run_until_complete(build_log(store))
        pristine = raw_rows(db_path, "*")

        @settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
        @given(tamperings)
        def check(tampering: tuple[int, str]) -> None:
            seq, what = tampering
            if what == "delete":
                raw_execute(db_path, "DELETE FROM events WHERE seq = ?", (seq,))
            else:
                change = {"data": "data || x'00'", "type": "type || '!'", "hash": "zeroblob(32)"}
                new = change.get(what, "recorded_at - 1")
                raw_execute(db_path, f"UPDATE events SET {what} = {new} WHERE seq = ?", (seq,))
            try:
                report = loop.run_until_complete(
                    verify(store, expect_head=Head(N, pristine[-1][6]))
                )
                assert not report.ok and report.first_bad_seq == seq, (tampering, report)
                if what == "delete":
                    expected = Problem.TRUNCATED if seq == N else Problem.DELETED
                    assert report.problem is expected, report
            finally:
                connection = sqlite3.connect(db_path)
                try:
                    with connection:
                        connection.execute("DELETE FROM events")
                        connection.executemany(
                            "INSERT INTO events VALUES (?, ?, ?, ?, ?, ?, ?)", pristine
                        )
                finally:
                    connection.close()

        check()
        assert loop.run_until_complete(verify(store)).ok
    finally:
        loop.run_until_complete(store.close())
        loop.close()


async def test_head_file_follows_every_commit(tmp_path: Path) -> None:
    head_file = tmp_path / "audit" / "events.head"
    head_file.parent.mkdir()
    async with await open_sqlite(tmp_path / "events.db", head_file=head_file) as store:
        assert read_head_file(head_file) == Head(0, GENESIS)  # Written on opening.
        for stream, n in APPENDS:
            await store.append(stream, [NewEvent("t", b"x")] * n, ANY_VERSION)
            # Rewritten before the append returned.
            assert read_head_file(head_file) == await store.head()
        await asyncio.gather(*(store.append(f"s{i}", [NewEvent("t", b"y")], 0) for i in range(20)))
        head = await store.head()
        assert head.seq == N + 20 and read_head_file(head_file) == head
    assert sorted(p.name for p in head_file.parent.iterdir()) == ["events.head"]  # No temp.
    # A later open accepts the log, which still contains the head.
    async with await open_sqlite(tmp_path / "events.db", head_file=head_file) as store:
        assert (await store.verify(expect_head=read_head_file(head_file))).ok


async def test_head_file_behind_the_log_is_accepted(tmp_path: Path) -> None:
    db, head_file = tmp_path / "events.db", tmp_path / "events.head"
    async with await open_sqlite(db, head_file=head_file) as store:
        await build_log(store)
        old = head_file.read_bytes()
        await store.append("a", [NewEvent("t", b"z")], ANY_VERSION)
    # As after a crash between a commit and the head file's update.
    head_file.write_bytes(old)
    async with await open_sqlite(db, head_file=head_file) as store:
        assert (await store.head()).seq == N + 1


async def test_opening_refuses_a_log_without_the_remembered_head(tmp_path: Path) -> None:
    db, head_file = tmp_path / "events.db", tmp_path / "events.head"
    async with await open_sqlite(db, head_file=head_file) as store:
        await build_log(store)
    remembered = read_head_file(head_file)
    raw_execute(db, "DELETE FROM events WHERE seq >= ?", (N - 1,))

    with pytest.raises(HeadMismatchError) as caught:
        await open_sqlite(db, head_file=head_file)
    assert "cut off" in str(caught.value) and str(head_file) in str(caught.value)
    # Nothing was overwritten: the evidence is still there.
    assert read_head_file(head_file) == remembered
    async with await open_sqlite(db) as store:
        report = await verify(store, expect_head=remembered)
        assert (report.first_bad_seq, report.problem) == (N - 1, Problem.TRUNCATED)

    raw_execute(db, "UPDATE events SET hash = zeroblob(32) WHERE seq = ?", (N - 2,))
    head_file.write_text(f'{{"seq": {N - 2}, "hash": "{"ab" * 32}"}}\n')
    with pytest.raises(HeadMismatchError, match="rewritten"):
        await open_sqlite(db, head_file=head_file)
    head_file.write_text("garbage")
    with pytest.raises(HeadMismatchError, match="unreadable"):
        await open_sqlite(db, head_file=head_file)


async def test_verify_runs_while_the_log_grows(store: SQLiteRecorder) -> None:
    await build_log(store)

    async def appender(i: int) -> None:
        for v in range(30):
            await store.append(f"live{i}", [NewEvent("t", b"w")], v)

    reports = await asyncio.gather(
        *(appender(i) for i in range(5)), verify(store, page_size=7), verify(store, page_size=7)
    )
    assert all(r.ok for r in reports[5:])
    assert (await verify(store)).checked == N + 150


async def test_a_head_file_that_cannot_be_written_does_not_fail_appends(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    folder = tmp_path / "audit"
    folder.mkdir()
    head_file = folder / "events.head"
    async with await open_sqlite(tmp_path / "events.db", head_file=head_file) as store:
        head_file.unlink()
        folder.rmdir()  # Gone: the next rewrite fails.
        with caplog.at_level(logging.ERROR, logger="eventstore.audit"):
            stored = await store.append("s", [NewEvent("t", b"x")], 0)
        assert stored[0].seq == 1  # Committed, and said so.
        assert (await store.verify()).ok
    assert "could not write the event-log head" in caplog.text
    assert not folder.exists()


async def test_a_head_file_in_a_missing_folder_is_refused_on_opening(tmp_path: Path) -> None:
    with pytest.raises(StorageError, match="head file"):
        await open_sqlite(tmp_path / "events.db", head_file=tmp_path / "absent" / "events.head")
