"""Operation events <-> log records: a message's name is its type, its bytes are the payload."""

from __future__ import annotations

from collections.abc import Iterable

from executive_pb.executive.v1 import audit_pb2, events_pb2
from google.protobuf import json_format, message_factory
from google.protobuf.message import DecodeError, Message

from eventstore import NewEvent, ScannedEvent, StoredEvent
from executive import any_types  # noqa: F401  (for its effect: events are printed with their Anys)

_TYPES: dict[str, type[Message]] = {
    name: message_factory.GetMessageClass(desc)
    for name, desc in events_pb2.DESCRIPTOR.message_types_by_name.items()
}
# Events declared beside the service that writes them (not every message of those files).
_TYPES.update({cls.DESCRIPTOR.name: cls for cls in (audit_pb2.OperationForked,)})


class UnknownEventTypeError(ValueError):
    pass


class UndecodableEventError(ValueError):
    """A stored payload does not parse as its type: the log is damaged."""


def encode(event: Message) -> NewEvent:
    return NewEvent(type=event.DESCRIPTOR.name, data=event.SerializeToString(deterministic=True))


def encode_all(events: Iterable[Message]) -> list[NewEvent]:
    return [encode(e) for e in events]


def decode(record: StoredEvent) -> Message:
    return decode_scanned(record[:5])  # (seq, stream, version, type, data)


def decode_scanned(event: ScannedEvent) -> Message:
    """`decode` of an event as `Recorder.scan` reads it: (seq, stream, version, type, data)."""
    seq, stream, version, type_, data = event
    try:
        cls = _TYPES[type_]
    except KeyError:
        raise UnknownEventTypeError(
            f"event {seq} has type {type_!r}, which this executive does not know"
        ) from None
    try:
        return cls.FromString(data)
    except DecodeError as exc:
        raise UndecodableEventError(
            f"event {seq} (stream {stream!r}, version {version}) is not a valid {type_}: {exc}"
        ) from exc


def to_json_line(record: StoredEvent) -> dict[str, object]:
    """The export form of one event (`executive log export`)."""
    return {
        "seq": record.seq,
        "stream": record.stream,
        "version": record.version,
        "type": record.type,
        "recorded_at": record.recorded_at.isoformat(),
        "data": json_format.MessageToDict(decode(record)),
    }
