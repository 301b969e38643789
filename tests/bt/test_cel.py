"""CEL over the blackboard: packed values in, results out as Any (bt.cel, bt.values)."""

from __future__ import annotations

import datetime
import math

import pytest
from executive_pb.intrinsic.executive import any_list_pb2, behavior_call_pb2
from executive_pb.intrinsic.status import extended_status_pb2
from google.protobuf import (
    any_pb2,
    descriptor_pb2,
    descriptor_pool,
    duration_pb2,
    message_factory,
    struct_pb2,
    timestamp_pb2,
    wrappers_pb2,
)
from google.protobuf.message import Message
from hypothesis import given
from hypothesis import strategies as st

from bt import values
from bt.cel import CelCompileError, CelEvaluationError, compile_expression

ExtendedStatus = extended_status_pb2.ExtendedStatus
SKILL_PREFIX = "type.intrinsic.ai/skills/"
UTC = datetime.UTC


def pack(message: Message, prefix: str = "type.googleapis.com/") -> any_pb2.Any:
    packed = any_pb2.Any()
    packed.Pack(message, type_url_prefix=prefix)
    return packed


def evaluate(source: str, **blackboard: any_pb2.Any) -> object:
    return compile_expression(source).evaluate(blackboard)


@pytest.fixture
def status() -> any_pb2.Any:
    """An ExtendedStatus packed the way a skill client packs it (non-Google prefix)."""
    return pack(
        ExtendedStatus(
            title="gripper blocked",
            severity=ExtendedStatus.ERROR,
            status_code=extended_status_pb2.StatusCode(component="ai.gripper", code=5),
            context=[ExtendedStatus(title="cause")],
        ),
        SKILL_PREFIX,
    )


# --- blackboard values as CEL identifiers -------------------------------------------------------


def test_message_fields_are_visible_through_a_packed_any(status: any_pb2.Any) -> None:
    assert status.type_url.startswith("type.intrinsic.ai/")
    assert evaluate("status.title == 'gripper blocked'", status=status) is True
    assert evaluate("status.status_code.component", status=status) == "ai.gripper"
    assert evaluate("status.context[0].title", status=status) == "cause"
    assert evaluate("size(status.context)", status=status) == 1


def test_uint_fields_compare_with_int_literals(status: any_pb2.Any) -> None:
    assert evaluate("status.status_code.code", status=status) == values.Uint(5)
    assert evaluate("status.status_code.code == 5u", status=status) is True
    assert evaluate("status.status_code.code == 5", status=status) is True  # heterogeneous ==


def test_qualified_enum_constants_resolve(status: any_pb2.Any) -> None:
    # Only the type checker resolves enum names: this exercises the checked fallback.
    source = "status.severity == intrinsic_proto.status.ExtendedStatus.Severity.ERROR"
    assert evaluate(source, status=status) is True
    assert evaluate(source.replace("ERROR", "WARNING"), status=status) is False


def test_wrappers_behave_as_plain_values() -> None:
    blackboard = {
        "counter": pack(wrappers_pb2.Int64Value(value=3)),
        "small": pack(wrappers_pb2.Int32Value(value=-2)),
        "ratio": pack(wrappers_pb2.DoubleValue(value=0.25)),
        "name": pack(wrappers_pb2.StringValue(value="box")),
        "flag": pack(wrappers_pb2.BoolValue(value=True)),
        "blob": pack(wrappers_pb2.BytesValue(value=b"\x00\x01")),
        "unsigned": pack(wrappers_pb2.UInt64Value(value=7)),
    }
    cases = {
        "counter + small": 1,
        "counter < 5": True,
        "ratio * 4.0": 1.0,
        "name + '!'": "box!",
        "flag && counter == 3": True,
        "size(blob)": 2,
        "blob": b"\x00\x01",
        "unsigned + 1u": values.Uint(8),
        "type(counter) == int && type(unsigned) == uint": True,
    }
    for source, expected in cases.items():
        result = compile_expression(source).evaluate(blackboard)
        assert result == expected, source
        assert type(result) is type(expected), source


