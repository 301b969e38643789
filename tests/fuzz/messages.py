"""Hypothesis strategies for any protobuf message, built from its descriptor.

Every scalar type with its edge values, enums with unknown numbers (open enums), nested messages
to a depth, repeated fields, maps, oneofs (at most one member set), and `google.protobuf.Any`
fields holding a packed message, a wrong type_url or garbage bytes. Strings and integers are
now and then taken from a `Vocabulary` of names the server knows (the live operation, its tree
and node ids, blackboard keys...), so that random requests reach past the "not found" checks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from executive_pb.executive.v1 import sim_pb2
from executive_pb.intrinsic.executive import any_list_pb2, behavior_tree_pb2
from google.protobuf import (
    any_pb2,
    descriptor,
    duration_pb2,
    empty_pb2,
    field_mask_pb2,
    message_factory,
    struct_pb2,
    timestamp_pb2,
    wrappers_pb2,
)
from google.protobuf.message import Message
from hypothesis import strategies as st

FD = descriptor.FieldDescriptor

INT32 = (0, 1, -1, 2**31 - 1, -(2**31))
INT64 = (0, 1, -1, 2**63 - 1, -(2**63), 2**53 + 1)
UINT32 = (0, 1, 2**32 - 1)
UINT64 = (0, 1, 2**64 - 1)
FLOATS = (0.0, -0.0, math.inf, -math.inf, math.nan, 1e-45, 3.4e38)
DOUBLES = (0.0, -0.0, math.inf, -math.inf, math.nan, 5e-324, 1.7e308)
EDGE_STRINGS = ("", " ", "\x00", "../escape", "a" * 5000, "ünïcödé ✓", "*", "operation-", "$")


def _ints(low: int, high: int, edges: tuple[int, ...]) -> st.SearchStrategy[int]:
    return st.one_of(st.sampled_from(edges), st.integers(low, high))


SCALARS: dict[int, st.SearchStrategy[object]] = {
    FD.TYPE_INT32: _ints(-(2**31), 2**31 - 1, INT32),
    FD.TYPE_SINT32: _ints(-(2**31), 2**31 - 1, INT32),
    FD.TYPE_SFIXED32: _ints(-(2**31), 2**31 - 1, INT32),
    FD.TYPE_INT64: _ints(-(2**63), 2**63 - 1, INT64),
    FD.TYPE_SINT64: _ints(-(2**63), 2**63 - 1, INT64),
    FD.TYPE_SFIXED64: _ints(-(2**63), 2**63 - 1, INT64),
    FD.TYPE_UINT32: _ints(0, 2**32 - 1, UINT32),
    FD.TYPE_FIXED32: _ints(0, 2**32 - 1, UINT32),
    FD.TYPE_UINT64: _ints(0, 2**64 - 1, UINT64),
    FD.TYPE_FIXED64: _ints(0, 2**64 - 1, UINT64),
    FD.TYPE_FLOAT: st.one_of(st.sampled_from(FLOATS), st.floats(width=32)),
    FD.TYPE_DOUBLE: st.one_of(st.sampled_from(DOUBLES), st.floats()),
    FD.TYPE_BOOL: st.booleans(),
    FD.TYPE_BYTES: st.binary(max_size=64),
}
INT_TYPES = frozenset(
    t for t in SCALARS if t not in (FD.TYPE_FLOAT, FD.TYPE_DOUBLE, FD.TYPE_BOOL, FD.TYPE_BYTES)
)
INT_RANGES = {
    FD.TYPE_INT32: (-(2**31), 2**31 - 1),
    FD.TYPE_SINT32: (-(2**31), 2**31 - 1),
    FD.TYPE_SFIXED32: (-(2**31), 2**31 - 1),
    FD.TYPE_UINT32: (0, 2**32 - 1),
    FD.TYPE_FIXED32: (0, 2**32 - 1),
    FD.TYPE_UINT64: (0, 2**64 - 1),
    FD.TYPE_FIXED64: (0, 2**64 - 1),
}

# Messages an Any is packed with: the types skills take and trees hold, and a few others.
PACKABLE = (
    wrappers_pb2.StringValue,
    wrappers_pb2.Int64Value,
    wrappers_pb2.DoubleValue,
    wrappers_pb2.BoolValue,
    wrappers_pb2.BytesValue,
    duration_pb2.Duration,
    timestamp_pb2.Timestamp,
    empty_pb2.Empty,
    struct_pb2.Value,
    any_list_pb2.AnyList,
    behavior_tree_pb2.BehaviorTree,
    sim_pb2.PickParams,
    sim_pb2.PlaceParams,
    sim_pb2.MoveToPoseParams,
    sim_pb2.MoveJointsParams,
    sim_pb2.LocateParams,
)

# Field-mask paths: real ones of RunMetadata and Operation, and nonsense.
MASK_PATHS = (
    "operation_state",
    "behavior_tree",
    "behavior_tree.root",
    "behavior_tree.root.state",
    "behavior_tree_state",
    "diagnostics",
    "diagnostics.title",
    "execution_mode",
    "operation_state.nope",
    "no_such_field",
    "behavior_tree..root",
    "",
    "*",
    "behavior_tree.root.children",
)


# String fields that name something the server knows: mostly drawn from that kind of name.
NAMED_FIELDS = {
    "name": "operation",
    "operation_name": "operation",
    "tree_id": "tree",
    "start_tree_id": "tree",
    "skill_id": "skill",
    "key": "key",
    "handle": "snapshot",
    "scene_id": "scene",
    "scope": "scope",
}


@dataclass
class Vocabulary:
    """Names the server knows right now, refreshed by the test between requests."""

    strings: dict[str, list[str]] = field(default_factory=dict)
    ints: list[int] = field(default_factory=list)

    KINDS = ("operation", "tree", "skill", "key", "scope", "snapshot", "scene", "gone")

    def string(self, kind: str, index: int) -> str:
        known = self.strings.get(kind) or [""]
        return known[index % len(known)]

    def integer(self, index: int) -> int:
        return self.ints[index % len(self.ints)] if self.ints else index


def _known_string(vocab: Vocabulary) -> st.SearchStrategy[str]:
    return st.tuples(st.sampled_from(Vocabulary.KINDS), st.integers(0, 100)).map(
        lambda pick: vocab.string(*pick)
    )


def strings(vocab: Vocabulary) -> st.SearchStrategy[str]:
    return st.one_of(
        st.text(max_size=12),
        st.sampled_from(EDGE_STRINGS),
        _known_string(vocab),
        _known_string(vocab),
    )


def _int_field(kind: int, vocab: Vocabulary) -> st.SearchStrategy[int]:
    low, high = INT_RANGES.get(kind, (-(2**63), 2**63 - 1))
    # Clamped, not filtered: the vocabulary changes between examples, and a filter would make
    # hypothesis draw a different number of times for the same choices.
    known = st.integers(0, 100).map(lambda i: min(max(vocab.integer(i), low), high))
    return st.one_of(SCALARS[kind], known, known)  # type: ignore[arg-type]


class MessageStrategies:
    """Random messages of any type; `depth` bounds nesting (trees are recursive)."""

    def __init__(self, vocab: Vocabulary, *, depth: int = 4, max_repeated: int = 3) -> None:
        self.vocab = vocab
        self.depth = depth
        self.max_repeated = max_repeated

    def of(
        self, desc: descriptor.Descriptor, depth: int | None = None
    ) -> st.SearchStrategy[Message]:
        return self._message(desc, self.depth if depth is None else depth)

    def any_payload(self, depth: int) -> st.SearchStrategy[any_pb2.Any]:
        """An Any: a packed message, a known type_url over garbage, or a made-up type_url."""

        def pack(message: Message) -> any_pb2.Any:
            out = any_pb2.Any()
            out.Pack(message)
            return out

        packed = st.sampled_from(PACKABLE).flatmap(
            lambda cls: self._message(cls.DESCRIPTOR, max(depth - 1, 0)).map(pack)
        )
        garbage = st.builds(
            any_pb2.Any,
            type_url=st.sampled_from(PACKABLE).map(
                lambda cls: f"type.googleapis.com/{cls.DESCRIPTOR.full_name}"
            ),
            value=st.binary(min_size=1, max_size=32),
        )
        made_up = st.builds(
            any_pb2.Any,
            type_url=st.one_of(
                strings(self.vocab), st.just("type.googleapis.com/no.such.Type"), st.just("/")
            ),
            value=st.binary(max_size=16),
        )
        return st.one_of(packed, packed, garbage, made_up)

    def _message(self, desc: descriptor.Descriptor, depth: int) -> st.SearchStrategy[Message]:
        if desc.full_name == "google.protobuf.Any":
            return self.any_payload(depth)
        if desc.full_name == "google.protobuf.FieldMask":
            return st.lists(
                st.one_of(st.sampled_from(MASK_PATHS), st.text(max_size=8)), max_size=4
            ).map(lambda paths: field_mask_pb2.FieldMask(paths=paths))
        cls = message_factory.GetMessageClass(desc)

        @st.composite
        def build(draw: st.DrawFn) -> Message:
            message = cls()
            if depth <= 0:
                return message
            chosen_oneof: dict[str, str] = {}
            for oneof in desc.oneofs:
                members = [f.name for f in oneof.fields]
                chosen_oneof[oneof.name] = draw(st.sampled_from([*members, ""]))
            for f in desc.fields:
                oneof = f.containing_oneof
                if oneof is not None:
                    if chosen_oneof[oneof.name] != f.name:
                        continue
                elif draw(st.integers(0, 3)) < (1 if f.name in NAMED_FIELDS else 2):
                    continue  # shrinks towards unset; names are mostly set
                self._set(draw, message, f, depth)
            return message

        return build()

    def _value(self, f: FD, depth: int) -> st.SearchStrategy[object]:
        if f.type == FD.TYPE_STRING and f.name in NAMED_FIELDS:
            known = st.integers(0, 100).map(
                lambda i, kind=NAMED_FIELDS[f.name]: self.vocab.string(kind, i)
            )
            return st.one_of(known, known, known, strings(self.vocab))
        if f.type == FD.TYPE_MESSAGE or f.type == FD.TYPE_GROUP:
            return self._message(f.message_type, depth - 1)
        if f.type == FD.TYPE_ENUM:
            known = st.sampled_from([v.number for v in f.enum_type.values])
            if f.enum_type.is_closed:
                return known
            return st.one_of(known, known, st.integers(-(2**31), 2**31 - 1))
        if f.type == FD.TYPE_STRING:
            return strings(self.vocab)
        if f.type in INT_TYPES:
            return _int_field(f.type, self.vocab)
        return SCALARS[f.type]

    def _set(self, draw: st.DrawFn, message: Message, f: FD, depth: int) -> None:
        if f.message_type is not None and f.message_type.GetOptions().map_entry:
            key_f, value_f = (
                f.message_type.fields_by_name["key"],
                f.message_type.fields_by_name["value"],
            )
            # Pairs, not st.dictionaries: keys may come from the vocabulary, and unique keys
            # would make the number of draws depend on it (hypothesis calls that flaky).
            entries = draw(
                st.lists(
                    st.tuples(self._value(key_f, depth), self._value(value_f, depth)),
                    max_size=self.max_repeated,
                )
            )
            target = getattr(message, f.name)
            for k, v in entries:
                if value_f.type == FD.TYPE_MESSAGE:
                    target[k].CopyFrom(v)
                else:
                    target[k] = v
            return
        if f.is_repeated:
            values = draw(st.lists(self._value(f, depth), max_size=self.max_repeated))
            target = getattr(message, f.name)
            if f.type == FD.TYPE_MESSAGE:
                for v in values:
                    target.add().CopyFrom(v)
            else:
                target.extend(values)
            return
        value = draw(self._value(f, depth))
        if f.type == FD.TYPE_MESSAGE:
            getattr(message, f.name).CopyFrom(value)
        else:
            setattr(message, f.name, value)


def mutated(serialized: st.SearchStrategy[bytes]) -> st.SearchStrategy[bytes]:
    """Serialized messages cut, padded or with a byte changed: mostly corrupt wire format."""

    def mutate(data: bytes, how: int, at: int, byte: int) -> bytes:
        at = at % (len(data) + 1)
        if how == 0:
            return data[:at]
        if how == 1:
            return data[:at] + bytes([byte]) + data[at:]
        if how == 2 and data:
            at = min(at, len(data) - 1)
            return data[:at] + bytes([byte]) + data[at + 1 :]
        return data + bytes([byte]) * 3

    return st.tuples(
        serialized, st.integers(0, 3), st.integers(0, 10_000), st.integers(0, 255)
    ).map(lambda a: mutate(*a))
