"""Blackboard values (packed ``google.protobuf.Any``) to and from CEL values.

The blackboard maps keys to ``Any``. CEL must see those values unpacked, so a key holding a
message is used as ``pick_result.pose.position.x > 0.1``. :func:`to_cel` turns one ``Any`` into
the Python value the CEL binding (``cel_expr_python``) accepts in an activation:

==========================================  ====================================================
Packed type                                 CEL value
==========================================  ====================================================
``intrinsic_proto.executive.AnyList``       a list of its items, each converted likewise
``google.protobuf.Any`` (nested)            the inner value, converted likewise
any other message                           the unpacked message
==========================================  ====================================================

The binding maps well-known messages to CEL values itself: wrappers (``Int64Value``, ...) to
plain ``int``, ``uint``, ``double``, ``string``, ... (a loop counter is an ``int``), ``Duration``
and ``Timestamp`` to ``duration`` and ``timestamp``, ``Struct``/``Value``/``ListValue`` to
``map``/JSON/``list``. Wrappers stay messages rather than becoming Python scalars on purpose:
the binding truncates Python ``str`` and ``bytes`` at the first NUL character, and a Python
``int`` cannot express CEL ``uint``.

An ``Any`` is resolved by the text after the last ``/`` of its ``type_url`` (clients use
prefixes such as ``type.intrinsic.ai/skills/``), in a descriptor pool (default:
``descriptor_pool.Default()``). The binding itself only resolves ``type.googleapis.com/`` URLs,
so ``Any`` fields *inside* a message get that prefix before the message is handed to CEL.

:func:`from_cel` turns a CEL result into plain Python (``Uint`` marks CEL ``uint``), and
:func:`to_any` packs such a value for the blackboard:

====================================  ==========================================================
Python value                          ``Any`` payload
====================================  ==========================================================
``bool`` / ``int`` / ``Uint``         ``BoolValue`` / ``Int64Value`` / ``UInt64Value``
``float`` / ``str`` / ``bytes``       ``DoubleValue`` / ``StringValue`` / ``BytesValue``
``None``                              ``google.protobuf.Value`` with ``null_value``
``timedelta`` / ``datetime``          ``Duration`` / ``Timestamp`` (naive datetimes are UTC)
``list`` / ``tuple``                  ``intrinsic_proto.executive.AnyList`` of packed items
``dict`` (string keys)                ``google.protobuf.Struct`` (proto3 JSON mapping)
message                               the message itself (an ``Any`` is returned as a copy)
``cel.Type`` (``type(x)``)            ``StringValue`` holding the type name
====================================  ==========================================================

Lists become ``AnyList`` rather than ``ListValue`` because ``ListValue`` holds only JSON values:
it would turn ints into doubles and could not hold messages, bytes or durations at all. An
``AnyList`` round-trips through :func:`to_cel` back into the same CEL list.
"""

from __future__ import annotations

import base64
import datetime
import functools
from collections.abc import Iterator, Mapping
from typing import Any, Final, cast

from cel_expr_python import cel
from executive_pb.intrinsic.executive import any_list_pb2
from google.protobuf import (
    any_pb2,
    descriptor,
    descriptor_pool,
    duration_pb2,
    json_format,
    message_factory,
    struct_pb2,
    timestamp_pb2,
    wrappers_pb2,
)
from google.protobuf.message import Message

__all__ = [
    "ConversionError",
    "Uint",
    "UnresolvableTypeError",
    "duration_problem",
    "from_cel",
    "full_name",
    "timestamp_problem",
    "to_any",
    "to_cel",
    "to_json_value",
    "to_message",
    "type_name",
    "unpack",
]

ANY: Final = "google.protobuf.Any"
ANY_LIST: Final = "intrinsic_proto.executive.AnyList"
_CANONICAL_PREFIX: Final = "type.googleapis.com/"
_INT64_MIN: Final = -(2**63)
_UINT64_MAX: Final = 2**64 - 1


