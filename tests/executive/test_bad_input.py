"""Malformed trees and requests: a clear code and message, nothing appended but the rejection."""

from __future__ import annotations

import asyncio

import grpc
import pytest
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from executive_pb.intrinsic.status import extended_status_pb2
from google.protobuf import any_pb2, wrappers_pb2
from grpc_status import rpc_status

from eventstore import open_sqlite
from executive import codec
from executive.application import EXECUTIVE_STREAM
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
