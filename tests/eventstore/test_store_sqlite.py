"""The SQLite backend: connection settings, schema migrations, closing."""

from __future__ import annotations

import asyncio
import sqlite3
from pathlib import Path

import pytest
from alembic import command
from alembic.autogenerate import compare_metadata
from alembic.runtime.migration import MigrationContext
from es_helpers import check_chain, raw_execute, raw_rows
from sqlalchemy import create_engine

from eventstore import (
    ANY_VERSION,
    NO_STREAM,
    NewEvent,
    SchemaTooNewError,
    SQLiteRecorder,
    StorageError,
    StoreClosedError,
)
from eventstore.schema import metadata
from migrations import open_sqlite
from migrations.runner import alembic_config, head_revision


def ev(n: int) -> NewEvent:
    return NewEvent("test.Event", f"payload-{n}".encode())


async def test_every_connection_uses_wal_and_synchronous_full(db_path: Path) -> None:
    async with await open_sqlite(db_path, read_pool_size=3, busy_timeout=2.5) as store:
        await store.append("s", [ev(1)], NO_STREAM)
        report = await store.pragmas()
    connections = [report["writer"], *report["readers"]]
    assert len(connections) == 4  # The writer and every pooled reader, held at once.
    for pragmas in connections:
        assert str(pragmas["journal_mode"]).lower() == "wal"
        assert pragmas["synchronous"] == 2  # FULL
        assert pragmas["busy_timeout"] == 2500
    # WAL is a property of the file too: a fresh connection finds it.
    connection = sqlite3.connect(db_path)
    try:
        assert connection.execute("PRAGMA journal_mode").fetchone() == ("wal",)
    finally:
        connection.close()


async def test_fresh_file_is_created_at_the_head_revision(db_path: Path) -> None:
    async with await open_sqlite(db_path):
        pass
    assert raw_rows_of(db_path, "SELECT version_num FROM alembic_version") == [(head_revision(),)]
    # The migrations build exactly the tables the code declares.
    engine = create_engine(f"sqlite:///{db_path}")
    try:
        with engine.connect() as connection:
            assert compare_metadata(MigrationContext.configure(connection), metadata) == []
    finally:
        engine.dispose()


async def test_reopening_at_head_changes_nothing(db_path: Path) -> None:
    async with await open_sqlite(db_path) as store:
        await store.append("s", [ev(1)], NO_STREAM)
    before = raw_rows(db_path, "*")
    async with await open_sqlite(db_path) as store:
        assert [e.data for e in await store.read_all()] == [b"payload-1"]
    assert raw_rows(db_path, "*") == before


async def test_newer_schema_is_refused_with_a_clear_message(db_path: Path) -> None:
    async with await open_sqlite(db_path) as store:
        await store.append("s", [ev(1)], NO_STREAM)
    raw_execute(db_path, "UPDATE alembic_version SET version_num = 'f00d_from_the_future'")

    with pytest.raises(SchemaTooNewError) as caught:
        await open_sqlite(db_path)
    assert caught.value.revision == "f00d_from_the_future"
    message = str(caught.value)
    assert "f00d_from_the_future" in message and "newer version" in message
    # Refused before touching anything.
    assert raw_rows_of(db_path, "SELECT version_num FROM alembic_version") == [
        ("f00d_from_the_future",)
    ]
    assert len(raw_rows(db_path)) == 1


async def test_a_prefix_of_a_known_revision_is_not_accepted(db_path: Path) -> None:
    async with await open_sqlite(db_path):
        pass
    raw_execute(db_path, "UPDATE alembic_version SET version_num = ?", (head_revision()[:-1],))
    with pytest.raises(SchemaTooNewError):
        await open_sqlite(db_path)


async def test_unreadable_file_raises_storage_error(tmp_path: Path) -> None:
    path = tmp_path / "garbage.db"
    path.write_bytes(b"this is not a database" * 100)
    with pytest.raises(StorageError):
        await open_sqlite(path)


async def test_closed_store_refuses_everything(db_path: Path) -> None:
    store = await open_sqlite(db_path)
    await store.append("s", [ev(1)], NO_STREAM)
    await store.close()
    await store.close()  # Idempotent.
    assert store.closed
    with pytest.raises(StoreClosedError):
        await store.append("s", [ev(2)], 1)
    with pytest.raises(StoreClosedError):
        await store.read_all()
    with pytest.raises(StoreClosedError):
        await store.read_stream("s")
    with pytest.raises(StoreClosedError):
        await store.stream_version("s")
    with pytest.raises(StoreClosedError):
        await store.head_seq()
    with pytest.raises(StoreClosedError):
        await anext(store.subscribe())
    assert len(raw_rows(db_path)) == 1


async def test_close_commits_what_is_queued(db_path: Path) -> None:
    store = await open_sqlite(db_path)
    pending = [asyncio.ensure_future(store.append(f"s{i}", [ev(i)], NO_STREAM)) for i in range(5)]
    await asyncio.sleep(0)  # Queued.
    await store.close()
    assert all(len(task.result()) == 1 for task in pending)
    assert len(raw_rows(db_path)) == 5


def raw_rows_of(path: Path, sql: str) -> list[tuple[object, ...]]:
    connection = sqlite3.connect(path)
    try:
        return connection.execute(sql).fetchall()
    finally:
        connection.close()


def test_recorder_satisfies_the_interface() -> None:
    from eventstore import Recorder

    assert issubclass(SQLiteRecorder, Recorder)


