"""Append throughput of the event store next to a raw ``sqlite3`` group-commit writer.

Run as ``python -m bench.append [--events N] [--appenders 1 50] [--rounds R]``. Each
scenario has ``A`` concurrent appenders, each appending to its own stream with the
correct expected version, ``--per-append`` events of ``--size`` bytes per call, ``N``
events in total. Both contenders get a fresh temporary file with WAL and
``synchronous=FULL``, the same table (columns, primary key, unique index) and the same
asyncio appenders:

* ``eventstore``: :func:`eventstore.open_sqlite` (SQLAlchemy async Core, aiosqlite),
  which also hash-chains every event (one SHA-256 each).
* ``raw sqlite3``: a dedicated thread that takes everything queued, checks versions,
  inserts it with one ``executemany`` in one transaction, commits, and resolves the
  appenders' futures: the floor of what group commit costs in Python. It writes a
  32-byte placeholder where the store writes the hash, so both write the same bytes
  and the chain's CPU cost counts against the store; ``--raw-without-hash`` drops the
  column from the raw table, to show the whole cost of tamper evidence.

This is a measurement, not a test: nothing is asserted about the figures.
"""

from __future__ import annotations

import argparse
import asyncio
import queue
import sqlite3
import statistics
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

    def __init__(self, path: Path, *, hash_column: bool = True) -> None:
        self._hash_column = hash_column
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
        hashes = " hash BLOB NOT NULL," if self._hash_column else ""
        connection.execute(
            "CREATE TABLE events (seq INTEGER PRIMARY KEY, stream TEXT NOT NULL,"
            " version INTEGER NOT NULL, type TEXT NOT NULL, data BLOB NOT NULL,"
            f" recorded_at INTEGER NOT NULL,{hashes} UNIQUE (stream, version))"
        )
        # As many bytes as the store's SHA-256 hash, without computing it: all of the
        # chain's CPU cost counts against the store.
        extra = (bytes(range(32)),) if self._hash_column else ()
        insert = f"INSERT INTO events VALUES (?, ?, ?, ?, ?, ?{', ?' if extra else ''})"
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
                    rows.append((seq, stream, version, event.type, event.data, now, *extra))
                versions[stream] = version
                results.append((future, (first, seq)))
            if rows:
                connection.execute("BEGIN IMMEDIATE")
                connection.executemany(insert, rows)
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


async def bench_raw(
    scenario: Scenario, directory: Path, *, hash_column: bool = True
) -> tuple[float, float]:
    """Events/s and mean events per commit of the raw sqlite3 writer."""
    writer = RawWriter(directory / "raw.db", hash_column=hash_column)
    try:
        rate = await _drive(scenario, writer.append)
        return rate, writer.events / max(1, writer.batches)
    finally:
        writer.close()


async def run(scenarios: list[Scenario], rounds: int, *, hash_column: bool = True) -> Table:
    """Run every scenario ``rounds`` times with both writers into a table.

    The figures are medians over the rounds (for ours/raw, of each round's ratio).
    fsync latency on a shared machine drifts by tens of percent within seconds: short
    runs, alternating which writer goes first, expose both to the same drift, and each
    run gets a fresh directory so that neither pays for the other's files being
    written back or deleted.
    """
    title = f"append throughput (events/s, higher is better; median of {rounds})"
    if not hash_column:
        title += "; raw rows without the hash column"
    table = Table(title=title)
    for column in ("appenders", "events", "eventstore", "raw sqlite3", "ours/raw", "ev/commit"):
        table.add_column(column, justify="right")
    for scenario in scenarios:
        rates: dict[str, list[float]] = {"ours": [], "raw": []}
        batch: dict[str, float] = {}
        for round_ in range(rounds):
            for contender in ("raw", "ours") if round_ % 2 == 0 else ("ours", "raw"):
                with tempfile.TemporaryDirectory(prefix="bench-append-") as name:
                    if contender == "raw":
                        measured = await bench_raw(scenario, Path(name), hash_column=hash_column)
                    else:
                        measured = await bench_eventstore(scenario, Path(name))
                rates[contender].append(measured[0])
                batch[contender] = measured[1]
        ours, raw = statistics.median(rates["ours"]), statistics.median(rates["raw"])
        # Each round's two runs are adjacent in time: the median of their ratios is
        # steadier than the ratio of the medians when the disk's latency drifts.
        ratio = statistics.median(o / r for o, r in zip(rates["ours"], rates["raw"], strict=True))
        table.add_row(
            str(scenario.appenders),
            str(scenario.events),
            f"{ours:,.0f}",
            f"{raw:,.0f}",
            f"{ratio:.2f}",
            f"{batch['ours']:.0f} / {batch['raw']:.0f}",
        )
    return table


def main() -> None:
    """Parse arguments, run the benchmark, print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--events", type=int, default=50_000, help="events per scenario")
    parser.add_argument("--appenders", type=int, nargs="+", default=[1, 50])
    parser.add_argument("--per-append", type=int, default=5, help="events per append")
    parser.add_argument("--size", type=int, default=200, help="payload bytes")
    parser.add_argument("--rounds", type=int, default=7, help="runs per scenario (median)")
    parser.add_argument(
        "--raw-without-hash",
        action="store_true",
        help="raw rows without the hash column: the whole cost of tamper evidence",
    )
    args = parser.parse_args()
    scenarios = [Scenario(a, args.events, args.per_append, args.size) for a in args.appenders]
    table = run(scenarios, args.rounds, hash_column=not args.raw_without_hash)
    Console().print(asyncio.run(table))


if __name__ == "__main__":
    main()
