"""Conditions as parsed CEL (`cel_expression_proto`, a `cel.expr.Expr`) over the wire (§5.18).

Each expression is sent twice in one tree, once as text and once as the syntax tree CEL's parser
makes of that text (as a client holding a parsed expression sends it), and both must decide
the same way, and as expected. Hand-built trees (every id 0) and malformed ones are sent too.
"""

from __future__ import annotations

import grpc
import pytest
from cel_expr_python import cel as cel_binding
from cel_expr_python.ext import ext_bindings
from executive_pb.cel.expr import syntax_pb2
from executive_pb.intrinsic.executive import blackboard_service_pb2, blackboard_service_pb2_grpc
from google.protobuf import any_pb2, descriptor_pool, empty_pb2, text_format, unknown_fields

from executive.client import metadata_of
from tests.conftest import NOOP, Cell, log, tree
from tests.trees import (
    Operation,
    blackboard_value,
    cel,
    condition,
    data,
    error_status,
    node,
    op_state,
    py,
    root,
    run,
    seq,
    store,
)

Expr = syntax_pb2.Expr
STATUS = (
    "proto { [type.googleapis.com/intrinsic_proto.status.ExtendedStatus] "
    '{ title: "t" status_code { component: "app" code: 5 } } }'
)
DURATION = "proto { [type.googleapis.com/google.protobuf.Duration] { seconds: 3 } }"
SETUP = (
    data("x", "5"),
    data("name", "'five'"),
    data("m", "{'a': {'b': 3}}"),
    store("st", STATUS),
    store("d", DURATION),
)

EXPRESSIONS = [
    # literals
    ("true", True),
    ("false", False),
    ("1 == 1u && 2.5 > 3.0", False),
    ("1 == 1u && 1.0 == 1", True),  # CEL's heterogeneous numeric equality
    ("b'ab' == bytes('ab') && null == null", True),
    # comparisons and logic
    ("x > 3", True),
    ("x < 3", False),
    ("x + 1 == 6 && name == 'five'", True),
    ("!(x >= 5) || name != 'five'", False),
    ("x > 3 ? name == 'five' : false", True),
    # field selection (messages and maps) and presence
    ("st.status_code.code == 5 && st.title == 't'", True),
    ("st.status_code.component == 'other'", False),
    ("has(st.title) && !has(st.user_report)", True),
    ("m.a.b == 3 && has(m.a)", True),
    # calls: global, receiver-style, conversions, time values, extensions
    ("size(name) == 4 && name.startsWith('fi')", True),
    ("int('7') + x == 12 && string(x) == '5'", True),
    ("d.getSeconds() == 3 && d.getMilliseconds() == 0", True),
    ("name.upperAscii() == 'FIVE'", True),
    # lists and maps
    ("[1, 2, x][2] == 5 && x in [1, 5]", True),
    ("size([1, 2] + [3]) == 4", False),
    ("{'a': x, 'b': 2}['a'] == 5 && 'b' in {'b': 1}", True),
    # comprehensions (macros arrive expanded)
    ("[1, 2, 3].exists(i, i > 2)", True),
    ("[1, 2, 3].all(i, i < x)", True),
    ("[1, 2, 3].all(i, i > 1)", False),
    ("[1, 2, 3].map(i, i * x)[2] == 15", True),
    ("[1, 2, 3].filter(i, i > 1).size() == 2", True),
    ("[1, 2, 1].exists_one(i, i == 1)", False),
    ("{'k': 1}.exists(k, k == 'k')", True),
    ("cel.bind(y, x * 2, y == 10)", True),
]


def went(cell: Cell, op: Operation, key: str) -> object:
    """Which way a branch went: the text its `log` child wrote to `key`."""
    return py(blackboard_value(cell, op, key))


