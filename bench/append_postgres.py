"""``python -m bench.append --db postgresql+asyncpg://USER@HOST:PORT/DB``: the store's
appends on PostgreSQL next to a raw asyncpg group-commit writer, in the same run.

The URL names the server and a database to connect to; the benchmark creates databases
of its own there (so the user needs CREATEDB) and drops them after. Contenders, each on
a fresh database with the table the store's migrations create:

* ``eventstore``: :func:`eventstore.open_postgres`: per batch, ``BEGIN`` and
  ``LOCK TABLE events IN EXCLUSIVE MODE``, the head read under the lock, the
  hash-chained rows, one ``executemany``, ``NOTIFY`` and ``COMMIT``;
* ``raw asyncpg``: a task that takes everything queued, checks versions, and inserts it
  with one ``executemany`` in one transaction (``BEGIN``, insert, ``COMMIT``) on a plain
  asyncpg connection: the same inserts with the same batching, without the lock, the
  head read or the hash (a 32-byte placeholder is written in its place);
* ``2 stores``: the same appenders split over two stores on one database, both
  appending at once (two executives on one log), the lock serialising their batches.

The figures come from blocks taken in turns, as for SQLite (see :mod:`bench.append`).
This is a measurement, not a test: nothing is asserted about the figures.
"""

from __future__ import annotations

import asyncio
import secrets
import statistics
import time
from collections import deque
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from dataclasses import dataclass

import asyncpg
from rich.table import Table
from sqlalchemy import make_url

from bench.append import Appenders, Scenario
from eventstore import NewEvent, SQLRecorder
from migrations import open_postgres

_INSERT = "INSERT INTO events VALUES ($1, $2, $3, $4, $5, $6, $7)"
_PLACEHOLDER_HASH = bytes(range(32))


def _plain(url: str, database: str | None = None) -> str:
    parsed = make_url(url).set(drivername="postgresql")
    if database is not None:
        parsed = parsed.set(database=database)
    return parsed.render_as_string(hide_password=False)


@asynccontextmanager
async def temporary_database(url: str, label: str) -> AsyncIterator[str]:
    """A fresh database on ``url``'s server; yields its ``postgresql+asyncpg`` URL."""
    name = f"bench_append_{label}_{secrets.token_hex(4)}"
    admin = await asyncpg.connect(_plain(url))
    try:
        await admin.execute(f'CREATE DATABASE "{name}"')
        try:
            yield (
                make_url(url)
                .set(drivername="postgresql+asyncpg", database=name)
                .render_as_string(hide_password=False)
            )
        finally:
            await admin.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')
    finally:
        await admin.close()


@dataclass(slots=True)
class _Request:
    stream: str
    events: list[NewEvent]
    expected: int
    future: asyncio.Future[tuple[int, int]]


class RawAsyncpgWriter:
    """Group commit on one asyncpg connection: whatever is queued, in one transaction."""

    def __init__(self, connection: asyncpg.Connection) -> None:
        self._connection = connection
        self._queue: deque[_Request] = deque()
        self._wakeup = asyncio.Event()
        self._closing = False
        self._versions: dict[str, int] = {}
        self._seq = 0
        self.batches = 0
        self.events = 0
        self._task = asyncio.create_task(self._run())

    async def append(self, stream: str, events: list[NewEvent], expected: int) -> object:
        future: asyncio.Future[tuple[int, int]] = asyncio.get_running_loop().create_future()
        self._queue.append(_Request(stream, events, expected, future))
        self._wakeup.set()
        return await future

    async def close(self) -> None:
        self._closing = True
        self._wakeup.set()
        await self._task

    async def _run(self) -> None:
        while True:
            if not self._queue:
                if self._closing:
                    return
                self._wakeup.clear()
                await self._wakeup.wait()
                continue
            batch = list(self._queue)
            self._queue.clear()
            rows, results = [], []
            now = time.time_ns() // 1000
            seq = self._seq
            for request in batch:
                version = self._versions.get(request.stream, 0)
                if version != request.expected:
                    request.future.set_exception(RuntimeError("version conflict"))
                    continue
                first = seq + 1
                for event in request.events:
                    seq += 1
                    version += 1
                    rows.append(
                        (
                            seq,
                            request.stream,
                            version,
                            event.type,
                            event.data,
                            now,
                            _PLACEHOLDER_HASH,
                        )
                    )
                self._versions[request.stream] = version
                results.append((request.future, (first, seq)))
            if rows:
                async with self._connection.transaction():
                    await self._connection.executemany(_INSERT, rows)
                self._seq = seq
                self.batches += 1
                self.events += len(rows)
            for future, value in results:
                if not future.done():
                    future.set_result(value)


