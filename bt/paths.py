"""Parameter assignment paths: writing CEL results into a copy of a skill's parameters.

A task node's ``BehaviorCall`` carries ``parameters`` (an ``Any``) and ``assignments``, each a
``parameter_path`` and a ``cel_expression``. The effective parameters are a copy of
``parameters`` with every assignment's result written at its path.

Path syntax: dot-separated field names, each optionally followed by an index, e.g. ``a``,
``a.b.c``, ``a[3]``, ``a[3].b``; ``a[*]`` appends to a repeated field and may only be the last
element. Map fields cannot be addressed.

Rules for the written value (a CEL result, see :func:`bt.values.from_cel`):

* Scalars: ``int`` into any integer field (range-checked) and into float/double fields;
  ``float`` into float/double; ``bool`` only into bool (and ``True`` is never an int);
  ``str`` into string, ``bytes`` into bytes; a ``str`` (value name) or ``int`` (number) into an
  enum. Wrapper messages (``Int64Value``, ..., or an ``Any`` holding one) count as their value.
* Message fields: a message of the field's type, or an ``Any`` holding one (copied in);
  ``google.protobuf.Any`` fields take anything :func:`bt.values.to_any` can pack; wrapper
  fields take their scalar; ``Struct``/``ListValue``/``Value`` take JSON-like values; other
  fields take values whose :func:`bt.values.to_message` form has their type (``timedelta``
  for ``Duration``, ``datetime`` for ``Timestamp``, a list for ``AnyList``).
* Repeated fields: without an index, a ``list`` (or ``AnyList``) replaces the contents;
  ``[i]`` replaces one element, ``[*]`` appends one.
* ``None`` (CEL ``null``) clears the field (not an element: ``a[0]``/``a[*]`` reject it).
"""

from __future__ import annotations

import functools
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Final, cast

from google.protobuf import any_pb2, descriptor, descriptor_pool, message_factory
from google.protobuf.descriptor import FieldDescriptor
from google.protobuf.message import Message

from bt import values

__all__ = ["PathElement", "PathError", "apply_assignments", "assign", "parse_path"]

_FD = FieldDescriptor  # short name for the CPPTYPE_*/TYPE_* constants
_ELEMENT: Final = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+|\*)\])?")
# FieldDescriptor.TYPE_INT32 -> "int32", ... for error messages.
_TYPE_NAMES: Final = {
    getattr(_FD, name): name.removeprefix("TYPE_").lower()
    for name in dir(_FD)
    if name.startswith("TYPE_")
}
_INT_RANGES: Final = {
    _FD.CPPTYPE_INT32: (-(2**31), 2**31 - 1),
    _FD.CPPTYPE_INT64: (-(2**63), 2**63 - 1),
    _FD.CPPTYPE_UINT32: (0, 2**32 - 1),
    _FD.CPPTYPE_UINT64: (0, 2**64 - 1),
}
_SCALAR_TYPES: Final[dict[int, tuple[type, ...]]] = {
    _FD.CPPTYPE_BOOL: (bool,),
    _FD.CPPTYPE_FLOAT: (int, float),
    _FD.CPPTYPE_DOUBLE: (int, float),
    _FD.CPPTYPE_STRING: (str,),
    **dict.fromkeys(_INT_RANGES, (int,)),
}
_WRAPPERS: Final = frozenset(
    f"google.protobuf.{name}Value"
    for name in ("Bool", "Int32", "Int64", "UInt32", "UInt64", "Float", "Double", "String", "Bytes")
)
_JSON_TYPES: Final = {
    "google.protobuf.Struct": "struct_value",
    "google.protobuf.ListValue": "list_value",
    "google.protobuf.Value": None,
}


class PathError(ValueError):
    """A parameter path is malformed, does not fit the message, or the value does not fit."""


@dataclass(frozen=True, slots=True)
class PathElement:
    """One step of a path: a field name with an optional index or append marker.

    Attributes:
        field: The field name.
        index: ``3`` for ``field[3]``; ``None`` without an index.
        append: True for ``field[*]``.
    """

    field: str
    index: int | None = None
    append: bool = False

    def __str__(self) -> str:
        if self.append:
            return f"{self.field}[*]"
        return self.field if self.index is None else f"{self.field}[{self.index}]"


