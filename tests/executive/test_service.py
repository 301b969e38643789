"""The ExecutiveService over a real server: lifecycle, errors, views, waiting, the audit trail."""

from __future__ import annotations

import asyncio
import time

import grpc
import pytest
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from executive_pb.intrinsic.executive import run_metadata_pb2, run_response_pb2
from executive_pb.intrinsic.status import extended_status_pb2
from google.longrunning import operations_pb2
from google.protobuf import duration_pb2, field_mask_pb2
from grpc_status import rpc_status

from executive import codec
from executive.aggregate import fold
from executive.client import metadata_of, state_of
from executive.streams import stream_name
from executive.views import run_metadata, served_metadata
from migrations import open_store
from tests.conftest import NOOP, Cell, fail, tree, wait
from tests.trees import sessionless

pytestmark = pytest.mark.both_backends

S = run_metadata_pb2.RunMetadata.State
ExtendedStatus = extended_status_pb2.ExtendedStatus


def seq(*children: str) -> str:
    return "root { sequence { " + " ".join(f"children {c}" for c in children) + " } }"


def records(cell: Cell, stream: str) -> list[object]:
    async def read() -> list[object]:
        async with await open_store(cell.db) as store:
            return [codec.decode(r) for r in await store.read_stream(stream)]

    return asyncio.run(read())


def extended_status_of(exc: grpc.RpcError) -> ExtendedStatus:
    status = rpc_status.from_call(exc)  # type: ignore[arg-type]
    assert status is not None, "no grpc-status-details-bin trailer"
    found = ExtendedStatus()
    assert status.details and status.details[0].Unpack(found)
    return found


def test_a_tree_runs_to_success_and_every_transition_is_in_the_log(cell: Cell) -> None:
    # Create: the operation is ACCEPTED, not done, with full metadata and ids assigned.
    op = cell.client.create(tree(seq(NOOP, wait(0.05), NOOP)))
    md = metadata_of(op)
    assert md.operation_state == S.ACCEPTED and not op.done
    assert md.behavior_tree_state == md.behavior_tree.ACCEPTED
    assert [c.id for c in md.behavior_tree.root.sequence.children] == [2, 3, 4]
    assert md.behavior_tree.tree_id  # generated

    # Start and wait: SUCCEEDED, done, response holds an (empty) RunResponse.
    cell.client.start(op.name)
    op = cell.client.wait_stopped(op.name)
    md = metadata_of(op)
    assert md.operation_state == S.SUCCEEDED and op.done
    assert op.response.Is(run_response_pb2.RunResponse.DESCRIPTOR)
    assert not op.HasField("error")
    assert md.execution_mode == 1 and md.simulation_mode == 1  # NORMAL, REALITY
    assert md.execution_time.ToNanoseconds() > 50_000_000
    assert all(c.state == c.SUCCEEDED for c in md.behavior_tree.root.sequence.children)

    # The log: the lifecycle walk, and the fold equals what the service shows.
    events = records(cell, stream_name(op.name))
    states = [e.to_state for e in events if isinstance(e, ev.OperationStateChanged)]
    assert states == [S.ACCEPTED, S.PREPARING, S.RUNNING, S.SUCCEEDED]
    nodes = [e for e in events if isinstance(e, ev.NodeStateChanged)]
    assert len(nodes) >= 12  # select, run, finish for each of 4 nodes
    folded = fold(events)
    # What the service returns is the fold's view plus the log context (§5.24).
    rebuilt = served_metadata(folded, run_metadata(folded), md.log_context.executive_session_id)
    assert rebuilt.SerializeToString(deterministic=True) == md.SerializeToString(deterministic=True)


def test_failure_carries_an_extended_status_naming_the_node(cell: Cell) -> None:
    op = cell.client.create(tree(seq(NOOP, fail("gripper jammed"))))
    cell.client.start(op.name)
    op = cell.client.wait_stopped(op.name)
    assert state_of(op) == S.FAILED and op.done
    assert op.error.code == 2 and op.error.message == "gripper jammed"
    status = ExtendedStatus()
    assert op.error.details[0].Unpack(status)
    assert status.title == "gripper jammed"
    assert status.related_to.behavior_tree_node.node_id == 3


def test_suspend_lets_the_running_skill_finish_then_resume_continues(cell: Cell) -> None:
    op = cell.client.create(tree(seq(wait(0.3, "first"), wait(0.01, "second"))))
    cell.client.start(op.name)
    cell.client.wait_for(op.name, lambda o: _node(o, "first").state == 5)  # RUNNING
    cell.client.suspend(op.name)
    assert state_of(cell.client.get(op.name)) in (S.SUSPENDING, S.SUSPENDED)
    op = cell.client.wait_stopped(op.name)
    assert state_of(op) == S.SUSPENDED and not op.done
    # The running skill finished; nothing new started.
    assert _node(op, "first").state == 6  # SUCCEEDED
    assert _node(op, "second").state == 1  # ACCEPTED
    assert metadata_of(op).behavior_tree.root.state == 8  # the sequence shows SUSPENDED
    cell.client.resume(op.name)
    op = cell.client.wait_stopped(op.name)
    assert state_of(op) == S.SUCCEEDED
    assert _node(op, "second").state == 6


