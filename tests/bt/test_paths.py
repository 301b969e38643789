"""Parameter assignment paths: parsing, writing CEL results into messages (bt.paths)."""

from __future__ import annotations

import datetime

import pytest
from executive_pb.intrinsic.executive import any_list_pb2, behavior_call_pb2
from executive_pb.intrinsic.status import extended_status_pb2
from google.protobuf import (
    any_pb2,
    descriptor_pb2,
    duration_pb2,
    field_mask_pb2,
    struct_pb2,
    timestamp_pb2,
    wrappers_pb2,
)
from google.protobuf.message import Message

from bt import values
from bt.cel import compile_expression
from bt.paths import PathElement, PathError, apply_assignments, assign, parse_path

ExtendedStatus = extended_status_pb2.ExtendedStatus
BehaviorCall = behavior_call_pb2.BehaviorCall
FieldDescriptorProto = descriptor_pb2.FieldDescriptorProto
SKILL_URL = "type.intrinsic.ai/skills/intrinsic_proto.status.ExtendedStatus"


def pack(message: Message, prefix: str = "type.googleapis.com/") -> any_pb2.Any:
    packed = any_pb2.Any()
    packed.Pack(message, type_url_prefix=prefix)
    return packed


# --- parsing ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("path", "expected"),
    [
        ("a", (PathElement("a"),)),
        ("a.b.c", (PathElement("a"), PathElement("b"), PathElement("c"))),
        ("a[3]", (PathElement("a", 3),)),
        ("a[3].b", (PathElement("a", 3), PathElement("b"))),
        ("a.b[*]", (PathElement("a"), PathElement("b", append=True))),
        ("_x1[10]", (PathElement("_x1", 10),)),
    ],
)
def test_valid_paths_parse(path: str, expected: tuple[PathElement, ...]) -> None:
    assert parse_path(path) == expected
    assert ".".join(str(element) for element in expected) == path


@pytest.mark.parametrize(
    ("path", "problem"),
    [
        ("", "empty parameter path"),
        ("a..b", "empty element"),
        ("a.", "empty element"),
        (".a", "empty element"),
        ("a[*].b", "only allowed at the end"),
        ("a[-1]", "malformed element 'a\\[-1\\]'"),
        ("a[x]", "malformed element"),
        ("a[]", "malformed element"),
        ("a[1][2]", "malformed element"),
        ("1a", "malformed element"),
        ("a b", "malformed element"),
        ("a['k']", "malformed element"),
    ],
)
def test_invalid_paths_are_rejected(path: str, problem: str) -> None:
    with pytest.raises(PathError, match=problem) as raised:
        parse_path(path)
    assert path == "" or repr(path) in str(raised.value)


# --- assigning ----------------------------------------------------------------------------------


def test_assign_into_nested_fields() -> None:
    status = ExtendedStatus()
    assign(status, "title", "blocked")
    assign(status, "status_code.code", 7)
    assign(status, "related_to.behavior_tree_node.node_id", 12)
    assert status == ExtendedStatus(
        title="blocked",
        status_code=extended_status_pb2.StatusCode(code=7),
        related_to=ExtendedStatus.Relations(
            behavior_tree_node=ExtendedStatus.Relations.BehaviorTreeNodeReference(node_id=12)
        ),
    )


def test_assign_at_a_repeated_index() -> None:
    status = ExtendedStatus(context=[ExtendedStatus(title="a"), ExtendedStatus(title="b")])
    assign(status, "context[1].title", "B")
    assign(status, "context[0]", ExtendedStatus(title="A", severity=ExtendedStatus.FATAL))
    assert [(c.title, c.severity) for c in status.context] == [("A", 3), ("B", 0)]
    with pytest.raises(PathError, match=r"index 2 is out of range .* has 2 element"):
        assign(status, "context[2].title", "c")


def test_append_to_repeated_fields() -> None:
    mask = field_mask_pb2.FieldMask(paths=["a"])
    assign(mask, "paths[*]", "b")
    assert list(mask.paths) == ["a", "b"]

    call = BehaviorCall()
    assign(call, "assignments[*]", BehaviorCall.ParameterAssignment(parameter_path="x"))
    assign(call, "assignments[*]", BehaviorCall.ParameterAssignment(parameter_path="y"))
    assign(call, "assignments[1].cel_expression", "1 + 1")
    assert [(a.parameter_path, a.cel_expression) for a in call.assignments] == [
        ("x", ""),
        ("y", "1 + 1"),
    ]


