"""Bulk scans of the log: pages of plain tuples, in seq order, on a real SQLite file."""

from __future__ import annotations

from pathlib import Path

import pytest
from es_helpers import raw_rows

from eventstore import (
    ANY_VERSION,
    NO_STREAM,
    NewEvent,
    SQLiteRecorder,
    StorageError,
    StoreClosedError,
)
from migrations import open_sqlite


def ev(n: int, type_: str = "test.Event") -> NewEvent:
    return NewEvent(type_, f"payload-{n}".encode())


async def scanned(store: SQLiteRecorder, **options: object) -> list[list[tuple[object, ...]]]:
    return [page async for page in store.scan(**options)]  # type: ignore[arg-type]


async def write_log(store: SQLiteRecorder) -> None:
    """25 events in 3 streams, interleaved, of three types."""
    for n in range(25):
        stream = f"s{n % 3}"
        type_ = ("test.A", "test.B", "test.C")[n % 5 % 3]
        await store.append(stream, [ev(n, type_)], ANY_VERSION)


async def test_an_empty_log_scans_to_no_page(store: SQLiteRecorder) -> None:
    assert await scanned(store) == []
    assert await scanned(store, types=["test.A"]) == []
    assert await scanned(store, after_seq=10, page_size=1) == []


async def test_every_event_in_seq_order_as_the_table_has_it(
    store: SQLiteRecorder, db_path: Path
) -> None:
    await write_log(store)
    table = raw_rows(db_path)  # (seq, stream, version, type, data), by seq
    assert len(table) == 25
    pages = await scanned(store)
    assert len(pages) == 1
    assert pages[0] == table
    assert all(type(event) is tuple for event in pages[0])
    # What read_all returns, without recorded_at and hash.
    assert pages[0] == [tuple(e)[:5] for e in await store.read_all()]


async def test_pages_of_page_size_and_no_empty_page(store: SQLiteRecorder, db_path: Path) -> None:
    await write_log(store)
    table = raw_rows(db_path)
    pages = await scanned(store, page_size=7)
    assert [len(page) for page in pages] == [7, 7, 7, 4]
    assert [event for page in pages for event in page] == table
    # A log that ends exactly at a page boundary: the last page is full, no empty one after.
    pages = await scanned(store, page_size=5)
    assert [len(page) for page in pages] == [5, 5, 5, 5, 5]
    assert await scanned(store, page_size=25) == [table]


async def test_after_seq_and_types(store: SQLiteRecorder, db_path: Path) -> None:
    await write_log(store)
    table = raw_rows(db_path)
    assert [e for p in await scanned(store, after_seq=20, page_size=2) for e in p] == table[20:]
    assert await scanned(store, after_seq=25) == []
    wanted = {"test.A", "test.C"}
    expected = [row for row in table if row[3] in wanted]
    assert 0 < len(expected) < len(table)
    for page_size in (1, 3, 100):
        pages = await scanned(store, types=wanted, page_size=page_size)
        assert [e for p in pages for e in p] == expected, page_size
        assert all(0 < len(p) <= page_size for p in pages)
    after = expected[2][0]
    pages = await scanned(store, types=wanted, after_seq=after, page_size=2)
    assert [e for p in pages for e in p] == expected[3:]
    assert await scanned(store, types=["test.absent"]) == []
    assert await scanned(store, types=[]) == []


async def test_the_generic_path_gives_the_same_pages(
    store: SQLiteRecorder, db_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Other drivers go through SQLAlchemy's result instead of the driver's rows.
    import eventstore.sqlite

    await write_log(store)
    fast = [await scanned(store, page_size=4), await scanned(store, types=["test.B"])]
    called: list[object] = []

    def no_direct_driver(driver: object) -> None:
        called.append(driver)
        return None

    monkeypatch.setattr(eventstore.sqlite, "_direct_driver", no_direct_driver)
    generic = [await scanned(store, page_size=4), await scanned(store, types=["test.B"])]
    assert called  # the generic path was taken
    assert generic == fast
    assert fast[0][0][0] == raw_rows(db_path)[0]
    assert all(type(event) is tuple for page in generic[0] for event in page)


async def test_events_committed_during_a_scan_come_at_its_end(store: SQLiteRecorder) -> None:
    await write_log(store)
    seen: list[int] = []
    async for page in store.scan(page_size=10):
        seen += [event[0] for event in page]
        if len(seen) == 10:
            await store.append("late", [ev(100), ev(101)], NO_STREAM)
    assert seen == list(range(1, 28))


async def test_bad_page_size_and_closed_store(db_path: Path) -> None:
    store = await open_sqlite(db_path)
    await store.append("s", [ev(1), ev(2), ev(3)], NO_STREAM)
    with pytest.raises(ValueError):
        await scanned(store, page_size=0)
    pages = store.scan(page_size=2)
    assert [e[0] for e in await anext(pages)] == [1, 2]
    await store.close()
    with pytest.raises(StoreClosedError):  # between pages
        await anext(pages)
    with pytest.raises(StoreClosedError):
        await scanned(store)


async def test_a_damaged_file_is_a_storage_error(db_path: Path) -> None:
    async with await open_sqlite(db_path) as store:
        await store.append("s", [ev(1)], NO_STREAM)
        # The table is gone behind the store's back: the driver's error, translated.
        import sqlite3

        with sqlite3.connect(db_path) as raw:
            raw.execute("ALTER TABLE events RENAME TO gone")
        with pytest.raises(StorageError):
            await scanned(store)
        with sqlite3.connect(db_path) as raw:
            raw.execute("ALTER TABLE gone RENAME TO events")