class UnresolvableTypeError(LookupError):
    """An ``Any`` names a message type that is not in the descriptor pool.

    Attributes:
        type_url: The ``type_url`` that could not be resolved.
    """

    def __init__(self, type_url: str) -> None:
        self.type_url = type_url
        super().__init__(
            f"cannot resolve type_url {type_url!r}: no message type {type_name(type_url)!r} "
            "in the descriptor pool"
        )


class ConversionError(TypeError):
    """A value has no protobuf representation (e.g. a map with non-string keys)."""


class Uint(int):
    """A CEL ``uint`` result: an ``int`` that :func:`to_any` packs as ``UInt64Value``."""

    __slots__ = ()

    def __repr__(self) -> str:
        return f"Uint({int(self)})"


def type_name(type_url: str) -> str:
    """Returns the full message name of ``type_url``: the text after its last ``/``."""
    return type_url.rpartition("/")[2]


def full_name(value: object) -> str | None:
    """Returns the full type name of a protobuf message, or None for anything else.

    Comparing names rather than classes also recognises messages of a type from another pool.
    """
    return value.DESCRIPTOR.full_name if isinstance(value, Message) else None


def unpack(value: any_pb2.Any, *, pool: descriptor_pool.DescriptorPool | None = None) -> Message:
    """Unpacks ``value`` into a new message of the type its ``type_url`` names.

    Args:
        value: The packed value.
        pool: Where to look the type up; ``descriptor_pool.Default()`` when ``None``.

    Returns:
        A fresh message; changing it does not change ``value``.

    Raises:
        UnresolvableTypeError: The pool has no message type of that name.
    """
    message = _message_class(pool or descriptor_pool.Default(), value.type_url)()
    message.ParseFromString(value.value)
    return message


def to_cel(value: any_pb2.Any, *, pool: descriptor_pool.DescriptorPool | None = None) -> object:
    """Converts a blackboard value into a value for a CEL activation (see the module docstring).

    Args:
        value: The packed blackboard value.
        pool: Where to resolve message types; ``descriptor_pool.Default()`` when ``None``. It
            must be the pool of the CEL environment that evaluates the result.

    Returns:
        A protobuf message, or a list of converted items for an ``AnyList``.

    Raises:
        UnresolvableTypeError: ``value`` (or an ``AnyList`` item) has an unknown type.
    """
    return _message_to_cel(unpack(value, pool=pool), pool)


def from_cel(value: cel.Value) -> object:
    """Converts a CEL result into plain Python, keeping ``uint`` as :class:`Uint`.

    Lists and maps are converted deeply, ``bytes`` are returned as ``bytes`` (the binding hands
    out ``bytearray``), messages stay messages, durations are ``timedelta`` and timestamps are
    UTC ``datetime`` (both with microsecond precision: the binding drops nanoseconds).
    """
    raw = value.value()
    if isinstance(raw, list):
        return [from_cel(item) for item in raw]
    if isinstance(raw, dict):
        return {key: from_cel(item) for key, item in raw.items()}
    if isinstance(raw, bytearray):
        return bytes(raw)
    if isinstance(raw, int) and not isinstance(raw, bool) and value.type() == cel.Type.UINT:
        return Uint(raw)
    return raw


def to_any(value: object) -> any_pb2.Any:
    """Packs a CEL result (see the module table) into an ``Any``.

    Raises:
        ConversionError: The value (or a nested one) has no protobuf representation.
    """
    if full_name(value) == ANY:
        packed_already: Any = value  # may come from another pool, so no CopyFrom
        return any_pb2.Any(type_url=packed_already.type_url, value=packed_already.value)
    packed = any_pb2.Any()
    # Deterministic bytes: the event log stores them, and a replay must reproduce them.
    packed.Pack(to_message(value), deterministic=True)
    return packed