def test_a_list_replaces_a_repeated_field() -> None:
    mask = field_mask_pb2.FieldMask(paths=["old"])
    assign(mask, "paths", ["a", "b"])
    assert list(mask.paths) == ["a", "b"]
    status = ExtendedStatus(context=[ExtendedStatus(title="old")])
    assign(status, "context", values.to_message([ExtendedStatus(title="x")]))  # an AnyList
    assert [c.title for c in status.context] == ["x"]
    with pytest.raises(PathError, match=r"cannot assign str 'ab' .*expects a list"):
        assign(mask, "paths", "ab")


@pytest.mark.parametrize("path", ["resources", "resources_current", "resources.gripper"])
def test_map_fields_cannot_be_addressed(path: str) -> None:
    with pytest.raises(
        PathError, match=r"map field .*BehaviorCall.resources.* cannot be addressed"
    ):
        assign(BehaviorCall(), path, {"gripper": "g1"})


@pytest.mark.parametrize(
    ("path", "value", "problem"),
    [
        ("status_code.code", "five", "cannot assign str 'five' to field .*StatusCode.code"),
        ("status_code.code", 1.5, r"cannot assign float 1.5 .*\(expects uint32\)"),
        ("status_code.code", True, "cannot assign bool True"),
        ("status_code.code", -1, "-1 is out of range .*uint32"),
        ("status_code.code", 2**32, "out of range"),
        ("title", 3, r"cannot assign int 3 to field .*ExtendedStatus.title \(expects string\)"),
        ("title", b"x", "cannot assign bytes"),
        ("severity", "SEVERE", "'SEVERE' is not a value of .*Severity .*WARNING"),
        ("severity", 1.0, "cannot assign float"),
        ("user_report", ExtendedStatus(), "cannot assign intrinsic_proto.status.ExtendedStatus"),
        ("timestamp", 5, "expects google.protobuf.Timestamp"),
        ("context[*]", "x", "expects intrinsic_proto.status.ExtendedStatus"),
        ("nope", 1, "ExtendedStatus has no field 'nope'"),
        ("title[0]", "x", "is not repeated"),
        ("title.length", 1, "is a string, not a message"),
        ("context.title", "x", "repeated field .*context needs an index"),
    ],
)
def test_mismatches_name_the_path_field_and_types(path: str, value: object, problem: str) -> None:
    status = ExtendedStatus(title="unchanged")
    with pytest.raises(PathError, match=problem) as raised:
        assign(status, path, value)
    assert repr(path) in str(raised.value)
    assert status.title == "unchanged"


def test_numbers_are_coerced_into_numeric_fields() -> None:
    double = wrappers_pb2.DoubleValue()
    assign(double, "value", 3)
    assert double.value == 3.0 and isinstance(double.value, float)
    single = wrappers_pb2.FloatValue()
    assign(single, "value", 0.5)
    assert single.value == 0.5
    signed = wrappers_pb2.Int32Value()
    assign(signed, "value", -(2**31))
    assert signed.value == -(2**31)
    with pytest.raises(PathError, match=r"out of range .*int32"):
        assign(signed, "value", 2**31)
    unsigned = wrappers_pb2.UInt64Value()
    assign(unsigned, "value", values.Uint(2**64 - 1))
    assert unsigned.value == 2**64 - 1


def test_enums_take_names_or_numbers() -> None:
    status = ExtendedStatus()
    assign(status, "severity", "WARNING")
    assert status.severity == ExtendedStatus.WARNING
    assign(status, "severity", 3)
    assert status.severity == ExtendedStatus.FATAL
    # proto2 enums are closed: unknown numbers are rejected; proto3 enums accept any int32.
    field = FieldDescriptorProto()
    assign(field, "type", "TYPE_STRING")
    assert field.type == FieldDescriptorProto.TYPE_STRING
    with pytest.raises(PathError, match=r"99 is not a value of google.protobuf"):
        assign(field, "type", 99)
    assign(status, "severity", 99)
    assert status.severity == 99


def test_wrapper_messages_count_as_their_value() -> None:
    status = ExtendedStatus()
    assign(status, "status_code.code", wrappers_pb2.UInt32Value(value=4))
    assert status.status_code.code == 4
    assign(status, "title", pack(wrappers_pb2.StringValue(value="packed"), "x.y/"))
    assert status.title == "packed"
    assign(status, "status_code.code", wrappers_pb2.Int64Value(value=9))
    assert status.status_code.code == 9
    with pytest.raises(PathError, match="cannot assign str"):
        assign(status, "status_code.code", wrappers_pb2.StringValue(value="9"))