def test_strings_and_bytes_keep_nul_characters() -> None:
    # The binding truncates Python str/bytes at NUL; values hands it wrapper messages instead.
    text = pack(wrappers_pb2.StringValue(value="a\x00b"))
    blob = pack(wrappers_pb2.BytesValue(value=b"\x00\x01"))
    assert evaluate("size(text)", text=text) == 3
    assert evaluate("text", text=text) == "a\x00b"
    assert evaluate("size(blob)", blob=blob) == 2


def test_int_arithmetic_and_overflow() -> None:
    counter = pack(wrappers_pb2.Int64Value(value=2**62))
    assert evaluate("counter / 2 - 1", counter=counter) == 2**61 - 1
    assert evaluate("counter % 7", counter=counter) == 2**62 % 7
    with pytest.raises(CelEvaluationError, match="overflow"):
        evaluate("counter * 2", counter=counter)
    with pytest.raises(CelEvaluationError, match="divide by zero"):
        evaluate("counter / 0", counter=counter)


def test_doubles_compare_with_int_literals() -> None:
    # The type checker would reject `double > int`; unchecked evaluation allows it, as CEL does.
    x = pack(wrappers_pb2.DoubleValue(value=0.2))
    assert evaluate("x > 0", x=x) is True
    assert evaluate("x > 0.1 && x < 1", x=x) is True


def test_duration_functions() -> None:
    timeout = pack(duration_pb2.Duration(seconds=125, nanos=345_000_000))
    assert evaluate("timeout.getSeconds()", timeout=timeout) == 125
    assert evaluate("timeout.getMilliseconds()", timeout=timeout) == 345
    assert evaluate("timeout.getMinutes()", timeout=timeout) == 2
    assert evaluate("timeout > duration('2m')", timeout=timeout) is True
    assert evaluate("timeout", timeout=timeout) == datetime.timedelta(seconds=125.345)


def test_timestamp_functions() -> None:
    # 01:02:05.007 UTC: CEL's timestamp getters return the calendar components.
    start = pack(timestamp_pb2.Timestamp(seconds=3725, nanos=7_000_000))
    assert evaluate("start.getSeconds()", start=start) == 5
    assert evaluate("start.getMinutes()", start=start) == 2
    assert evaluate("start.getMilliseconds()", start=start) == 7
    assert evaluate("start + duration('1s')", start=start) == datetime.datetime(
        1970, 1, 1, 1, 2, 6, 7000, tzinfo=UTC
    )
    assert evaluate("start < timestamp('2000-01-01T00:00:00Z')", start=start) is True


def test_any_list_is_a_cel_list_of_unpacked_items() -> None:
    items = pack(
        any_list_pb2.AnyList(
            items=[
                pack(ExtendedStatus(title="first"), SKILL_PREFIX),
                pack(wrappers_pb2.Int64Value(value=42)),
                pack(any_list_pb2.AnyList(items=[pack(wrappers_pb2.StringValue(value="in"))])),
            ]
        )
    )
    assert evaluate("size(items) == 3", items=items) is True
    assert evaluate("items[0].title", items=items) == "first"
    assert evaluate("items[1] + 1", items=items) == 43
    assert evaluate("items[2][0]", items=items) == "in"
    assert evaluate("items.exists(i, type(i) == int && i > 40)", items=items) is True


def test_struct_is_a_cel_map() -> None:
    config = struct_pb2.Struct()
    config.update({"speed": 0.75, "name": "slow", "limits": [1, 2]})
    assert evaluate("config.speed > 0.5 && config['name'] == 'slow'", config=pack(config)) is True
    assert evaluate("size(config.limits)", config=pack(config)) == 2


def test_any_fields_inside_messages_resolve_despite_foreign_prefixes() -> None:
    call = behavior_call_pb2.BehaviorCall(
        skill_id="ai.intrinsic.move",
        parameters=pack(ExtendedStatus(title="nested"), SKILL_PREFIX),
    )
    assert evaluate("call.parameters.title", call=pack(call, SKILL_PREFIX)) == "nested"


def test_a_nested_any_is_unpacked() -> None:
    inner = pack(wrappers_pb2.Int64Value(value=9), SKILL_PREFIX)
    assert evaluate("x * 2", x=pack(inner)) == 18


