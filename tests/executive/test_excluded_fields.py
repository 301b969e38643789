"""Upstream fields left out of the contract (§2.3), sent by a client as unknown fields."""

from __future__ import annotations

import grpc
import pytest
from google.protobuf.unknown_fields import UnknownFieldSet

from executive.client import metadata_of
from tests.conftest import NOOP, Cell, tree


def length_delimited(field_number: int, body: bytes) -> bytes:
    """One length-delimited field in wire format (tag, length, body); bodies here are short."""
    assert len(body) < 128
    return bytes([field_number << 3 | 2, len(body)]) + body


# An upstream CodeExecution: `code` (field 1) holding Python source.
CODE_EXECUTION = length_delimited(1, b"import os; os.system('rm -rf /')")


def test_task_with_execute_code_is_refused_by_name(cell: Cell) -> None:
    sent = tree('tree_id: "main" root { id: 7 task { } }')
    sent.root.task.MergeFromString(length_delimited(5, CODE_EXECUTION))
    assert [f.field_number for f in UnknownFieldSet(sent.root.task)] == [5]
    with pytest.raises(grpc.RpcError) as err:
        cell.client.create(sent)
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert err.value.details() == (
        "tree 'main', node 7: code execution (TaskNode.execute_code) is not supported by this "
        "executive; call a skill instead"
    )
    assert cell.client.list() == []


def test_execute_code_next_to_a_skill_call_is_refused_too(cell: Cell) -> None:
    # Upstream's oneof would keep only one of them; we never guess which one the client meant.
    sent = tree(
        f'tree_id: "main" root {{ sequence {{ children {NOOP} children {{ id: 4 {NOOP[1:]} }} }}'
    )
    sent.root.sequence.children[1].task.MergeFromString(length_delimited(5, CODE_EXECUTION))
    with pytest.raises(grpc.RpcError) as err:
        cell.client.create(sent)
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "node 4: code execution (TaskNode.execute_code) is not supported" in err.value.details()


def test_task_without_a_task_says_so(cell: Cell) -> None:
    with pytest.raises(grpc.RpcError) as err:
        cell.client.create(tree('tree_id: "main" root { id: 3 task { } }'))
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "node 3: the task node has no task (call_behavior)" in err.value.details()


def test_skill_execution_data_is_kept_and_returned_unchanged(cell: Cell) -> None:
    sent = tree(f'tree_id: "main" root {NOOP}')
    extra = length_delimited(8, length_delimited(1, b"prediction"))
    sent.root.task.call_behavior.MergeFromString(extra)
    op = cell.client.create(sent)
    cell.client.start(op.name)
    done = cell.client.wait_stopped(op.name, timeout=10)
    returned = metadata_of(done).behavior_tree.root.task.call_behavior
    (field,) = UnknownFieldSet(returned)
    assert (field.field_number, field.data) == (8, length_delimited(1, b"prediction"))
