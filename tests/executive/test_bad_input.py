"""Malformed trees and requests: a clear code and message, nothing appended but the rejection."""

from __future__ import annotations

import asyncio

import grpc
import pytest
from executive_pb.executive.v1 import audit_pb2, audit_pb2_grpc
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import (
    blackboard_service_pb2,
    blackboard_service_pb2_grpc,
)
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from executive_pb.intrinsic.status import extended_status_pb2
from google.longrunning import operations_pb2
from google.protobuf import any_pb2, wrappers_pb2
from grpc_health.v1 import health_pb2, health_pb2_grpc
from grpc_status import rpc_status

from executive import codec
from executive.application import EXECUTIVE_STREAM
from migrations import open_sqlite
from tests.conftest import NOOP, Cell, task, tree

BAD_TREES = {
    "missing root": ('tree_id: "t"', "no root"),
    "duplicate node ids": (
        'tree_id: "t" root { sequence { children { id: 4 task { call_behavior { skill_id: '
        '"executive.noop" } } } children { id: 4 task { call_behavior { skill_id: '
        '"executive.noop" } } } } }',
        "node 4: duplicate node id",
    ),
    "unknown skill": (
        'tree_id: "t" root { id: 1 task { call_behavior { skill_id: "no.such" } } }',
        "node 1: unknown skill 'no.such'",
    ),
    "invalid CEL": (
        'tree_id: "t" root { id: 7 branch { if { blackboard { cel_expression: "a +* b" } } '
        "then " + NOOP + " } }",
        "node 7",
    ),
    "wrong Any type": (
        'tree_id: "t" root { id: 2 '
        + task(
            "executive.wait",
            params=('[type.googleapis.com/google.protobuf.StringValue] { value: "x" }'),
        )[1:],
        "takes google.protobuf.Duration",
    ),
    "node without type": ('tree_id: "t" root { id: 3 name: "empty" }', "node 3: the node has no"),
    "bad tree id": ('tree_id: "-bad" root ' + NOOP, "tree_id must match"),
    "duplicate tree ids": (
        'tree_id: "t" root { sub_tree { tree { tree_id: "t" root ' + NOOP + " } } }",
        "used by more than one tree",
    ),
    "loop without do": ('tree_id: "t" root { id: 5 loop { max_times: 2 } }', "needs a `do`"),
    "expression unset": (
        'tree_id: "t" root { id: 6 branch { if { blackboard { } } then ' + NOOP + " } }",
        "neither cel_expression nor cel_expression_proto",
    ),
    "selector with both forms": (
        'tree_id: "t" root { id: 8 selector { children '
        + NOOP
        + " branches { node "
        + NOOP
        + " } } }",
        "both children and branches",
    ),
    "parameters that do not parse": (
        'tree_id: "t" root { id: 2 task { call_behavior { skill_id: "executive.wait" '
        'parameters { type_url: "type.googleapis.com/google.protobuf.Duration" '
        'value: "\\377\\377\\377" } } } }',
        "node 2: parameters: do not parse as google.protobuf.Duration",
    ),
    "execute_timeout out of range": (
        'tree_id: "t" root { id: 3 task { call_behavior { skill_id: "executive.noop" '
        "skill_execution_options { execute_timeout { seconds: 9223372036854775807 } } } } }",
        "node 3: skill_execution_options.execute_timeout: not a valid Duration: seconds",
    ),
    "uploaded called_tree_state": (
        'tree_id: "t" root { id: 9 task { call_behavior { skill_id: "executive.noop" } '
        "called_tree_state { } } }",
        "called_tree_state is output only",
    ),
}


def rejections(cell: Cell) -> list[ev.CommandRecorded]:
    async def read() -> list[ev.CommandRecorded]:
        async with await open_sqlite(cell.db) as store:
            return [codec.decode(r) for r in await store.read_stream(EXECUTIVE_STREAM)]

    return asyncio.run(read())


async def _stream(cell: Cell, stream: str) -> list:  # type: ignore[type-arg]
    async with await open_sqlite(cell.db) as store:
        return await store.read_stream(stream)


async def _streams(cell: Cell) -> list[str]:
    async with await open_sqlite(cell.db) as store:
        return [s for s, _ in await store.list_streams()]


