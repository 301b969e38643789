"""Append throughput of the event store next to a raw ``sqlite3`` group-commit writer.

Run as ``python -m bench.append [--events N] [--appenders 1 50] [--rounds R]``. Each
scenario has ``A`` concurrent appenders, each appending to its own stream with the
correct expected version, ``--per-append`` events of ``--size`` bytes per call, ``N``
events in total. Both contenders get a fresh temporary file with WAL and
``synchronous=FULL``, the same table (columns, primary key, unique index) and the same
asyncio appenders, and take turns in ``--rounds`` short blocks (see :func:`run`):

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

from eventstore import NewEvent
from migrations import open_sqlite

AppendFn = Callable[[str, list[NewEvent], int], Awaitable[object]]


@dataclass(frozen=True, slots=True)
class Scenario:
    """One workload: ``appenders`` tasks sharing ``events`` events."""

    appenders: int
    events: int
    per_append: int
    size: int


class Appenders:
    """``scenario.appenders`` tasks, each appending to its own stream with the right
    expected version, block after block."""

    def __init__(self, scenario: Scenario, append: AppendFn) -> None:
        self._scenario = scenario
        self._append = append
        self._versions = [0] * scenario.appenders
        self._payload = [
            NewEvent("bench.Event", bytes([i % 251]) * scenario.size)
            for i in range(scenario.per_append)
        ]

    async def block(self, calls: int) -> tuple[int, float]:
        """``calls`` appends by every appender; return (events, seconds)."""
        per_append = self._scenario.per_append

        async def appender(index: int) -> None:
            stream, version = f"stream-{index}", self._versions[index]
            for _ in range(calls):
                await self._append(stream, self._payload, version)
                version += per_append
            self._versions[index] = version

        start = time.perf_counter()
        await asyncio.gather(*(appender(i) for i in range(self._scenario.appenders)))
        elapsed = time.perf_counter() - start
        return self._scenario.appenders * calls * per_append, elapsed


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


@dataclass(frozen=True, slots=True)
class Figures:
    ours: float  # events/s
    raw: float
    ratio: float  # median of the blocks' ours/raw
    batch_ours: float  # mean events per commit
    batch_raw: float


async def compare(
    scenario: Scenario, rounds: int, directory: Path, *, hash_column: bool = True
) -> Figures:
    """Both writers open side by side, taking turns block by block (alternating which
    goes first), so that both see the same drift of the disk's latency."""
    store = await open_sqlite(directory / "eventstore.db")
    raw = RawWriter(directory / "raw.db", hash_column=hash_column)
    try:
        contenders = {
            "ours": Appenders(scenario, store.append),
            "raw": Appenders(scenario, raw.append),
        }
        calls = max(1, scenario.events // (scenario.appenders * scenario.per_append * rounds))
        totals = {name: [0, 0.0] for name in contenders}
        ratios = []
        for round_ in range(rounds):
            rates = {}
            for name in ("raw", "ours") if round_ % 2 == 0 else ("ours", "raw"):
                events, seconds = await contenders[name].block(calls)
                totals[name][0] += events
                totals[name][1] += seconds
                rates[name] = events / seconds
            ratios.append(rates["ours"] / rates["raw"])
        stats = store.stats
        return Figures(
            ours=totals["ours"][0] / totals["ours"][1],
            raw=totals["raw"][0] / totals["raw"][1],
            ratio=statistics.median(ratios),
            batch_ours=stats.events / max(1, stats.batches),
            batch_raw=raw.events / max(1, raw.batches),
        )
    finally:
        raw.close()
        await store.close()


async def run(scenarios: list[Scenario], rounds: int, *, hash_column: bool = True) -> Table:
    """Compare both writers on every scenario into a table.

    fsync latency on a shared machine drifts by tens of percent within seconds: whole
    runs one after the other compare one writer's good second with the other's bad one.
    So both run at once, on their own files in one directory, in short blocks taken in
    turns; the ratio is the median of the blocks' ratios.
    """
    title = f"append throughput (events/s, higher is better; {rounds} blocks each, in turns)"
    if not hash_column:
        title += "; raw rows without the hash column"
    table = Table(title=title)
    for column in ("appenders", "events", "eventstore", "raw sqlite3", "ours/raw", "ev/commit"):
        table.add_column(column, justify="right")
    for scenario in scenarios:
        with tempfile.TemporaryDirectory(prefix="bench-append-") as name:
            figures = await compare(scenario, rounds, Path(name), hash_column=hash_column)
        table.add_row(
            str(scenario.appenders),
            str(scenario.events),
            f"{figures.ours:,.0f}",
            f"{figures.raw:,.0f}",
            f"{figures.ratio:.2f}",
            f"{figures.batch_ours:.0f} / {figures.batch_raw:.0f}",
        )
    return table


def main() -> None:
    """Parse arguments, run the benchmark, print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--events", type=int, default=50_000, help="events per scenario")
    parser.add_argument("--appenders", type=int, nargs="+", default=[1, 50])
    parser.add_argument("--per-append", type=int, default=5, help="events per append")
    parser.add_argument("--size", type=int, default=200, help="payload bytes")
    parser.add_argument("--rounds", type=int, default=25, help="blocks per writer and scenario")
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
