"""Reading the log as it is: committed events as `LoggedEvent`s, in seq order, optionally live.

Shared by the Audit servicer and the CLI (which may read a log file directly): everything takes
a `Recorder` and reads nothing but the log.
"""

from __future__ import annotations

import contextlib
from collections.abc import AsyncIterator, Collection
from dataclasses import dataclass

from executive_pb.executive.v1 import audit_pb2
from google.protobuf import any_pb2, timestamp_pb2
from google.rpc import code_pb2

from eventstore import Recorder, StoredEvent
from executive import codec
from executive.errors import CODE_INVALID_REQUEST, ExecutiveError, InvalidRequestError

LoggedEvent = audit_pb2.LoggedEvent
TYPE_URL_PREFIX = "type.googleapis.com/"
PAGE = 1000


class SeqOutOfRangeError(ExecutiveError):
    """A seq the log does not have (beyond its head, or before a run began)."""

    grpc_code = code_pb2.OUT_OF_RANGE
    status_code = CODE_INVALID_REQUEST


def logged_event(record: StoredEvent) -> LoggedEvent:
    """The wire form of a stored event; the payload keeps the stored bytes as they are."""
    try:
        full_name = codec.decode(record).DESCRIPTOR.full_name
    except codec.UnknownEventTypeError:
        full_name = record.type  # still delivered: the log is what it is
    recorded_at = timestamp_pb2.Timestamp()
    recorded_at.FromMicroseconds(record.recorded_at_us)
    return LoggedEvent(
        seq=record.seq,
        stream=record.stream,
        version=record.version,
        type=record.type,
        recorded_at=recorded_at,
        data=any_pb2.Any(type_url=TYPE_URL_PREFIX + full_name, value=record.data),
        hash=record.hash,
    )


def stored_event(event: LoggedEvent) -> StoredEvent:
    """Back from the wire (the CLI renders both sources through `codec`)."""
    return StoredEvent(
        seq=event.seq,
        stream=event.stream,
        version=event.version,
        type=event.type,
        data=event.data.value,
        recorded_at_us=event.recorded_at.ToMicroseconds(),
        hash=event.hash,
    )


@dataclass(frozen=True)
class StreamFilter:
    streams: Collection[str] = ()
    prefix: str = ""

    def __call__(self, record: StoredEvent) -> bool:
        if self.streams and record.stream not in self.streams:
            return False
        return record.stream.startswith(self.prefix)


async def check_from_seq(store: Recorder, from_seq: int) -> int:
    """The `after_seq` a read from `from_seq` starts at, refusing a seq the log cannot have."""
    if from_seq < 0:
        raise InvalidRequestError(f"from_seq must be >= 0, not {from_seq}")
    after = max(from_seq - 1, 0)
    head = await store.head_seq()
    # A seq beyond head + 1 means the caller saw events this log never had (another log?).
    if after > head:
        raise SeqOutOfRangeError(
            f"from_seq {from_seq} is beyond the log head {head} (the next event is {head + 1})"
        )
    return after


async def events(
    store: Recorder, *, after_seq: int, keep: StreamFilter, follow: bool
) -> AsyncIterator[StoredEvent]:
    """Every event after `after_seq` that `keep` admits, in seq order.

    Without `follow`, up to the head as it was when the call began. With it, the store's
    subscription, which registers for live events before it reads the backlog and drops
    what it already yielded, so catch-up and live neither skip nor repeat an event.
    """
    if follow:
        feed = store.subscribe(after_seq=after_seq)
        async with contextlib.aclosing(feed):  # type: ignore[type-var]
            async for record in feed:
                if keep(record):
                    yield record
        return
    head = await store.head_seq()
    last = after_seq
    while last < head:
        page = await store.read_all(after_seq=last, limit=min(PAGE, head - last))
        if not page:
            return
        for record in page:
            if keep(record):
                yield record
        last = page[-1].seq
