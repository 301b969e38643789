"""The hash chain that makes the log tamper-evident.

Every event carries ``hash``, a SHA-256 over the hash of the previous event in global
order, the hash of the previous event of the same stream, and the event itself (seq,
version, recorded_at, stream, type, data). One digest thus links the event into two
chains: the log's (which fixes the order of all events) and its stream's (which fixes
the stream's history). The first event of the log, and of each stream, links to
:data:`GENESIS`.

Changing, deleting, inserting or reordering an event breaks a link at that event;
cutting off the tail breaks none, which is why callers remember the head
(:class:`Head`) elsewhere.

One digest per event, not one per chain: SHA-256 of a few hundred bytes costs about as
much as the rest of the writer's per-event work together, and the writer runs it for
every event at group-commit rates.

The encoding is fixed: changing it needs a migration that rehashes the log. Every field
is fixed-width or length-prefixed, so no two different events encode alike.
"""

from __future__ import annotations

import hashlib
import struct
from typing import Final, NamedTuple

__all__ = ["GENESIS", "HEADER", "Head", "link"]

GENESIS: Final = bytes(32)
"""The previous hash of the first event of the log and of every stream."""

HEADER: Final = struct.Struct(">QQqIII")
"""seq, version, recorded_at (µs since the epoch), byte lengths of stream, type, data."""


class Head(NamedTuple):
    """The last event of the log: its seq and hash (``Head(0, GENESIS)`` when empty).

    Remembered outside the database, a head lets :func:`eventstore.verify` detect that
    the log was cut off after it (the chain alone cannot).
    """

    seq: int
    hash: bytes


def link(
    previous: bytes,
    previous_in_stream: bytes,
    seq: int,
    stream: bytes,
    version: int,
    type_: bytes,
    recorded_at: int,
    data: bytes,
) -> bytes:
    """Return an event's ``hash``.

    The writer inlines this computation in its hot loop; this function is the
    definition, used by verification and migrations.

    Args:
        previous: ``hash`` of the event before it in the log (:data:`GENESIS` for seq 1).
        previous_in_stream: ``hash`` of the stream's previous event (:data:`GENESIS` for
            version 1).
        seq: The event's seq.
        stream: The stream name, UTF-8.
        version: The event's version in the stream.
        type_: The type name, UTF-8.
        recorded_at: Commit time, integer microseconds since the epoch.
        data: The payload.
    """
    header = HEADER.pack(seq, version, recorded_at, len(stream), len(type_), len(data))
    return hashlib.sha256(
        b"".join((previous, previous_in_stream, header, stream, type_, data))
    ).digest()
