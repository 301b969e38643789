"""ExecutiveBlackboard over a real server: values, counters, snapshots across operations."""

from __future__ import annotations

import grpc
import pytest
from executive_pb.intrinsic.executive import blackboard_service_pb2 as bb
from executive_pb.intrinsic.executive import blackboard_service_pb2_grpc as bb_grpc
from executive_pb.intrinsic.executive import run_metadata_pb2
from google.protobuf import any_pb2, wrappers_pb2

from executive.client import state_of
from tests.conftest import Cell, log, tree

S = run_metadata_pb2.RunMetadata.State
View = bb.ListBlackboardValuesRequest.View


def packed(message) -> any_pb2.Any:
    out = any_pb2.Any()
    out.Pack(message)
    return out


@pytest.fixture
def board(cell: Cell) -> bb_grpc.ExecutiveBlackboardStub:
    return bb_grpc.ExecutiveBlackboardStub(cell.client.channel)


def run(cell: Cell, text: str) -> str:
    op = cell.client.create(tree(text))
    cell.client.start(op.name)
    assert state_of(cell.client.wait_stopped(op.name)) == S.SUCCEEDED
    return op.name


def test_skill_results_are_readable_and_listable(cell: Cell, board) -> None:
    name = run(cell, f"root {log('picked', into='result')}")
    value = board.GetBlackboardValue(
        bb.GetBlackboardValueRequest(key="result", operation_name=name)
    )
    assert value.scope == "PROCESS_TREE" and value.operation_name == name
    text = wrappers_pb2.StringValue()
    assert value.value.Unpack(text) and text.value == "picked"
    # DEFAULT lists type URLs only; FULL the values.
    listed = board.ListBlackboardValues(bb.ListBlackboardValuesRequest(operation_name=name))
    assert [(v.key, v.value.type_url, v.value.value) for v in listed.values] == [
        ("result", "type.googleapis.com/google.protobuf.StringValue", b"")
    ]
    full = board.ListBlackboardValues(
        bb.ListBlackboardValuesRequest(operation_name=name, view=View.FULL, scope="PROCESS_TREE")
    )
    assert full.values[0].value == value.value
    other = board.ListBlackboardValues(
        bb.ListBlackboardValuesRequest(operation_name=name, scope="elsewhere")
    )
    assert list(other.values) == []


def test_update_and_delete_values(cell: Cell, board) -> None:
    op = cell.client.create(tree(f"root {log('x')}"))
    written = board.UpdateBlackboardValue(
        bb.UpdateBlackboardValueRequest(
            value=bb.BlackboardValue(
                key="speed",
                value=packed(wrappers_pb2.DoubleValue(value=0.5)),
                operation_name=op.name,
            )
        )
    )
    assert written.key == "speed" and written.scope == "PROCESS_TREE"
    got = board.GetBlackboardValue(
        bb.GetBlackboardValueRequest(key="speed", operation_name=op.name)
    )
    assert got.value == written.value
    board.DeleteBlackboardValue(
        bb.DeleteBlackboardValueRequest(key="speed", operation_name=op.name)
    )
    for call in (
        lambda: board.GetBlackboardValue(
            bb.GetBlackboardValueRequest(key="speed", operation_name=op.name)
        ),
        lambda: board.DeleteBlackboardValue(
            bb.DeleteBlackboardValueRequest(key="speed", operation_name=op.name)
        ),
        lambda: board.GetBlackboardValue(
            bb.GetBlackboardValueRequest(key="speed", operation_name="nope")
        ),
    ):
        with pytest.raises(grpc.RpcError) as err:
            call()
        assert err.value.code() == grpc.StatusCode.NOT_FOUND
    with pytest.raises(grpc.RpcError) as err:
        board.UpdateBlackboardValue(
            bb.UpdateBlackboardValueRequest(
                value=bb.BlackboardValue(key="", operation_name=op.name)
            )
        )
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT


def test_values_survive_a_restart(cell: Cell, board) -> None:
    name = run(cell, f"root {log('kept', into='note')}")
    cell.restart()
    board = bb_grpc.ExecutiveBlackboardStub(cell.client.channel)
    value = board.GetBlackboardValue(bb.GetBlackboardValueRequest(key="note", operation_name=name))
    text = wrappers_pb2.StringValue()
    assert value.value.Unpack(text) and text.value == "kept"


def test_reset_clears_the_blackboard_unless_asked_to_keep_it(cell: Cell, board) -> None:
    name = run(cell, f"root {log('v', into='k')}")
    cell.client.reset(name, keep_blackboard=True)
    assert board.GetBlackboardValue(bb.GetBlackboardValueRequest(key="k", operation_name=name))
    cell.client.reset(name)
    with pytest.raises(grpc.RpcError) as err:
        board.GetBlackboardValue(bb.GetBlackboardValueRequest(key="k", operation_name=name))
    assert err.value.code() == grpc.StatusCode.NOT_FOUND


def test_snapshot_carries_a_blackboard_to_the_next_operation(cell: Cell, board) -> None:
    # The typical client: snapshot, delete, create a new operation, load, delete the snapshot.
    name = run(cell, f"root {log('calibrated', into='offset')}")
    snap = board.CreateBlackboardSnapshot(
        bb.CreateBlackboardSnapshotRequest(operation_name=name, display_name="before rerun")
    ).snapshot
    assert snap.handle and snap.display_name == "before rerun" and snap.estimated_size_bytes > 0
    cell.client.delete(name)
    listed = board.ListBlackboardSnapshots(bb.ListBlackboardSnapshotsRequest())
    assert [s.handle for s in listed.snapshots] == [snap.handle]

    second = cell.client.create(tree(f"root {log('x')}"))
    loaded = board.LoadBlackboardSnapshot(
        bb.LoadBlackboardSnapshotRequest(operation_name=second.name, handle=snap.handle)
    )
    assert loaded.diagnostics.title
    value = board.GetBlackboardValue(
        bb.GetBlackboardValueRequest(key="offset", operation_name=second.name)
    )
    text = wrappers_pb2.StringValue()
    assert value.value.Unpack(text) and text.value == "calibrated"

    board.DeleteBlackboardSnapshot(bb.DeleteBlackboardSnapshotRequest(handle=snap.handle))
    assert not board.ListBlackboardSnapshots(bb.ListBlackboardSnapshotsRequest()).snapshots
    with pytest.raises(grpc.RpcError) as err:
        board.DeleteBlackboardSnapshot(bb.DeleteBlackboardSnapshotRequest(handle=snap.handle))
    assert err.value.code() == grpc.StatusCode.NOT_FOUND


def test_snapshot_pages_are_capped_at_200(cell: Cell, board) -> None:
    op = cell.client.create(tree(f"root {log('x')}"))
    for i in range(205):
        board.CreateBlackboardSnapshot(
            bb.CreateBlackboardSnapshotRequest(operation_name=op.name, display_name=f"s{i}")
        )
    first = board.ListBlackboardSnapshots(bb.ListBlackboardSnapshotsRequest(page_size=1000))
    assert len(first.snapshots) == 200 and first.next_page_token
    rest = board.ListBlackboardSnapshots(
        bb.ListBlackboardSnapshotsRequest(page_token=first.next_page_token)
    )
    assert len(rest.snapshots) == 5 and not rest.next_page_token
    # Snapshots outlive the process.
    cell.restart()
    board = bb_grpc.ExecutiveBlackboardStub(cell.client.channel)
    again = board.ListBlackboardSnapshots(bb.ListBlackboardSnapshotsRequest(page_size=10))
    assert [s.display_name for s in again.snapshots] == [f"s{i}" for i in range(10)]