@pytest.mark.parametrize("case", sorted(BAD_TREES))
def test_malformed_tree_is_invalid_argument_naming_tree_and_node(cell: Cell, case: str) -> None:
    text, expected = BAD_TREES[case]
    with pytest.raises(grpc.RpcError) as err:
        cell.client.create(tree(text))
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert expected in err.value.details(), err.value.details()
    assert "tree 't'" in err.value.details() or "tree '-bad'" in err.value.details()
    status = extended_status_pb2.ExtendedStatus()
    details = rpc_status.from_call(err.value)  # type: ignore[arg-type]
    assert details is not None and details.details[0].Unpack(status)
    assert status.related_to.behavior_tree_node.tree_id in ("t", "-bad")
    # Nothing was created; only the rejected command is in the log.
    assert cell.client.list() == []
    assert asyncio.run(_streams(cell)) == [EXECUTIVE_STREAM]
    (record,) = rejections(cell)
    assert record.command == "CreateOperation" and not record.accepted
    assert record.code == grpc.StatusCode.INVALID_ARGUMENT.value[0]
    assert expected in record.reason


def test_oversized_tree_is_refused(cell: Cell) -> None:
    children = " ".join(f"children {NOOP}" for _ in range(10_001))
    with pytest.raises(grpc.RpcError) as err:
        cell.client.create(tree(f'tree_id: "big" root {{ sequence {{ {children} }} }}'))
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "more than 10000 nodes" in err.value.details()
    assert cell.client.list() == []


@pytest.mark.parametrize("rpc", ["StartOperation", "SuspendOperation", "ResetOperation"])
def test_empty_operation_name_is_not_found_and_recorded(cell: Cell, rpc: str) -> None:
    request = getattr(pb, f"{rpc}Request")(name="")
    with pytest.raises(grpc.RpcError) as err:
        getattr(cell.client.stub, rpc)(request)
    assert err.value.code() == grpc.StatusCode.NOT_FOUND
    assert "operation name is empty" in err.value.details()
    (record,) = rejections(cell)
    assert record.command == rpc and not record.accepted


def test_parameters_on_start_are_refused(cell: Cell) -> None:
    op = cell.client.create(tree(f'tree_id: "t" root {NOOP}'))
    params = any_pb2.Any()
    params.Pack(wrappers_pb2.StringValue(value="x"))
    with pytest.raises(grpc.RpcError) as err:
        cell.client.start(op.name, parameters=params)
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "parameters" in err.value.details()


# -- found by tests/fuzz ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("path", "streaming"),
    [
        ("/intrinsic_proto.executive.ExecutiveService/CreateOperation", False),
        ("/intrinsic_proto.executive.ExecutiveBlackboard/GetBlackboardValue", False),
        ("/executive.v1.Audit/StreamEvents", True),
        ("/grpc.health.v1.Health/Check", False),
    ],
)
def test_a_request_that_does_not_parse_is_invalid_argument(
    cell: Cell, path: str, streaming: bool
) -> None:
    """Was UNKNOWN ("Unexpected DecodeError"), from gRPC's own deserializer."""
    for garbage in (b"\xff\xff\xff", b"\x0a\x05ab"):  # a corrupt tag; a field cut short
        call = (cell.client.channel.unary_stream if streaming else cell.client.channel.unary_unary)(
            path
        )
        with pytest.raises(grpc.RpcError) as err:
            answer = call(garbage, timeout=10)
            if streaming:
                list(answer)
        assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT, err.value.details()
        assert path in err.value.details() and "does not parse" in err.value.details()


def test_health_lists_the_services_and_names_an_unknown_one(cell: Cell) -> None:
    """List was UNIMPLEMENTED (logging an error); Check of an unknown name said nothing."""
    stub = health_pb2_grpc.HealthStub(cell.client.channel)
    listed = stub.List(health_pb2.HealthListRequest(), timeout=10).statuses
    assert listed[""].status == health_pb2.HealthCheckResponse.SERVING
    assert listed[pb.DESCRIPTOR.services_by_name["ExecutiveService"].full_name].status == (
        health_pb2.HealthCheckResponse.SERVING
    )
    with pytest.raises(grpc.RpcError) as err:
        stub.Check(health_pb2.HealthCheckRequest(service="no.such.Service"), timeout=10)
    assert err.value.code() == grpc.StatusCode.NOT_FOUND
    assert "no.such.Service" in err.value.details()