@functools.lru_cache(maxsize=4096)
def parse_path(path: str) -> tuple[PathElement, ...]:
    """Parses a parameter path; used to reject bad paths when a tree is loaded.

    Raises:
        PathError: The path is empty or malformed, or ``[*]`` is not at its end.
    """
    if not path:
        raise PathError("empty parameter path")
    elements = tuple(_parse_element(path, text) for text in path.split("."))
    if any(element.append for element in elements[:-1]):
        raise PathError(f"parameter path {path!r}: '[*]' (append) is only allowed at the end")
    return elements


def assign(
    message: Message,
    path: str,
    value: object,
    *,
    pool: descriptor_pool.DescriptorPool | None = None,
) -> None:
    """Writes ``value`` into ``message`` at ``path``, in place (see the module rules).

    Args:
        message: The message to change.
        path: Where to write, e.g. ``"grasp.poses[2].x"``.
        value: A CEL result: Python scalar, list, dict, message, ``timedelta``, ...
        pool: Resolves ``Any`` values that are unpacked into scalars.

    Raises:
        PathError: The path is malformed, names a missing, map or mis-indexed field, or
            ``value`` does not fit the field; the message names the path and the types.
    """
    elements = parse_path(path)
    target = message
    for element in elements[:-1]:
        target = _descend(target, element, path)
    _write(target, elements[-1], value, _Context(path, pool))


def apply_assignments(
    parameters: any_pb2.Any,
    assignments: Iterable[tuple[str, object]],
    *,
    pool: descriptor_pool.DescriptorPool | None = None,
) -> any_pb2.Any:
    """Returns a copy of ``parameters`` with every ``(path, value)`` assigned, in order.

    The copy keeps the original ``type_url`` (prefix included); ``parameters`` is not changed.

    Raises:
        bt.values.UnresolvableTypeError: The parameters' type is not in ``pool``.
        PathError: An assignment does not fit.
    """
    assignments = list(assignments)
    result = any_pb2.Any()
    result.CopyFrom(parameters)
    if not assignments:
        return result  # nothing to write: keep the client's bytes exactly
    message = values.unpack(parameters, pool=pool)
    for path, value in assignments:
        assign(message, path, value, pool=pool)
    result.value = message.SerializeToString(deterministic=True)
    return result


@dataclass(frozen=True, slots=True)
class _Context:
    path: str
    pool: descriptor_pool.DescriptorPool | None


def _parse_element(path: str, text: str) -> PathElement:
    match = _ELEMENT.fullmatch(text)
    if match is None:
        what = "empty element" if not text else f"malformed element {text!r}"
        raise PathError(
            f"parameter path {path!r}: {what} (expected 'field', 'field[N]' or 'field[*]')"
        )
    name, index = match.groups()
    if index == "*":
        return PathElement(name, append=True)
    return PathElement(name, None if index is None else int(index))


def _field(message: Message, element: PathElement, path: str) -> FieldDescriptor:
    """Looks up the element's field, rejecting unknown and map fields."""
    message_type = message.DESCRIPTOR
    field = message_type.fields_by_name.get(element.field)
    if field is None:
        raise PathError(
            f"parameter path {path!r}: {message_type.full_name} has no field {element.field!r}"
        )
    if _is_map(field):
        raise PathError(f"parameter path {path!r}: map field {field.full_name} cannot be addressed")
    if element.index is not None and not field.is_repeated:
        raise PathError(f"parameter path {path!r}: field {field.full_name} is not repeated")
    return field


def _descend(message: Message, element: PathElement, path: str) -> Message:
    """Returns the sub-message an inner path element names."""
    field = _field(message, element, path)
    if field.message_type is None:
        raise PathError(
            f"parameter path {path!r}: field {field.full_name} is a {_type_label(field)}, "
            "not a message"
        )
    if not field.is_repeated:
        return getattr(message, field.name)
    if element.index is None:
        raise PathError(f"parameter path {path!r}: repeated field {field.full_name} needs an index")
    container = getattr(message, field.name)
    _check_index(container, element.index, field, path)
    return container[element.index]