def test_cancel_stops_a_running_skill_and_the_operation_ends_canceled(cell: Cell) -> None:
    op = cell.client.create(tree(seq(wait(30, "long"), NOOP)))
    cell.client.start(op.name)
    cell.client.wait_for(op.name, lambda o: _node(o, "long").state == 5)
    started = time.monotonic()
    cell.client.cancel(op.name)
    op = cell.client.wait_stopped(op.name)
    assert time.monotonic() - started < 5
    assert state_of(op) == S.CANCELED and op.done and op.error.code == 1
    assert _node(op, "long").state == 10  # CANCELED
    long_task = _node(op, "long").task
    assert long_task.state == long_task.CANCELED


def test_reset_returns_to_accepted_and_the_tree_runs_again(cell: Cell) -> None:
    op = cell.client.create(tree(seq(NOOP)))
    cell.client.start(op.name)
    cell.client.wait_stopped(op.name)
    cell.client.reset(op.name)
    op = cell.client.get(op.name)
    md = metadata_of(op)
    assert md.operation_state == S.ACCEPTED and not op.done
    assert not md.HasField("start_time") and not md.HasField("execution_time")
    assert md.behavior_tree.root.state == md.behavior_tree.root.ACCEPTED
    cell.client.start(op.name)
    assert state_of(cell.client.wait_stopped(op.name)) == S.SUCCEEDED


def test_delete_forgets_the_operation_but_keeps_its_history(cell: Cell) -> None:
    op = cell.client.create(tree(seq(NOOP)))
    cell.client.delete(op.name)
    with pytest.raises(grpc.RpcError) as err:
        cell.client.get(op.name)
    assert err.value.code() == grpc.StatusCode.NOT_FOUND
    assert cell.client.list() == []
    events = records(cell, stream_name(op.name))
    assert isinstance(events[-1], ev.OperationDeleted)
    # A new operation can be created, and never gets the old name.
    assert cell.client.create(tree(seq(NOOP))).name != op.name


def test_wrong_state_is_failed_precondition_naming_the_state_and_is_recorded(cell: Cell) -> None:
    op = cell.client.create(tree(seq(NOOP)))
    with pytest.raises(grpc.RpcError) as err:
        cell.client.resume(op.name)
    assert err.value.code() == grpc.StatusCode.FAILED_PRECONDITION
    assert "is ACCEPTED" in err.value.details() and "requires SUSPENDED" in err.value.details()
    assert extended_status_of(err.value).status_code.component == "executive"
    rejected = [
        e
        for e in records(cell, stream_name(op.name))
        if isinstance(e, ev.CommandRecorded) and not e.accepted
    ]
    assert [r.command for r in rejected] == ["ResumeOperation"]
    assert rejected[0].code == grpc.StatusCode.FAILED_PRECONDITION.value[0]
    assert rejected[0].actor.peer.startswith("ipv4:127.0.0.1")
    assert "is ACCEPTED" in rejected[0].reason


def test_commands_record_who_asked(cell: Cell) -> None:
    metadata = (("x-operator", "alice"), ("authorization", "secret"))
    op = cell.client.stub.CreateOperation(
        pb.CreateOperationRequest(behavior_tree=tree(seq(NOOP))), metadata=metadata
    )
    created = records(cell, stream_name(op.name))[0]
    assert isinstance(created, ev.CommandRecorded) and created.accepted
    assert created.command == "CreateOperation"
    assert created.actor.metadata["x-operator"] == "alice"
    assert "authorization" not in created.actor.metadata  # secrets are not logged


def test_unknown_names_are_not_found(cell: Cell) -> None:
    calls = [
        lambda: cell.client.get("nope"),
        lambda: cell.client.start("nope"),
        lambda: cell.client.cancel("nope"),
        lambda: cell.client.delete("nope"),
        lambda: cell.client.stub.GetOperationMetadata(pb.GetOperationMetadataRequest(name="")),
        lambda: cell.client.stub.ListBreakpoints(pb.ListBreakpointsRequest(name="nope")),
    ]
    for call in calls:
        with pytest.raises(grpc.RpcError) as err:
            call()
        assert err.value.code() == grpc.StatusCode.NOT_FOUND


def test_only_one_operation_by_default(cell: Cell) -> None:
    first = cell.client.create(tree(seq(NOOP)))
    with pytest.raises(grpc.RpcError) as err:
        cell.client.create(tree(seq(NOOP)))
    assert err.value.code() == grpc.StatusCode.FAILED_PRECONDITION
    assert first.name in err.value.details() and "ACCEPTED" in err.value.details()


def test_max_operations_allows_several(log_db) -> None:
    cell = Cell(log_db, max_operations=3)
    try:
        names = {cell.client.create(tree(seq(NOOP))).name for _ in range(3)}
        assert len(names) == 3
        with pytest.raises(grpc.RpcError):
            cell.client.create(tree(seq(NOOP)))
        for name in names:
            cell.client.start(name)
        for name in names:
            assert state_of(cell.client.wait_stopped(name)) == S.SUCCEEDED
    finally:
        cell.close()


