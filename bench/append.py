"""Append throughput of the event store next to a raw ``sqlite3`` group-commit writer.

Run as ``python -m bench.append [--events N] [--appenders 1 50]``. Each scenario has
``A`` concurrent appenders, each appending to its own stream with the correct expected
version, ``--per-append`` events of ``--size`` bytes per call, ``N`` events in total.
Both contenders get a fresh temporary file with WAL and ``synchronous=FULL``, and the
same asyncio appenders:

* ``eventstore``: :func:`eventstore.open_sqlite` (SQLAlchemy async Core, aiosqlite).
* ``raw sqlite3``: a dedicated thread that takes everything queued, checks versions,
  inserts it with one ``executemany`` in one transaction, commits, and resolves the
  appenders' futures: the floor of what group commit costs in Python.

This is a measurement, not a test: nothing is asserted about the figures.
"""

from __future__ import annotations

import argparse
import asyncio
import queue
import sqlite3
import tempfile
import threading
import time
from collections.abc import Awaitable, Callable
from dataclasses import dataclass
from pathlib import Path

from rich.console import Console
from rich.table import Table

from eventstore import NewEvent, open_sqlite

AppendFn = Callable[[str, list[NewEvent], int], Awaitable[object]]


@dataclass(frozen=True, slots=True)
class Scenario:
    """One workload: ``appenders`` tasks sharing ``events`` events."""

    appenders: int
    events: int
    per_append: int
    size: int


async def _drive(scenario: Scenario, append: AppendFn) -> float:
    """Run the appenders against ``append``; return events per second."""
    calls = max(1, scenario.events // (scenario.appenders * scenario.per_append))
    payload = [
        NewEvent("bench.Event", bytes([i % 251]) * scenario.size)
        for i in range(scenario.per_append)
    ]

    async def appender(index: int) -> None:
        version = 0
        for _ in range(calls):
            await append(f"stream-{index}", payload, version)
            version += scenario.per_append

    start = time.perf_counter()
    await asyncio.gather(*(appender(i) for i in range(scenario.appenders)))
    elapsed = time.perf_counter() - start
    return scenario.appenders * calls * scenario.per_append / elapsed


async def bench_eventstore(scenario: Scenario, directory: Path) -> tuple[float, float]:
    """Events/s and mean events per commit of the event store."""
    store = await open_sqlite(directory / "eventstore.db")
    try:
        rate = await _drive(scenario, store.append)
        stats = store.stats
        return rate, stats.events / max(1, stats.batches)
    finally:
        await store.close()


class RawWriter:
    """Group commit with the stdlib ``sqlite3`` module on a dedicated thread."""

    def __init__(self, path: Path) -> None:
        self._queue: queue.SimpleQueue[tuple | None] = queue.SimpleQueue()
        self._loop = asyncio.get_running_loop()
        self._path = path
        self._ready = threading.Event()
        self.batches = 0
        self.events = 0
        self._thread = threading.Thread(target=self._run, name="raw-writer", daemon=True)
        self._thread.start()
        self._ready.wait()

    async def append(self, stream: str, events: list[NewEvent], expected: int) -> object:
        """Queue an append and wait for its commit."""
        future = self._loop.create_future()
        self._queue.put((stream, events, expected, future))
        return await future

    def close(self) -> None:
        """Stop the thread after what is queued."""
        self._queue.put(None)
        self._thread.join()

    def _run(self) -> None:
        connection = sqlite3.connect(self._path, isolation_level=None)
        connection.execute("PRAGMA journal_mode=WAL")
        connection.execute("PRAGMA synchronous=FULL")
        connection.execute(
            "CREATE TABLE events (seq INTEGER PRIMARY KEY, stream TEXT NOT NULL,"
            " version INTEGER NOT NULL, type TEXT NOT NULL, data BLOB NOT NULL,"
            " recorded_at INTEGER NOT NULL, UNIQUE (stream, version))"
        )
        self._ready.set()
        versions: dict[str, int] = {}
        seq = 0
        running = True
        while running:
            batch = [self._queue.get()]
            while True:
                try:
                    batch.append(self._queue.get_nowait())
                except queue.Empty:
                    break
            rows = []
            results = []
            now = time.time_ns() // 1000
            for item in batch:
                if item is None:
                    running = False
                    continue
                stream, events, expected, future = item
                version = versions.get(stream, 0)
                if version != expected:
                    results.append((future, None))
                    continue
                first = seq + 1
                for event in events:
                    seq += 1
                    version += 1
                    rows.append((seq, stream, version, event.type, event.data, now))
                versions[stream] = version
                results.append((future, (first, seq)))
            if rows:
                connection.execute("BEGIN IMMEDIATE")
                connection.executemany("INSERT INTO events VALUES (?, ?, ?, ?, ?, ?)", rows)
                connection.execute("COMMIT")
                self.batches += 1
                self.events += len(rows)
            self._loop.call_soon_threadsafe(_resolve, results)
        connection.close()


def _resolve(results: list) -> None:
    for future, value in results:
        if not future.done():
            if value is None:
                future.set_exception(RuntimeError("version conflict"))
            else:
                future.set_result(value)


async def bench_raw(scenario: Scenario, directory: Path) -> tuple[float, float]:
    """Events/s and mean events per commit of the raw sqlite3 writer."""
    writer = RawWriter(directory / "raw.db")
    try:
        rate = await _drive(scenario, writer.append)
        return rate, writer.events / max(1, writer.batches)
    finally:
        writer.close()


async def run(scenarios: list[Scenario]) -> Table:
    """Run every scenario with both writers, alternating, into a table."""
    table = Table(title="append throughput (events/s, higher is better)")
    for column in ("appenders", "events", "eventstore", "raw sqlite3", "ours/raw", "ev/commit"):
        table.add_column(column, justify="right")
    for scenario in scenarios:
        with tempfile.TemporaryDirectory(prefix="bench-append-") as name:
            directory = Path(name)
            raw, raw_batch = await bench_raw(scenario, directory)
            ours, our_batch = await bench_eventstore(scenario, directory)
        table.add_row(
            str(scenario.appenders),
            str(scenario.events),
            f"{ours:,.0f}",
            f"{raw:,.0f}",
            f"{ours / raw:.2f}",
            f"{our_batch:.0f} / {raw_batch:.0f}",
        )
    return table


def main() -> None:
    """Parse arguments, run the benchmark, print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--events", type=int, default=50_000, help="events per scenario")
    parser.add_argument("--appenders", type=int, nargs="+", default=[1, 50])
    parser.add_argument("--per-append", type=int, default=5, help="events per append")
    parser.add_argument("--size", type=int, default=200, help="payload bytes")
    args = parser.parse_args()
    scenarios = [Scenario(a, args.events, args.per_append, args.size) for a in args.appenders]
    Console().print(asyncio.run(run(scenarios)))


if __name__ == "__main__":
    main()