def _write(message: Message, element: PathElement, value: object, context: _Context) -> None:
    field = _field(message, element, context.path)
    if value is None and element.index is None and not element.append:
        message.ClearField(field.name)
    elif field.is_repeated:
        _write_repeated(getattr(message, field.name), field, element, value, context)
    elif field.message_type is not None:
        getattr(message, field.name).CopyFrom(_coerce_message(value, field, context))
    else:
        setattr(message, field.name, _coerce_scalar(value, field, context))


def _write_repeated(
    container: Any,
    field: FieldDescriptor,
    element: PathElement,
    value: object,
    context: _Context,
) -> None:
    if element.append:
        _extend(container, field, [_coerce(value, field, context)])
    elif element.index is not None:
        _check_index(container, element.index, field, context.path)
        item = _coerce(value, field, context)
        if field.message_type is None:
            container[element.index] = item
        else:
            container[element.index].CopyFrom(item)
    else:
        items = [_coerce(item, field, context) for item in _as_sequence(value, field, context)]
        del container[:]
        _extend(container, field, items)


def _extend(container: Any, field: FieldDescriptor, items: list[object]) -> None:
    if field.message_type is None:
        container.extend(items)
    else:
        for item in items:
            container.add().CopyFrom(item)


def _as_sequence(value: object, field: FieldDescriptor, context: _Context) -> Sequence[object]:
    """The items a whole repeated field is set to: a list, tuple or ``AnyList``."""
    if isinstance(value, list | tuple):
        return value
    if values.full_name(value) == values.ANY_LIST:
        any_list: Any = value
        return list(any_list.items)
    raise _mismatch(value, field, context, expected="a list")


def _check_index(
    container: Sequence[object], index: int, field: FieldDescriptor, path: str
) -> None:
    if index >= len(container):
        raise PathError(
            f"parameter path {path!r}: index {index} is out of range for {field.full_name}, "
            f"which has {len(container)} element(s) (use [*] to append)"
        )


def _coerce(value: object, field: FieldDescriptor, context: _Context) -> object:
    """Converts one element (or a singular value) to what ``field`` stores."""
    if field.message_type is not None:
        return _coerce_message(value, field, context)
    return _coerce_scalar(value, field, context)


def _coerce_scalar(value: object, field: FieldDescriptor, context: _Context) -> object:
    value = _unwrap(value, context)
    if field.cpp_type == _FD.CPPTYPE_ENUM:
        return _coerce_enum(value, field, context)
    if field.cpp_type == _FD.CPPTYPE_STRING and field.type == _FD.TYPE_BYTES:
        if isinstance(value, bytes | bytearray):
            return bytes(value)
        raise _mismatch(value, field, context)
    accepted = _SCALAR_TYPES[field.cpp_type]
    # bool is an int subclass in Python, but CEL keeps them apart: True is not 1 here.
    if not isinstance(value, accepted) or (isinstance(value, bool) and bool not in accepted):
        raise _mismatch(value, field, context)
    if field.cpp_type in _INT_RANGES:
        _check_range(cast(int, value), field, context)
    if field.cpp_type in (_FD.CPPTYPE_FLOAT, _FD.CPPTYPE_DOUBLE):
        return float(cast(float, value))
    return value


def _coerce_enum(value: object, field: FieldDescriptor, context: _Context) -> int:
    enum_type = field.enum_type
    if isinstance(value, str):
        enum_value = enum_type.values_by_name.get(value)
        if enum_value is None:
            names = ", ".join(enum_type.values_by_name)
            raise PathError(
                f"parameter path {context.path!r}: {value!r} is not a value of "
                f"{enum_type.full_name} (one of {names})"
            )
        return enum_value.number
    if not isinstance(value, int) or isinstance(value, bool):
        raise _mismatch(value, field, context)
    low, high = _INT_RANGES[_FD.CPPTYPE_INT32]
    if not low <= value <= high or (
        enum_type.is_closed and value not in enum_type.values_by_number
    ):
        raise PathError(
            f"parameter path {context.path!r}: {value} is not a value of {enum_type.full_name}"
        )
    return value


def _check_range(value: int, field: FieldDescriptor, context: _Context) -> None:
    low, high = _INT_RANGES[field.cpp_type]
    if not low <= value <= high:
        raise PathError(
            f"parameter path {context.path!r}: {value} is out of range for field "
            f"{field.full_name} ({_type_label(field)})"
        )