def create_at_revision(path: Path, revision: str) -> None:
    """Migrate a new file to ``revision`` only, as an older executive would have."""
    engine = create_engine(f"sqlite:///{path}")
    try:
        with engine.begin() as connection:
            config = alembic_config()
            config.attributes["connection"] = connection
            command.upgrade(config, revision)
    finally:
        engine.dispose()


async def test_a_log_written_before_hashing_is_upgraded_and_hashed(db_path: Path) -> None:
    create_at_revision(db_path, "0001")
    # 2500 rows, more than one page of the migration, as the old writer wrote them.
    old_rows = [
        (seq, f"s{seq % 3}", (seq + 2) // 3, f"t{seq % 5}", seq.to_bytes(4, "big") * 9, 1000 + seq)
        for seq in range(1, 2501)
    ]
    connection = sqlite3.connect(db_path)
    try:
        with connection:
            connection.executemany("INSERT INTO events VALUES (?, ?, ?, ?, ?, ?)", old_rows)
    finally:
        connection.close()

    async with await open_sqlite(db_path) as store:
        log = await store.read_all()
        check_chain(log)  # Hashed in seq order, exactly as the writer hashes.
        assert (await store.verify()).ok
        # Appends chain on from the migrated head.
        await store.append("s1", [NewEvent("t", b"after")], ANY_VERSION)
        assert (await store.verify()).checked == 2501
    assert raw_rows_of(db_path, "SELECT version_num FROM alembic_version") == [(head_revision(),)]
    columns = "seq, stream, version, type, data, recorded_at"
    assert raw_rows(db_path, columns)[:2500] == old_rows
    engine = create_engine(f"sqlite:///{db_path}")
    try:
        with engine.connect() as sync_connection:
            context = MigrationContext.configure(sync_connection)
            assert compare_metadata(context, metadata) == []
    finally:
        engine.dispose()


async def test_without_aiosqlites_private_queue_the_public_calls_do(
    db_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # The fast path relies on aiosqlite's private queue of its thread's work; should a
    # release drop it, the writer falls back to SQLAlchemy's public calls, same outcome.
    import eventstore.sqlite

    monkeypatch.setattr(eventstore.sqlite, "_driver_queue", lambda driver: None)
    async with await open_sqlite(db_path) as store:
        assert store._writer._driver is None  # Driven by a task on the loop.
        await store.append("s", [ev(1), ev(2)], NO_STREAM)
        raw_execute(db_path, "INSERT INTO events VALUES (4, 'x', 1, 't', x'00', 0, x'00')")
        with pytest.raises(StorageError):
            await store.append("s", [ev(3), ev(4)], 2)  # Its second row hits seq 4.
        assert [r[0] for r in raw_rows(db_path)] == [1, 2, 4]
        stored = await store.append("s", [ev(3)], 2)
        assert [(e.seq, e.version) for e in stored] == [(5, 3)]
        assert [e.data for e in await store.read_stream("s")] == [
            b"payload-1",
            b"payload-2",
            b"payload-3",
        ]


async def test_batches_run_on_aiosqlites_thread_and_answer_on_the_loop(
    db_path: Path, tmp_path: Path
) -> None:
    # The head file is written right after each commit, where the batch committed.
    import threading

    import eventstore.sql

    threads: list[int] = []
    original = eventstore.sql.write_head_file_quietly

    def spy(path: Path, head: object) -> None:
        threads.append(threading.get_ident())
        original(path, head)  # type: ignore[arg-type]

    eventstore.sql.write_head_file_quietly = spy  # type: ignore[assignment]
    try:
        async with await open_sqlite(db_path, head_file=tmp_path / "head.json") as store:
            assert store._writer._driver is not None
            answered: list[int] = []
            for i in range(3):
                await store.append("s", [ev(i)], ANY_VERSION)
                answered.append(threading.get_ident())
            driver_thread = store._writer._driver._driver._thread.ident
    finally:
        eventstore.sql.write_head_file_quietly = original  # type: ignore[assignment]
    assert threads == [driver_thread] * 3
    assert answered == [threading.get_ident()] * 3
    assert driver_thread != threading.get_ident()


async def test_a_call_runs_between_the_batches_queued_around_it(store: SQLiteRecorder) -> None:
    from sqlalchemy import text

    async def count(connection: object) -> int:
        result = await connection.execute(text("SELECT count(*) FROM events"))  # type: ignore[attr-defined]
        n = result.scalar_one()
        await connection.rollback()  # type: ignore[attr-defined]
        return int(n)

    before = [asyncio.ensure_future(store.append(f"a{i}", [ev(i)], NO_STREAM)) for i in range(3)]
    seen = asyncio.ensure_future(store._writer.call(count))
    after = [asyncio.ensure_future(store.append(f"b{i}", [ev(i)], NO_STREAM)) for i in range(4)]
    await asyncio.gather(*before, seen, *after)
    assert seen.result() == 3
    assert [e.seq for t in after for e in t.result()] == [4, 5, 6, 7]
    # And the writer goes on after it, on both paths.
    assert [e.seq for e in await store.append("c", [ev(0)], NO_STREAM)] == [8]


async def test_a_fault_in_the_writer_thread_fails_the_appends_instead_of_hanging(
    db_path: Path,
) -> None:
    async with await open_sqlite(db_path) as store:
        writer = store._writer

        def broken() -> list[object]:
            raise RuntimeError("a bug")

        writer._take_batch = broken  # type: ignore[method-assign]
        with pytest.raises(StorageError, match="the writer failed: RuntimeError"):
            await asyncio.wait_for(store.append("s", [ev(1)], NO_STREAM), 10)
        del writer._take_batch
        # Nothing was written, and the writer takes the next append as usual.
        assert [e.seq for e in await store.append("s", [ev(1)], NO_STREAM)] == [1]