def listed(cell: Cell, op: Operation) -> set[str]:
    request = blackboard_service_pb2.ListBlackboardValuesRequest(operation_name=op.name)
    stub = blackboard_service_pb2_grpc.ExecutiveBlackboardStub(cell.client.channel)
    return {v.key for v in stub.ListBlackboardValues(request).values}


def parse(source: str) -> Expr:
    """`source` as CEL's parser makes it (the binding's own parser, not ours)."""
    env = cel_binding.NewEnv(descriptor_pool.Default(), extensions=[ext_bindings.ExtBindings()])
    packed = any_pb2.Any.FromString(env.compile(source, disable_check=True).serialize())
    parsed = empty_pb2.Empty.FromString(packed.value)  # cel.expr.ParsedExpr: expr is field 2
    (field,) = [f for f in unknown_fields.UnknownFieldSet(parsed) if f.field_number == 2]
    return Expr.FromString(field.data)


def parsed_condition(expr: Expr) -> str:
    body = text_format.MessageToString(expr, as_one_line=True)
    return f"blackboard {{ cel_expression_proto {{ {body} }} }}"


def both_ways(text_condition: str, proto_condition: str) -> str:
    """Setup, then one branch on each condition; each writes where it went."""

    def judged(cond: str, key: str, name: str) -> str:
        then, otherwise = log("then", into=key), log("else", into=key)
        return f'{{ name: "{name}" branch {{ if {{ {cond} }} then {then} else {otherwise} }} }}'

    return root(
        seq(
            *SETUP,
            judged(text_condition, "by_text", "text"),
            judged(proto_condition, "by_proto", "proto"),
            name="main",
        )
    )


@pytest.mark.parametrize(("source", "expected"), EXPRESSIONS)
def test_parsed_condition_decides_like_its_text(cell: Cell, source: str, expected: bool) -> None:
    expr = parse(source)
    op, md = run(cell, both_ways(cel(source), parsed_condition(expr)))
    assert op_state(op) == "SUCCEEDED", op.error
    by_text = getattr(node(md, "text").branch, "if")
    by_proto = getattr(node(md, "proto").branch, "if")
    assert condition(by_text) == condition(by_proto) == ("FINISHED", expected)
    way = "then" if expected else "else"
    assert went(cell, op, "by_text") == went(cell, op, "by_proto") == way
    # The parsed tree comes back exactly as sent, never as text.
    assert by_proto.blackboard.cel_expression_proto == expr
    assert by_proto.blackboard.WhichOneof("expression_type") == "cel_expression_proto"


def judge_alone(cell: Cell, cond: str):  # type: ignore[no-untyped-def]
    """Setup, then a branch on `cond` alone: (operation, the branch's `if`)."""
    then, otherwise = log("then", into="took"), log("else", into="took")
    judged = f'{{ name: "br" branch {{ if {{ {cond} }} then {then} else {otherwise} }} }}'
    op, md = run(cell, root(seq(*SETUP, judged, name="main")))
    return op, getattr(node(md, "br").branch, "if")


@pytest.mark.parametrize(
    ("source", "mentions"),
    [
        ("nope > 0", "undefined identifier 'nope'"),
        ("x + 1", "expected bool"),
        ("name.noSuchFunction()", "noSuchFunction"),
    ],
)
def test_parsed_condition_fails_like_its_text(cell: Cell, source: str, mentions: str) -> None:
    outcomes = []
    for cond in (cel(source), parsed_condition(parse(source))):
        op, if_cond = judge_alone(cell, cond)
        assert op_state(op) == "FAILED"
        assert condition(if_cond) == ("ERROR", None)
        assert "took" not in listed(cell, op)
        outcomes.append(error_status(op).title)
        cell.client.delete(op.name)
    by_text, by_proto = outcomes
    assert mentions in by_text and mentions in by_proto, outcomes
    assert "cel_expression_proto" in by_proto