def test_process_id_and_missing_runnable_are_refused_clearly(cell: Cell) -> None:
    request = pb.CreateOperationRequest()
    request.process_id.package = "ai.intrinsic"
    request.process_id.name = "pick"
    with pytest.raises(grpc.RpcError) as err:
        cell.client.stub.CreateOperation(request)
    assert err.value.code() == grpc.StatusCode.FAILED_PRECONDITION
    assert "process assets are not supported" in err.value.details()
    with pytest.raises(grpc.RpcError) as err:
        cell.client.stub.CreateOperation(pb.CreateOperationRequest())
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT


@pytest.mark.parametrize(
    "options, message",
    [
        ({"start_tree_id": "t"}, "must be given together"),
        ({"start_tree_id": "nope", "start_node_id": 1}, "is not a tree of operation"),
        ({"resources": {"arm": "robot_1"}}, "resources"),
    ],
)
def test_invalid_start_options_are_invalid_argument(cell: Cell, options, message) -> None:
    op = cell.client.create(tree(seq(NOOP)))
    with pytest.raises(grpc.RpcError) as err:
        cell.client.start(op.name, **options)
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert message in err.value.details()
    assert state_of(cell.client.get(op.name)) == S.ACCEPTED  # nothing changed


def test_wait_operation_returns_when_done_and_honours_its_timeout(cell: Cell) -> None:
    op = cell.client.create(tree(seq(wait(0.2))))
    # Not started: the wait times out and returns the operation, not done.
    started = time.monotonic()
    request = operations_pb2.WaitOperationRequest(
        name=op.name, timeout=duration_pb2.Duration(nanos=300_000_000)
    )
    waited = cell.client.stub.WaitOperation(request)
    assert 0.25 < time.monotonic() - started < 3 and not waited.done
    # Started: it returns as soon as the operation is done.
    cell.client.start(op.name)
    started = time.monotonic()
    request.timeout.seconds = 30
    waited = cell.client.stub.WaitOperation(request)
    assert waited.done and time.monotonic() - started < 5
    # Done already: at once. And a short caller deadline wins over the timeout.
    started = time.monotonic()
    assert cell.client.stub.WaitOperation(request, timeout=5).done
    assert time.monotonic() - started < 1


def test_wait_operation_answers_before_the_callers_deadline(cell: Cell) -> None:
    op = cell.client.create(tree(seq(NOOP)))
    started = time.monotonic()
    waited = cell.client.stub.WaitOperation(
        operations_pb2.WaitOperationRequest(name=op.name), timeout=1.0
    )
    assert not waited.done and time.monotonic() - started < 1.0


def test_operation_view_honours_masks_and_state_only(cell: Cell) -> None:
    op = cell.client.create(tree(seq(NOOP)))
    view = pb.GetOperationViewRequest(name=op.name, view=pb.GetOperationViewRequest.VIEW_STATE_ONLY)
    md = metadata_of(cell.client.stub.GetOperationView(view))
    assert md.operation_state == S.ACCEPTED and not md.HasField("behavior_tree")
    masked = pb.GetOperationViewRequest(
        name=op.name,
        metadata_fieldmask=field_mask_pb2.FieldMask(
            paths=["operation_state", "behavior_tree.state"]
        ),
    )
    md = metadata_of(cell.client.stub.GetOperationView(masked))
    assert md.operation_state == S.ACCEPTED
    assert (
        md.behavior_tree.state == md.behavior_tree.ACCEPTED and not md.behavior_tree.root.ByteSize()
    )
    empty = pb.GetOperationViewRequest(name=op.name, metadata_fieldmask=field_mask_pb2.FieldMask())
    assert not cell.client.stub.GetOperationView(empty).HasField("metadata")
    bad = pb.GetOperationViewRequest(
        name=op.name, metadata_fieldmask=field_mask_pb2.FieldMask(paths=["nope"])
    )
    with pytest.raises(grpc.RpcError) as err:
        cell.client.stub.GetOperationView(bad)
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT and "nope" in err.value.details()


def test_operations_are_rebuilt_from_the_log_on_restart(cell: Cell) -> None:
    op = cell.client.create(tree(seq(NOOP, fail("stop here"))))
    cell.client.start(op.name)
    before = metadata_of(sessionless(cell.client.wait_stopped(op.name)))
    cell.restart()
    after = cell.client.get(op.name)
    assert metadata_of(sessionless(after)).SerializeToString(
        deterministic=True
    ) == before.SerializeToString(deterministic=True)
    assert after.error.message == "stop here"
    # It stays usable: reset and run again on the rebuilt state.
    cell.client.reset(op.name)
    cell.client.start(op.name)
    assert state_of(cell.client.wait_stopped(op.name)) == S.FAILED


def _node(op: operations_pb2.Operation, name: str):
    from bt.model import TreeIndex

    for info in TreeIndex(metadata_of(op).behavior_tree).nodes.values():
        if info.node.name == name:
            return info.node
    raise KeyError(name)
