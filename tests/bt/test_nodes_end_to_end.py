"""Node semantics through the real server: what only a running executive shows.

Each test uploads a tree in text format, starts it, polls GetOperation until the operation has
stopped and checks the operation (its error code, a suspension resumed over gRPC, the blackboard
service, real skill timeouts). Two plain runs (a sequence, a failing parallel) are kept here as
well, end to end; everything else is engine-level, in test_nodes.py.
"""

from __future__ import annotations

import grpc
import pytest
from google.rpc import code_pb2

from tests.conftest import Cell, fail, log, task, wait
from tests.trees import (
    blackboard,
    blackboard_value,
    data,
    error_status,
    node,
    noop,
    op_state,
    par,
    reason,
    resume_until_done,
    root,
    run,
    seq,
    states,
    task_state,
)


def test_sequence_runs_all_children_in_order(cell: Cell) -> None:
    op, md = run(
        cell,
        root(
            seq(
                log("first", name="a", into="a"),
                data("b", "a + ' then second'", name="b"),
                noop("c"),
                name="main",
            )
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {"main": "SUCCEEDED", "a": "SUCCEEDED", "b": "SUCCEEDED", "c": "SUCCEEDED"}
    assert blackboard(cell, op) == {"a": "first", "b": "first then second"}


def test_parallel_failure_cancels_running_siblings_then_fails(cell: Cell) -> None:
    # `long` would succeed after 1 s if it were not canceled; `boom` fails at once.
    op, md = run(cell, root(par(wait(1.0, name="long"), fail("boom", name="boom"), name="both")))
    assert op_state(op) == "FAILED"
    assert states(md) == {"both": "FAILED", "long": "CANCELED", "boom": "FAILED"}
    assert task_state(md, "long") == "CANCELED"
    assert reason(md, "both") == "FAILED_EXECUTION"
    assert op.error.message == "boom"
    assert error_status(op).title == "boom"


def test_data_remove_deletes_the_key(cell: Cell) -> None:
    op, md = run(
        cell,
        root(
            seq(
                data("x", "1", name="set_x"),
                data("y", "2", name="set_y"),
                '{ name: "rm" data { remove { blackboard_key: "x" } } }',
                name="main",
            )
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {
        "main": "SUCCEEDED",
        "set_x": "SUCCEEDED",
        "set_y": "SUCCEEDED",
        "rm": "SUCCEEDED",
    }
    assert blackboard(cell, op) == {"y": 2}
    with pytest.raises(grpc.RpcError) as caught:
        blackboard_value(cell, op, "x")
    assert caught.value.code() == grpc.StatusCode.NOT_FOUND


@pytest.mark.parametrize("fail_on_resume", [False, True])
def test_debug_suspend_suspends_until_resumed(cell: Cell, fail_on_resume: bool) -> None:
    suspend = "suspend { fail_on_resume: true }" if fail_on_resume else "suspend {}"
    op, md = run(
        cell,
        root(
            seq(
                noop("before"),
                f'{{ name: "dbg" debug {{ {suspend} }} }}',
                log("after", name="after", into="after"),
                name="main",
            )
        ),
    )
    assert op_state(op) == "SUSPENDED"
    assert not op.done
    assert states(md) == {
        "main": "SUSPENDED",
        "before": "SUCCEEDED",
        "dbg": "SUSPENDED",
        "after": "ACCEPTED",
    }

    op, md = resume_until_done(cell.client, op.name)
    if fail_on_resume:
        assert op_state(op) == "FAILED"
        assert states(md) == {
            "main": "FAILED",
            "before": "SUCCEEDED",
            "dbg": "FAILED",
            "after": "ACCEPTED",
        }
        assert "resume" in error_status(op).title
        assert error_status(op).related_to.behavior_tree_node.node_id == node(md, "dbg").id
    else:
        assert op_state(op) == "SUCCEEDED"
        assert states(md) == {
            "main": "SUCCEEDED",
            "before": "SUCCEEDED",
            "dbg": "SUCCEEDED",
            "after": "SUCCEEDED",
        }
        assert blackboard(cell, op) == {"after": "after"}


def test_task_failure_reports_the_skill_status(cell: Cell) -> None:
    op, md = run(
        cell,
        root(seq(noop("before"), fail("gripper jammed", name="pick"), noop("after"), name="main")),
    )
    assert op_state(op) == "FAILED"
    assert states(md) == {
        "main": "FAILED",
        "before": "SUCCEEDED",
        "pick": "FAILED",
        "after": "ACCEPTED",
    }
    assert reason(md, "pick") == "FAILED_EXECUTION"
    assert task_state(md, "pick") == "FAILED"
    assert op.error.code == code_pb2.UNKNOWN
    assert op.error.message == "gripper jammed"
    status = error_status(op)
    assert status.title == "gripper jammed"
    assert (status.status_code.component, status.status_code.code) == ("executive.skills", 1)
    ref = status.related_to.behavior_tree_node
    assert (ref.tree_id, ref.node_id) == (md.behavior_tree.tree_id, node(md, "pick").id)


def test_task_execute_timeout_fails_a_long_skill(cell: Cell) -> None:
    slow = task(
        "executive.wait",
        name="slow",
        params="[type.googleapis.com/google.protobuf.Duration] { seconds: 1 }",
        extra="skill_execution_options { execute_timeout { nanos: 50000000 } }",
    )
    op, md = run(cell, root(seq(slow, noop("after"), name="main")))
    assert op_state(op) == "FAILED"
    assert states(md) == {"main": "FAILED", "slow": "FAILED", "after": "ACCEPTED"}
    assert reason(md, "slow") == "FAILED_EXECUTION"
    assert op.error.code == code_pb2.DEADLINE_EXCEEDED
    assert "timed out" in error_status(op).title