def test_values_the_expression_does_not_read_are_not_unpacked() -> None:
    blackboard = {
        "status": pack(ExtendedStatus(title="x")),
        "unrelated": any_pb2.Any(type_url=f"{SKILL_PREFIX}no.such.Type"),
        "title": any_pb2.Any(type_url=f"{SKILL_PREFIX}no.such.Type"),
    }
    # `title` appears only as a field name and in a string: its value is never needed.
    program = compile_expression("status.title == 'x' && 'title' != ''")
    assert program.evaluate_bool(blackboard) is True
    with pytest.raises(CelEvaluationError, match=r"blackboard key 'title'.*no.such.Type"):
        compile_expression("title == 1").evaluate_bool(blackboard)


def test_custom_descriptor_pool() -> None:
    pool = descriptor_pool.DescriptorPool()
    file = descriptor_pb2.FileDescriptorProto(name="demo/grasp.proto", package="demo")
    grasp = file.message_type.add(name="Grasp")
    grasp.field.add(
        name="width",
        number=1,
        type=descriptor_pb2.FieldDescriptorProto.TYPE_DOUBLE,
        label=descriptor_pb2.FieldDescriptorProto.LABEL_OPTIONAL,
    )
    pool.Add(file)
    grasp_class = message_factory.GetMessageClass(pool.FindMessageTypeByName("demo.Grasp"))
    blackboard = {"grasp": pack(grasp_class(width=0.04), SKILL_PREFIX)}

    program = compile_expression("grasp.width < 0.05", pool=pool)
    assert program.evaluate_bool(blackboard) is True
    assert values.unpack(blackboard["grasp"], pool=pool).width == pytest.approx(0.04)
    with pytest.raises(values.UnresolvableTypeError):
        values.unpack(blackboard["grasp"])  # not in the default pool


# --- compile and evaluation errors --------------------------------------------------------------


@pytest.mark.parametrize(
    ("source", "detail"),
    [
        ("counter +", "Syntax error"),
        ("a.b(", "Syntax error"),
        ("'unterminated", "unterminated string"),
        ("(1))", "unexpected token"),
        ("", "Syntax error"),
        ("package == 1", "reserved identifier"),
    ],
)
def test_malformed_syntax_is_a_compile_error(source: str, detail: str) -> None:
    with pytest.raises(CelCompileError, match=detail) as raised:
        compile_expression(source)
    assert repr(source) in str(raised.value)
    assert raised.value.source == source


def test_unknown_identifiers_compile() -> None:
    program = compile_expression("pick_result.pose.position.x > 0.1 && not_yet_written")
    assert program.source == "pick_result.pose.position.x > 0.1 && not_yet_written"
    assert compile_expression(program.source) is program  # cached


def test_undefined_identifier_is_named_at_evaluation() -> None:
    counter = pack(wrappers_pb2.Int64Value(value=1))
    with pytest.raises(CelEvaluationError, match="undefined identifier 'missing_key'") as raised:
        evaluate("counter + missing_key", counter=counter)
    assert "counter + missing_key" in str(raised.value)


def test_type_errors_surface_at_evaluation(status: any_pb2.Any) -> None:
    counter = pack(wrappers_pb2.Int64Value(value=1))
    with pytest.raises(CelEvaluationError, match=r"No matching overloads.*_\+_\(int64, string\)"):
        evaluate("counter + 'a'", counter=counter)
    with pytest.raises(CelEvaluationError, match="no such field 'nope'"):
        evaluate("status.nope", status=status)


def test_unresolvable_blackboard_value() -> None:
    odd = any_pb2.Any(type_url=f"{SKILL_PREFIX}foo.Bar")
    with pytest.raises(values.UnresolvableTypeError) as raised:
        values.to_cel(odd)
    assert raised.value.type_url == odd.type_url
    with pytest.raises(CelEvaluationError, match=r"blackboard key 'odd'.*foo.Bar") as wrapped:
        evaluate("odd == 1", odd=odd)
    assert isinstance(wrapped.value.__cause__, values.UnresolvableTypeError)


@pytest.mark.parametrize(
    ("source", "label"),
    [("1 + 1", "int"), ("'yes'", "string"), ("[true]", "list"), ("status", "ExtendedStatus")],
)
def test_evaluate_bool_rejects_other_results(status: any_pb2.Any, source: str, label: str) -> None:
    with pytest.raises(CelEvaluationError, match=f"returned .*{label}.*, expected bool"):
        compile_expression(source).evaluate_bool({"status": status})