def to_message(value: object) -> Message:
    """Converts a CEL result into the message :func:`to_any` would pack (see the module table).

    Raises:
        ConversionError: The value (or a nested one) has no protobuf representation.
    """
    if isinstance(value, Message):
        return value
    if value is None:
        return to_json_value(None)
    if isinstance(value, Mapping):
        return _to_struct(value)
    if isinstance(value, list | tuple):
        return any_list_pb2.AnyList(items=[to_any(item) for item in value])
    if isinstance(value, cel.Type):
        return wrappers_pb2.StringValue(value=value.name())
    return _scalar_to_message(value)


def to_json_value(value: object) -> struct_pb2.Value:
    """Converts a value into a ``google.protobuf.Value`` following the proto3 JSON mapping.

    Numbers become doubles (ints beyond 2**53 lose precision), ``bytes`` become base64 strings,
    messages (including durations and timestamps) their JSON form.

    Raises:
        ConversionError: A map has a non-string key, or a value is not representable.
    """
    if isinstance(value, struct_pb2.Value):
        return value
    result = struct_pb2.Value()
    if value is None:
        result.null_value = struct_pb2.NULL_VALUE
    elif isinstance(value, bool):
        result.bool_value = value
    elif isinstance(value, int | float):
        result.number_value = float(value)
    elif isinstance(value, str):
        result.string_value = value
    elif isinstance(value, list | tuple):
        result.list_value.values.extend(to_json_value(item) for item in value)
    elif isinstance(value, Mapping):
        result.struct_value.CopyFrom(_to_struct(value))
    else:
        return _json_value_of_object(value)
    return result


def _message_to_cel(message: Message, pool: descriptor_pool.DescriptorPool | None) -> object:
    name = message.DESCRIPTOR.full_name
    if name == ANY_LIST:
        return [to_cel(item, pool=pool) for item in cast(any_list_pb2.AnyList, message).items]
    if name == ANY:
        return to_cel(cast(any_pb2.Any, message), pool=pool)
    if _contains_any(message.DESCRIPTOR):
        _canonicalize_any_fields(message)
    return message


@functools.lru_cache(maxsize=1024)
def _message_class(pool: descriptor_pool.DescriptorPool, type_url: str) -> type[Message]:
    try:
        message_descriptor = pool.FindMessageTypeByName(type_name(type_url))
    except KeyError:
        raise UnresolvableTypeError(type_url) from None
    return message_factory.GetMessageClass(message_descriptor)


@functools.cache
def _contains_any(message_descriptor: descriptor.Descriptor) -> bool:
    """Whether messages of this type can hold an ``Any`` anywhere below them."""
    seen: set[str] = set()
    pending = [message_descriptor]
    while pending:
        current = pending.pop()
        if current.full_name in seen:
            continue  # recursive types (ExtendedStatus.context) would loop forever
        seen.add(current.full_name)
        for field in current.fields:
            if field.message_type is not None:
                if field.message_type.full_name == ANY:
                    return True
                pending.append(field.message_type)
    return False


def _canonicalize_any_fields(message: Message) -> None:
    """Rewrites every nested ``Any.type_url`` to the prefix the CEL binding can resolve."""
    for field, value in message.ListFields():
        if field.message_type is None or not (
            field.message_type.full_name == ANY or _contains_any(field.message_type)
        ):
            continue
        for item in _field_messages(field, value):
            if full_name(item) == ANY:
                packed: Any = item
                packed.type_url = _CANONICAL_PREFIX + type_name(packed.type_url)
            else:
                _canonicalize_any_fields(item)


def _field_messages(field: descriptor.FieldDescriptor, value: Any) -> Iterator[Message]:
    """Yields the messages a set message-typed field holds (one, repeated or map values)."""
    if field.message_type.GetOptions().map_entry:
        if field.message_type.fields_by_name["value"].message_type is not None:
            yield from value.values()
    elif field.is_repeated:
        yield from value
    else:
        yield value


