"""Helpers of the event store tests that look at the file behind the store's back."""

from __future__ import annotations

import hashlib
import sqlite3
import struct
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any

from eventstore import GENESIS, StoredEvent

EPOCH = datetime(1970, 1, 1, tzinfo=UTC)


def raw_rows(
    path: Path, columns: str = "seq, stream, version, type, data"
) -> list[tuple[Any, ...]]:
    """Rows of the events table as an independent sqlite3 connection sees them, by seq."""
    connection = sqlite3.connect(path)
    try:
        return connection.execute(f"SELECT {columns} FROM events ORDER BY seq").fetchall()
    finally:
        connection.close()


def raw_execute(path: Path, sql: str, parameters: tuple[Any, ...] = ()) -> None:
    """Run one statement on the file with an independent sqlite3 connection and commit."""
    connection = sqlite3.connect(path)
    try:
        with connection:
            connection.execute(sql, parameters)
    finally:
        connection.close()


def spec_hash(previous: bytes, previous_in_stream: bytes, e: StoredEvent) -> bytes:
    """The hash as eventstore.chain documents it, written out independently."""
    stream, type_ = e.stream.encode(), e.type.encode()
    micros = (e.recorded_at - EPOCH) // timedelta(microseconds=1)
    header = struct.pack(">QQqIII", e.seq, e.version, micros, len(stream), len(type_), len(e.data))
    content = previous + previous_in_stream + header + stream + type_ + e.data
    return hashlib.sha256(content).digest()


def check_chain(log: list[StoredEvent]) -> None:
    previous = GENESIS
    last: dict[str, bytes] = {}
    for e in log:
        assert e.hash == spec_hash(previous, last.get(e.stream, GENESIS), e), e.seq
        previous = last[e.stream] = e.hash