class _TwoStores:
    """Appends spread over two stores on one database by stream (two executives)."""

    def __init__(self, first: SQLRecorder, second: SQLRecorder) -> None:
        self._stores = (first, second)

    async def append(self, stream: str, events: list[NewEvent], expected: int) -> object:
        index = int(stream.rsplit("-", 1)[1])  # Appenders' streams are "stream-INDEX".
        return await self._stores[index % 2].append(stream, events, expected)


@dataclass(frozen=True, slots=True)
class Figures:
    ours: float
    raw: float
    two: float
    ratio: float  # median of the blocks' ours/raw
    two_ratio: float  # median of the blocks' two stores/raw
    batch_ours: float
    batch_raw: float


async def compare(scenario: Scenario, rounds: int, url: str) -> Figures:
    """The three contenders side by side, block by block in turns."""
    async with (
        temporary_database(url, "ours") as ours_url,
        temporary_database(url, "raw") as raw_url,
        temporary_database(url, "two") as two_url,
    ):
        # The raw table is the one the migrations make: the same columns and indexes.
        await (await open_postgres(raw_url)).close()
        store = await open_postgres(ours_url)
        first, second = await open_postgres(two_url), await open_postgres(two_url)
        connection = await asyncpg.connect(_plain(raw_url))
        raw = RawAsyncpgWriter(connection)
        try:
            contenders = {
                "ours": Appenders(scenario, store.append),
                "raw": Appenders(scenario, raw.append),
                "two": Appenders(scenario, _TwoStores(first, second).append),
            }
            calls = max(1, scenario.events // (scenario.appenders * scenario.per_append * rounds))
            totals = {name: [0, 0.0] for name in contenders}
            ratios: dict[str, list[float]] = {"ours": [], "two": []}
            order = list(contenders)
            for round_ in range(rounds):
                rates = {}
                for name in order[round_ % 3 :] + order[: round_ % 3]:
                    events, seconds = await contenders[name].block(calls)
                    totals[name][0] += events
                    totals[name][1] += seconds
                    rates[name] = events / seconds
                for name in ratios:
                    ratios[name].append(rates[name] / rates["raw"])

            def rate(name: str) -> float:
                return totals[name][0] / totals[name][1]

            stats = store.stats
            return Figures(
                ours=rate("ours"),
                raw=rate("raw"),
                two=rate("two"),
                ratio=statistics.median(ratios["ours"]),
                two_ratio=statistics.median(ratios["two"]),
                batch_ours=stats.events / max(1, stats.batches),
                batch_raw=raw.events / max(1, raw.batches),
            )
        finally:
            await raw.close()
            await connection.close()
            for opened in (store, first, second):
                await opened.close()


async def run(scenarios: list[Scenario], rounds: int, url: str) -> Table:
    """Compare the contenders on every scenario into a table."""
    title = (
        f"PostgreSQL append throughput (events/s, higher is better; {rounds} blocks each, in turns)"
    )
    table = Table(title=title)
    columns = (
        "appenders",
        "events",
        "eventstore",
        "raw asyncpg",
        "ours/raw",
        "2 stores",
        "2 stores/raw",
        "ev/commit",
    )
    for column in columns:
        table.add_column(column, justify="right")
    for scenario in scenarios:
        figures = await compare(scenario, rounds, url)
        table.add_row(
            str(scenario.appenders),
            str(scenario.events),
            f"{figures.ours:,.0f}",
            f"{figures.raw:,.0f}",
            f"{figures.ratio:.2f}",
            f"{figures.two:,.0f}" if scenario.appenders > 1 else "-",
            f"{figures.two_ratio:.2f}" if scenario.appenders > 1 else "-",
            f"{figures.batch_ours:.0f} / {figures.batch_raw:.0f}",
        )
    return table
