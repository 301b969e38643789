"""Reading an operation's history: its stream, decoded, from an open store or a log file."""

from __future__ import annotations

import asyncio
from pathlib import Path

from google.protobuf.message import Message

from eventstore import Recorder
from executive import codec
from executive.streams import stream_name
from migrations import open_sqlite


async def operation_events(store: Recorder, name: str) -> list[Message]:
    """Every event of operation `name`'s stream, decoded, in order."""
    return [codec.decode(r) for r in await store.read_stream(stream_name(name))]


def read_operation_events(db: str | Path, name: str) -> list[Message]:
    """`operation_events` from the log file `db` (opened and closed here)."""

    async def read() -> list[Message]:
        async with await open_sqlite(db) as store:
            return await operation_events(store, name)

    return asyncio.run(read())