def _unwrap(value: object, context: _Context) -> object:
    """A wrapper message (or an ``Any`` holding one) stands for its value."""
    dynamic: Any = value  # protobuf messages of these types share no typed base
    if values.full_name(value) == values.ANY and values.type_name(dynamic.type_url) in _WRAPPERS:
        dynamic = values.unpack(dynamic, pool=context.pool)
    return dynamic.value if values.full_name(dynamic) in _WRAPPERS else dynamic


def _coerce_message(value: object, field: FieldDescriptor, context: _Context) -> Message:
    """Returns a message of the field's type built from ``value``."""
    target = field.message_type
    name = target.full_name
    if name == values.ANY:
        return _pack(value, field, context)
    dynamic: Any = value
    if values.full_name(value) == name:
        return _same_type(dynamic, target)
    if values.full_name(value) == values.ANY and values.type_name(dynamic.type_url) == name:
        return _parse(target, dynamic.value)
    if name in _WRAPPERS:
        wrapper: Any = _new(target)
        wrapper.value = _coerce_scalar(value, target.fields_by_name["value"], context)
        return wrapper
    if name in _JSON_TYPES:
        return _json_message(value, field, context)
    return _converted_message(value, field, context)


def _same_type(value: Message, target: descriptor.Descriptor) -> Message:
    # CopyFrom needs the very same descriptor; a same-named type from another pool goes by bytes.
    return value if value.DESCRIPTOR is target else _parse(target, value.SerializeToString())


def _pack(value: object, field: FieldDescriptor, context: _Context) -> Message:
    try:
        return values.to_any(value)
    except values.ConversionError as error:
        raise PathError(
            f"parameter path {context.path!r}: field {field.full_name}: {error}"
        ) from error


def _json_message(value: object, field: FieldDescriptor, context: _Context) -> Message:
    """Builds a ``Struct``, ``ListValue`` or ``Value`` from a JSON-like value."""
    member = _JSON_TYPES[field.message_type.full_name]
    if (member == "struct_value" and not isinstance(value, Mapping)) or (
        member == "list_value" and not isinstance(value, list | tuple)
    ):
        raise _mismatch(value, field, context)
    try:
        json_value = values.to_json_value(value)
    except values.ConversionError as error:
        raise PathError(
            f"parameter path {context.path!r}: field {field.full_name}: {error}"
        ) from error
    return getattr(json_value, member) if member else json_value


def _converted_message(value: object, field: FieldDescriptor, context: _Context) -> Message:
    """Accepts a value whose :func:`bt.values.to_message` form has the field's type.

    That covers ``timedelta`` for ``Duration``, ``datetime`` for ``Timestamp`` and a list for
    ``AnyList``.
    """
    try:
        converted = values.to_message(value)
    except values.ConversionError:
        converted = None
    if converted is None or converted.DESCRIPTOR.full_name != field.message_type.full_name:
        raise _mismatch(value, field, context)
    return _same_type(converted, field.message_type)


def _new(message_type: descriptor.Descriptor) -> Message:
    return message_factory.GetMessageClass(message_type)()


def _parse(message_type: descriptor.Descriptor, data: bytes) -> Message:
    message = _new(message_type)
    message.ParseFromString(data)
    return message


def _is_map(field: FieldDescriptor) -> bool:
    return field.message_type is not None and field.message_type.GetOptions().map_entry


def _type_label(field: FieldDescriptor) -> str:
    """The field's declared type, e.g. ``repeated intrinsic_proto.status.ExtendedStatus``."""
    base = _element_label(field)
    return f"repeated {base}" if field.is_repeated else base


def _element_label(field: FieldDescriptor) -> str:
    if field.message_type is not None:
        return field.message_type.full_name
    if field.enum_type is not None:
        return field.enum_type.full_name
    return _TYPE_NAMES[field.type]


def _value_label(value: object) -> str:
    if isinstance(value, Message):
        return value.DESCRIPTOR.full_name
    return f"{type(value).__name__} {value!r:.60}"


def _mismatch(
    value: object, field: FieldDescriptor, context: _Context, *, expected: str = ""
) -> PathError:
    """The error for a value that does not fit (one element of) ``field``."""
    return PathError(
        f"parameter path {context.path!r}: cannot assign {_value_label(value)} to field "
        f"{field.full_name} (expects {expected or _element_label(field)})"
    )