def _scalar_to_message(value: object) -> Message:
    if isinstance(value, bool):
        return wrappers_pb2.BoolValue(value=value)
    if isinstance(value, Uint):
        _check_range(value, 0, _UINT64_MAX, "uint64")
        return wrappers_pb2.UInt64Value(value=value)
    if isinstance(value, int):
        _check_range(value, _INT64_MIN, -_INT64_MIN - 1, "int64")
        return wrappers_pb2.Int64Value(value=value)
    if isinstance(value, float):
        return wrappers_pb2.DoubleValue(value=value)
    if isinstance(value, str):
        return wrappers_pb2.StringValue(value=value)
    if isinstance(value, bytes | bytearray):
        return wrappers_pb2.BytesValue(value=bytes(value))
    return _time_to_message(value)


def _time_to_message(value: object) -> Message:
    if isinstance(value, datetime.timedelta):
        duration = duration_pb2.Duration()
        duration.FromTimedelta(value)
        return duration
    if isinstance(value, datetime.datetime):
        timestamp = timestamp_pb2.Timestamp()
        timestamp.FromDatetime(value)
        return timestamp
    raise ConversionError(f"cannot convert a {type(value).__name__} into a protobuf value")


def _check_range(value: int, low: int, high: int, kind: str) -> None:
    if not low <= value <= high:
        raise ConversionError(f"integer {value} is out of range for {kind}")


def _to_struct(value: Mapping[object, object]) -> struct_pb2.Struct:
    struct = struct_pb2.Struct()
    for key, item in value.items():
        if not isinstance(key, str):
            raise ConversionError(
                f"cannot convert a map with a {type(key).__name__} key into google.protobuf.Struct"
                " (only string keys are allowed)"
            )
        struct.fields[key].CopyFrom(to_json_value(item))
    return struct


def _json_value_of_object(value: object) -> struct_pb2.Value:
    if isinstance(value, bytes | bytearray):
        return to_json_value(base64.b64encode(value).decode("ascii"))
    if isinstance(value, datetime.timedelta | datetime.datetime | cel.Type):
        value = to_message(value)
    if isinstance(value, Message):
        result = struct_pb2.Value()
        try:
            json_format.Parse(json_format.MessageToJson(value), result)
        except (json_format.Error, TypeError, KeyError) as error:
            raise ConversionError(
                f"cannot convert a {value.DESCRIPTOR.full_name} into a JSON value: {error}"
            ) from error
        return result
    raise ConversionError(f"cannot convert a {type(value).__name__} into a JSON value")


# The ranges google/protobuf/duration.proto and timestamp.proto allow.
MAX_DURATION_SECONDS: Final = 315_576_000_000
MIN_TIMESTAMP_SECONDS: Final = -62_135_596_800  # 0001-01-01T00:00:00Z
MAX_TIMESTAMP_SECONDS: Final = 253_402_300_799  # 9999-12-31T23:59:59Z


def duration_problem(value: duration_pb2.Duration) -> str:
    """Why `value` is not a valid Duration ("" if it is): converting it would overflow."""
    seconds, nanos = value.seconds, value.nanos
    if not -MAX_DURATION_SECONDS <= seconds <= MAX_DURATION_SECONDS:
        return f"seconds {seconds} is outside ±{MAX_DURATION_SECONDS}"
    if not -999_999_999 <= nanos <= 999_999_999:
        return f"nanos {nanos} is outside ±999999999"
    if seconds and nanos and (seconds < 0) != (nanos < 0):
        return f"seconds {seconds} and nanos {nanos} differ in sign"
    return ""


def timestamp_problem(value: timestamp_pb2.Timestamp) -> str:
    """Why `value` is not a valid Timestamp ("" if it is)."""
    if not MIN_TIMESTAMP_SECONDS <= value.seconds <= MAX_TIMESTAMP_SECONDS:
        return f"seconds {value.seconds} is outside years 1 to 9999"
    if not 0 <= value.nanos <= 999_999_999:
        return f"nanos {value.nanos} is outside 0 to 999999999"
    return ""