def test_evaluate_bool() -> None:
    program = compile_expression("counter >= 3")
    assert program.evaluate_bool({"counter": pack(wrappers_pb2.Int64Value(value=3))}) is True
    assert program.evaluate_bool({"counter": pack(wrappers_pb2.Int64Value(value=2))}) is False


# --- results into Any ---------------------------------------------------------------------------


def test_evaluate_any_packs_results(status: any_pb2.Any) -> None:
    blackboard = {"counter": pack(wrappers_pb2.Int64Value(value=3)), "status": status}

    def result(source: str) -> Message:
        return values.unpack(compile_expression(source).evaluate_any(blackboard))

    assert result("counter + 1") == wrappers_pb2.Int64Value(value=4)
    assert result("2u") == wrappers_pb2.UInt64Value(value=2)
    assert result("status.title") == wrappers_pb2.StringValue(value="gripper blocked")
    assert result("status.context[0]") == ExtendedStatus(title="cause")
    assert result("duration('1.5s')") == duration_pb2.Duration(seconds=1, nanos=500_000_000)
    assert result("null") == struct_pb2.Value(null_value=struct_pb2.NULL_VALUE)
    assert result("{'a': [1, 'x']}") == struct_pb2.Struct(
        fields={
            "a": struct_pb2.Value(
                list_value=struct_pb2.ListValue(
                    values=[struct_pb2.Value(number_value=1), struct_pb2.Value(string_value="x")]
                )
            )
        }
    )
    packed_list = result("[counter, status.context[0]]")
    assert isinstance(packed_list, any_list_pb2.AnyList)
    assert [values.unpack(item) for item in packed_list.items] == [
        wrappers_pb2.Int64Value(value=3),
        ExtendedStatus(title="cause"),
    ]


def test_evaluate_any_reports_unpackable_results() -> None:
    with pytest.raises(CelEvaluationError, match="string keys"):
        compile_expression("{1: 'one'}").evaluate_any({})


def test_to_any_special_values() -> None:
    original = pack(ExtendedStatus(title="t"), SKILL_PREFIX)
    assert values.to_any(original) == original  # an Any is copied, not wrapped again
    assert values.unpack(values.to_any(values.Uint(3))) == wrappers_pb2.UInt64Value(value=3)
    assert values.to_json_value({"b": b"\x01"}).struct_value.fields["b"].string_value == "AQ=="
    for bad in (2**63, -(2**63) - 1, object(), {1: 2}):
        with pytest.raises(values.ConversionError):
            values.to_any(bad)


SCALARS = (
    st.none()
    | st.booleans()
    | st.integers(min_value=-(2**63), max_value=2**63 - 1)
    | st.floats(allow_nan=False)
    | st.text()
    | st.binary()
)


@given(SCALARS)
def test_scalars_round_trip_through_any_and_cel(value: object) -> None:
    packed = values.to_any(value)
    program = compile_expression("x")
    result = program.evaluate({"x": packed})
    assert result == value
    assert type(result) is type(value)
    assert program.evaluate_any({"x": packed}) == packed


@given(st.lists(SCALARS, max_size=5))
def test_lists_round_trip_as_any_list(items: list[object]) -> None:
    packed = values.to_any(items)
    assert packed.type_url.endswith("/intrinsic_proto.executive.AnyList")
    assert compile_expression("x").evaluate({"x": packed}) == items


@given(
    st.timedeltas(
        min_value=datetime.timedelta(days=-36500), max_value=datetime.timedelta(days=36500)
    )
)
def test_durations_round_trip(value: datetime.timedelta) -> None:
    packed = values.to_any(value)
    assert packed.type_url.endswith("/google.protobuf.Duration")
    assert compile_expression("x").evaluate({"x": packed}) == value


@given(st.datetimes(timezones=st.just(UTC)))
def test_timestamps_round_trip(value: datetime.datetime) -> None:
    packed = values.to_any(value)
    assert packed.type_url.endswith("/google.protobuf.Timestamp")
    assert compile_expression("x").evaluate({"x": packed}) == value


def test_nan_round_trips() -> None:
    result = compile_expression("x").evaluate({"x": values.to_any(math.nan)})
    assert isinstance(result, float) and math.isnan(result)