def test_message_fields_take_messages_or_anys_of_their_type() -> None:
    status = ExtendedStatus(user_report=ExtendedStatus.UserReport(instructions="old"))
    assign(status, "user_report", ExtendedStatus.UserReport(message="direct"))
    assert status.user_report == ExtendedStatus.UserReport(message="direct")  # replaced, not merged
    report = pack(ExtendedStatus.UserReport(message="via any"), "type.intrinsic.ai/skills/")
    assign(status, "user_report", report)
    assert status.user_report.message == "via any"


def test_well_known_message_fields() -> None:
    call = BehaviorCall()
    assign(call, "skill_execution_options.execute_timeout", datetime.timedelta(seconds=2.5))
    assert call.skill_execution_options.execute_timeout == duration_pb2.Duration(
        seconds=2, nanos=500_000_000
    )
    assign(call, "skill_execution_options.conflict_handling_mode", "WAIT")
    assert call.skill_execution_options.conflict_handling_mode == 2

    status = ExtendedStatus()
    when = datetime.datetime(2024, 5, 1, 12, 0, tzinfo=datetime.UTC)
    assign(status, "timestamp", when)
    assert status.timestamp == timestamp_pb2.Timestamp(seconds=int(when.timestamp()))

    json = struct_pb2.Value()
    assign(json, "struct_value", {"speed": 1, "tags": ["a"]})
    assert json.struct_value["speed"] == 1 and list(json.struct_value["tags"]) == ["a"]
    assign(json, "list_value", [1, "b", None])
    assert list(json.list_value) == [1.0, "b", None]


def test_any_fields_take_anything_packable() -> None:
    call = BehaviorCall()
    assign(call, "parameters", 5)
    assert values.unpack(call.parameters) == wrappers_pb2.Int64Value(value=5)
    assign(call, "parameters", ExtendedStatus(title="p"))
    assert values.unpack(call.parameters) == ExtendedStatus(title="p")
    with pytest.raises(PathError, match="string keys"):
        assign(call, "parameters", {1: "x"})


def test_none_clears_a_field() -> None:
    status = ExtendedStatus(title="t", user_report=ExtendedStatus.UserReport(message="m"))
    status.context.add(title="c")
    for path in ("title", "user_report", "context"):
        assign(status, path, None)
    assert status == ExtendedStatus()
    with pytest.raises(PathError, match="cannot assign NoneType"):
        assign(status, "context[*]", None)


# --- apply_assignments --------------------------------------------------------------------------


def test_apply_assignments_copies_and_keeps_the_type_url() -> None:
    parameters = any_pb2.Any(
        type_url=SKILL_URL, value=ExtendedStatus(title="original").SerializeToString()
    )
    original = any_pb2.Any()
    original.CopyFrom(parameters)

    result = apply_assignments(
        parameters, [("title", "first"), ("status_code.code", 3), ("title", "second")]
    )

    assert result.type_url == SKILL_URL
    assert values.unpack(result) == ExtendedStatus(
        title="second", status_code=extended_status_pb2.StatusCode(code=3)
    )
    assert parameters == original


def test_apply_assignments_with_cel_results() -> None:
    blackboard = {
        "counter": pack(wrappers_pb2.Int64Value(value=2)),
        "found": pack(
            any_list_pb2.AnyList(items=[pack(ExtendedStatus(title="x"), "type.intrinsic.ai/")])
        ),
    }
    assignments = [
        (path, compile_expression(source).evaluate(blackboard))
        for path, source in [
            ("status_code.code", "counter + 1"),
            ("severity", "'WARNING'"),
            ("context", "found"),
            ("context[*]", "found[0]"),
            ("title", "'try ' + string(counter)"),
        ]
    ]
    result = apply_assignments(pack(ExtendedStatus()), assignments)
    status = values.unpack(result)
    assert (status.status_code.code, status.severity, status.title) == (3, 1, "try 2")
    assert [c.title for c in status.context] == ["x", "x"]


def test_apply_no_assignments_returns_an_identical_copy() -> None:
    parameters = any_pb2.Any(type_url="type.intrinsic.ai/skills/unknown.Type", value=b"\x08\x01")
    result = apply_assignments(parameters, [])
    assert result == parameters and result is not parameters


def test_apply_assignments_errors() -> None:
    with pytest.raises(values.UnresolvableTypeError) as raised:
        apply_assignments(any_pb2.Any(type_url="type.intrinsic.ai/skills/foo.Bar"), [("a", 1)])
    assert raised.value.type_url == "type.intrinsic.ai/skills/foo.Bar"
    with pytest.raises(PathError, match="'title'"):
        apply_assignments(pack(ExtendedStatus()), [("title", 1)])