def test_wait_operation_with_a_timeout_out_of_range_is_invalid_argument(cell: Cell) -> None:
    """Was INTERNAL (OverflowError converting the Duration)."""
    op = cell.client.create(tree(f'tree_id: "t" root {NOOP}'))
    request = operations_pb2.WaitOperationRequest(name=op.name)
    request.timeout.seconds = 2**63 - 1
    with pytest.raises(grpc.RpcError) as err:
        cell.client.stub.WaitOperation(request, timeout=10)
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "timeout: not a valid Duration" in err.value.details()


def test_list_runs_with_a_timestamp_out_of_range_is_invalid_argument(cell: Cell) -> None:
    """Was INTERNAL (ValueError converting the Timestamp)."""
    stub = audit_pb2_grpc.AuditStub(cell.client.channel)
    request = audit_pb2.ListRunsRequest()
    request.since.seconds = -(2**63)
    with pytest.raises(grpc.RpcError) as err:
        stub.ListRuns(request, timeout=10)
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "since: not a valid Timestamp" in err.value.details()


def test_a_wait_for_a_duration_out_of_range_fails_its_node(cell: Cell) -> None:
    """Was a skill raising OverflowError (logged as a bug); now the skill fails, saying why."""
    op = cell.client.create(
        tree(
            'tree_id: "t" root { task { call_behavior { skill_id: "executive.wait" parameters { '
            "[type.googleapis.com/google.protobuf.Duration] { seconds: 9223372036854775807 } "
            "} } } }"
        )
    )
    cell.client.start(op.name)
    done = cell.client.wait_stopped(op.name)
    assert done.error.code != 0
    assert "not a valid Duration: seconds 9223372036854775807" in done.error.message


def test_an_error_quoting_a_huge_name_is_shortened_not_resource_exhausted(cell: Cell) -> None:
    """Was RESOURCE_EXHAUSTED at the client: the echoed name made the trailers exceed 8 KiB."""
    with pytest.raises(grpc.RpcError) as err:
        cell.client.stub.GetOperation(operations_pb2.GetOperationRequest(name="a" * 20_000))
    assert err.value.code() == grpc.StatusCode.NOT_FOUND
    assert err.value.details().endswith("... (20022 characters)"), err.value.details()[-80:]


def test_a_blackboard_value_that_does_not_parse_is_refused_and_recorded(cell: Cell) -> None:
    """Was INTERNAL (DecodeError) for a loop counter's key; for any other key it was stored,
    and a condition reading it then failed inside the engine."""
    loop = (
        'tree_id: "t" root { loop { do '
        + NOOP
        + ' max_times: 2 loop_counter_blackboard_key: "i" } }'
    )
    op = cell.client.create(tree(loop))
    stub = blackboard_service_pb2_grpc.ExecutiveBlackboardStub(cell.client.channel)
    for key, type_name in (("i", "Int64Value"), ("other", "Duration")):
        request = blackboard_service_pb2.UpdateBlackboardValueRequest()
        request.value.operation_name, request.value.key = op.name, key
        request.value.value.type_url = f"type.googleapis.com/google.protobuf.{type_name}"
        request.value.value.value = b"\xff\xff\xff"
        with pytest.raises(grpc.RpcError) as err:
            stub.UpdateBlackboardValue(request, timeout=10)
        assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
        assert f"value.value: does not parse as google.protobuf.{type_name}" in (
            err.value.details()
        )
    records = [codec.decode(r) for r in asyncio.run(_stream(cell, f"operation-{op.name}"))]
    refused = [r for r in records if isinstance(r, ev.CommandRecorded) and not r.accepted]
    assert [r.command for r in refused] == ["UpdateBlackboardValue"] * 2


@pytest.mark.parametrize(
    ("option", "enum"),
    [
        ("simulation_mode", "intrinsic_proto.executive.SimulationMode"),
        ("execution_mode", "intrinsic_proto.executive.ExecutionMode"),
        ("skill_trace_handling", "SkillTraceHandling"),
    ],
)
def test_start_with_an_unknown_enum_number_is_invalid_argument(
    cell: Cell, option: str, enum: str
) -> None:
    """An unknown simulation_mode was accepted, and the run then FAILED building the world
    (an error with a traceback in the server's log); unknown modes are refused up front."""
    op = cell.client.create(tree(f'tree_id: "t" root {NOOP}'))
    with pytest.raises(grpc.RpcError) as err:
        cell.client.stub.StartOperation(pb.StartOperationRequest(name=op.name, **{option: 99}))
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert f"{option}: 99 is not a " in err.value.details() and enum in err.value.details()
    assert cell.client.list()[0].metadata == op.metadata  # still ACCEPTED, untouched