def hand_built() -> Expr:
    """`x > 3 && [1, 2].exists(i, i == x - 3)` built by hand: every id 0, no source info."""

    def ident(name: str) -> Expr:
        return Expr(ident_expr=Expr.Ident(name=name))

    def const(number: int) -> Expr:
        return Expr(const_expr=syntax_pb2.Constant(int64_value=number))

    def call(function: str, *args: Expr) -> Expr:
        return Expr(call_expr=Expr.Call(function=function, args=list(args)))

    exists = Expr(
        comprehension_expr=Expr.Comprehension(
            iter_var="i",
            iter_range=Expr(list_expr=Expr.CreateList(elements=[const(1), const(2)])),
            accu_var="@result",
            accu_init=Expr(const_expr=syntax_pb2.Constant(bool_value=False)),
            loop_condition=call("@not_strictly_false", call("!_", ident("@result"))),
            loop_step=call(
                "_||_",
                ident("@result"),
                call("_==_", ident("i"), call("_-_", ident("x"), const(3))),
            ),
            result=ident("@result"),
        )
    )
    return call("_&&_", call("_>_", ident("x"), const(3)), exists)


def test_hand_built_parsed_condition_with_zero_ids(cell: Cell) -> None:
    op, md = run(
        cell,
        both_ways(cel("x > 3 && [1, 2].exists(i, i == x - 3)"), parsed_condition(hand_built())),
    )
    assert op_state(op) == "SUCCEEDED", op.error
    assert condition(getattr(node(md, "proto").branch, "if")) == ("FINISHED", True)
    assert went(cell, op, "by_proto") == went(cell, op, "by_text") == "then"


MALFORMED = {
    "no kind": (Expr(), "expr has no expression kind"),
    "no constant": (Expr(const_expr=syntax_pb2.Constant()), "expr.const_expr has no constant kind"),
    "select without operand": (
        Expr(select_expr=Expr.Select(field="a")),
        "expr.select_expr has no operand",
    ),
    "call without function": (
        Expr(call_expr=Expr.Call(args=[Expr(ident_expr=Expr.Ident(name="x"))])),
        "expr.call_expr has no function",
    ),
    "empty argument": (
        Expr(
            call_expr=Expr.Call(
                function="_>_", args=[Expr(ident_expr=Expr.Ident(name="x")), Expr()]
            )
        ),
        "expr.call_expr.args[1] has no expression kind",
    ),
    "comprehension without accumulator": (
        Expr(comprehension_expr=Expr.Comprehension(iter_var="i")),
        "expr.comprehension_expr has no iter_range",
    ),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_parsed_condition_is_invalid_argument_naming_the_node(
    cell: Cell, case: str
) -> None:
    expr, expected = MALFORMED[case]
    text = (
        f'tree_id: "t" root {{ id: 7 branch {{ if {{ {parsed_condition(expr)} }} then {NOOP} }} }}'
    )
    with pytest.raises(grpc.RpcError) as err:
        cell.client.create(tree(text))
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "tree 't', node 7" in err.value.details()
    assert expected in err.value.details(), err.value.details()
    assert cell.client.list() == []


def test_condition_without_expression_is_invalid_argument(cell: Cell) -> None:
    text = f'tree_id: "t" root {{ id: 3 branch {{ if {{ blackboard {{ }} }} then {NOOP} }} }}'
    with pytest.raises(grpc.RpcError) as err:
        cell.client.create(tree(text))
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "node 3" in err.value.details()
    assert "neither cel_expression nor cel_expression_proto" in err.value.details()


def test_parsed_condition_survives_a_restart(cell: Cell) -> None:
    op = cell.client.create(tree(both_ways(cel("x > 3"), parsed_condition(parse("x > 3")))))
    cell.restart()
    cell.client.start(op.name)
    done = cell.client.wait_stopped(op.name, timeout=10)
    assert op_state(done) == "SUCCEEDED"
    md = metadata_of(done)
    assert getattr(node(md, "proto").branch, "if").blackboard.cel_expression_proto == parse("x > 3")
