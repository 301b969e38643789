"""Recovery after a restart mid-run: the recovery event, the policies, finished nodes kept and
marked recovered, counters and blackboard restored, non-repeatable skills never run twice."""

from __future__ import annotations

from pathlib import Path

import grpc
import pytest
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import behavior_tree_pb2
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from executive_pb.intrinsic.executive.executive_execution_mode_pb2 import ExecutionMode

from bt import status as st
from executive.client import metadata_of, state_of
from tests.conftest import Cell, log, task, tree, wait
from tests.executive.test_operator_controls import assert_legal_walk, stream_events
from tests.trees import (
    TIMEOUT,
    S,
    blackboard,
    branch,
    cel,
    data,
    error_status,
    fallback,
    loop,
    node,
    par,
    root,
    seq,
    state,
)

BehaviorTree = behavior_tree_pb2.BehaviorTree
NOOP_A = '{ name: "a" task { call_behavior { skill_id: "executive.noop" } } }'
NOOP_B = '{ name: "b" task { call_behavior { skill_id: "executive.noop" } } }'


def _started_nodes(cell: Cell, name: str) -> list[int]:
    return [e.node_id for e in stream_events(cell, name) if isinstance(e, ev.SkillCallStarted)]


def _until_running(cell: Cell, name: str, node_name: str) -> None:
    cell.client.wait_for(name, lambda o: state(metadata_of(o), node_name) == "RUNNING")


def test_interrupted_run_is_suspended_naming_the_nodes_and_resumes_without_rerunning(
    cell: Cell,
) -> None:
    text = root(seq(log("one", name="first", into="a"), wait(30, name="slow"), name="s"))
    op = cell.client.create(tree(text))
    cell.client.start(op.name)
    _until_running(cell, op.name, "slow")
    cell.restart()
    md = metadata_of(cell.client.get(op.name))
    assert md.operation_state == S.SUSPENDED
    assert "restarted while RUNNING" in md.diagnostics.title
    [item] = md.diagnostics.context
    assert item.related_to.behavior_tree_node.node_id == node(md, "slow").id
    assert "runs again on resume" in item.title
    assert node(md, "first").recovered and not node(md, "slow").recovered
    assert state(md, "slow") == "SUSPENDED"
    [recovered] = [e for e in stream_events(cell, op.name) if isinstance(e, ev.OperationRecovered)]
    assert recovered.from_state == S.RUNNING and recovered.policy == "suspend"
    # Shorten nothing: the interrupted wait runs again from the start, the finished log does not.
    cell.client.cancel(op.name)
    cell.client.wait_for(op.name, lambda o: o.done, timeout=TIMEOUT)
    assert _started_nodes(cell, op.name).count(node(md, "first").id) == 1
    assert_legal_walk(cell, op.name)


def test_loop_counter_and_blackboard_are_restored(cell: Cell) -> None:
    body = seq(data("seen", "seen + [i]", name="record"), wait(0.15, name="pause"), name="body")
    text = root(seq(data("seen", "[]", name="init"), loop(body, max_times=4), name="s"))
    op = cell.client.create(tree(text))
    cell.client.start(op.name)
    # Interrupt in the third iteration.
    cell.client.wait_for(
        op.name, lambda o: node(metadata_of(o), "loop").loop.num_times >= 2, timeout=TIMEOUT
    )
    cell.restart()
    md = metadata_of(cell.client.get(op.name))
    assert md.operation_state == S.SUSPENDED
    assert node(md, "loop").loop.num_times >= 2
    cell.client.resume(op.name)
    done = cell.client.wait_for(op.name, lambda o: o.done, timeout=TIMEOUT)
    assert state_of(done) == S.SUCCEEDED
    assert blackboard(cell, done)["seen"] == [0, 1, 2, 3]  # same as an uninterrupted run


def test_resume_policy_resumes_by_itself_and_records_it(tmp_path: Path) -> None:
    cell = Cell(tmp_path / "x.db", on_recovery="resume")
    try:
        op = cell.client.create(tree(root(seq(wait(0.3, name="slow"), log("x", name="after")))))
        cell.client.start(op.name)
        _until_running(cell, op.name, "slow")
        cell.restart()
        done = cell.client.wait_for(op.name, lambda o: o.done, timeout=TIMEOUT)
        assert state_of(done) == S.SUCCEEDED
        resumes = [
            e
            for e in stream_events(cell, op.name)
            if isinstance(e, ev.CommandRecorded) and e.command == "ResumeOperation"
        ]
        assert [(r.actor.peer, r.accepted) for r in resumes] == [("executive", True)]
        # The slow call ran again as the resume decided, recorded before it ran.
        events = stream_events(cell, op.name)
        (retried,) = [e for e in events if isinstance(e, ev.SkillCallRetried)]
        started = [e for e in events if isinstance(e, ev.SkillCallStarted)]
        assert retried.call_id == started[0].call_id and retried.attempt == 2
        walk = assert_legal_walk(cell, op.name)
        assert S.SUSPENDED in walk
    finally:
        cell.close()


def test_fail_policy_fails_the_interrupted_run(tmp_path: Path) -> None:
    cell = Cell(tmp_path / "x.db", on_recovery="fail")
    try:
        op = cell.client.create(tree(root(seq(wait(30, name="slow"), name="s"))))
        cell.client.start(op.name)
        _until_running(cell, op.name, "slow")
        cell.restart()
        done = cell.client.get(op.name)
        assert done.done and state_of(done) == S.FAILED
        assert "recovery policy: fail" in done.error.message
        assert_legal_walk(cell, op.name)
    finally:
        cell.close()


STUBBORN = task(
    "executive.test.stubborn",
    name="once",
    params="[type.googleapis.com/google.protobuf.Duration] { seconds: 30 }",
)


def test_a_skill_that_is_not_repeatable_fails_instead_of_running_twice(cell: Cell) -> None:
    op = cell.client.create(tree(root(par(STUBBORN, wait(30, name="other"), name="p"))))
    cell.client.start(op.name)
    _until_running(cell, op.name, "once")
    cell.restart()
    md = metadata_of(cell.client.get(op.name))
    assert md.operation_state == S.SUSPENDED
    titles = {c.related_to.behavior_tree_node.node_id: c.title for c in md.diagnostics.context}
    assert "not repeatable" in titles[node(md, "once").id]
    assert "runs again" in titles[node(md, "other").id]
    cell.client.resume(op.name)
    done = cell.client.wait_for(op.name, lambda o: o.done, timeout=TIMEOUT)
    assert state_of(done) == S.FAILED
    md = metadata_of(done)
    assert state(md, "once") == "FAILED"
    assert _started_nodes(cell, op.name).count(node(md, "once").id) == 1
    assert "not safely repeatable" in error_status(done).title
    failed = [
        e
        for e in stream_events(cell, op.name)
        if isinstance(e, ev.SkillCallFinished) and e.status.status_code.code == st.NOT_REPEATABLE
    ]
    assert len(failed) == 1


@pytest.mark.parametrize(("restarts", "scan"), [(1, False), (2, False), (1, True)])
def test_many_interrupted_operations_recover_at_once(
    tmp_path: Path, restarts: int, scan: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    if scan:  # start-up reads the streams in one scan of the log instead of one by one
        monkeypatch.setattr("executive.application.SCAN_THRESHOLD", 0)
    cell = Cell(tmp_path / "x.db", max_operations=12)
    try:
        names = []
        for i in range(12):
            op = cell.client.create(
                tree(root(seq(log(f"n{i}", name="a", into="k"), wait(30, name="slow"), name="s")))
            )
            cell.client.start(op.name)
            names.append(op.name)
        for name in names:
            _until_running(cell, name, "slow")
        for _ in range(restarts):
            cell.restart()
        for i, name in enumerate(names):
            md = metadata_of(cell.client.get(name))
            assert md.operation_state == S.SUSPENDED
            recovered = [
                e for e in stream_events(cell, name) if isinstance(e, ev.OperationRecovered)
            ]
            assert len(recovered) == 1  # a second restart finds it at rest
            assert blackboard(cell, cell.client.get(name))["k"] == f"n{i}"
            assert_legal_walk(cell, name)
    finally:
        cell.close()


# --- StartOperationRequest.recovery_nodes: fast-forward ---


def _ref(md, name: str) -> BehaviorTree.NodeIdentifier:  # type: ignore[no-untyped-def]
    n = node(md, name)
    tree_id = md.behavior_tree.tree_id
    return BehaviorTree.NodeIdentifier(tree_id=tree_id, node_id=n.id)


def test_recovery_nodes_fast_forward_a_sequence(cell: Cell) -> None:
    text = root(
        seq(
            log("a", name="a", into="a"),
            log("b", name="b", into="b"),
            log("c", name="c", into="c"),
            name="s",
        )
    )
    op = cell.client.create(tree(text))
    md = metadata_of(op)
    cell.client.start(op.name, recovery_nodes=[_ref(md, "b")])
    done = cell.client.wait_for(op.name, lambda o: o.done, timeout=TIMEOUT)
    md = metadata_of(done)
    assert state_of(done) == S.SUCCEEDED
    assert node(md, "a").recovered and state(md, "a") == "SUCCEEDED"
    assert not node(md, "b").recovered and not node(md, "c").recovered
    assert node(md, "a").id not in _started_nodes(cell, op.name)
    assert set(blackboard(cell, done)) == {"b", "c"}


def test_recovery_nodes_one_per_parallel_branch_others_skipped(cell: Cell) -> None:
    left = seq(log("x1", name="x1", into="x1"), log("x2", name="x2", into="x2"), name="left")
    right = seq(log("y1", name="y1", into="y1"), log("y2", name="y2", into="y2"), name="right")
    other = log("z", name="z", into="z")
    op = cell.client.create(tree(root(par(left, right, other, name="p"))))
    md = metadata_of(op)
    cell.client.start(op.name, recovery_nodes=[_ref(md, "x2"), _ref(md, "y2")])
    done = cell.client.wait_for(op.name, lambda o: o.done, timeout=TIMEOUT)
    md = metadata_of(done)
    assert state_of(done) == S.SUCCEEDED
    assert set(blackboard(cell, done)) == {"x2", "y2"}  # z's branch was skipped, not executed
    assert all(node(md, n).recovered for n in ("x1", "y1", "z", "left", "right", "p"))
    assert not node(md, "x2").recovered


def test_recovery_nodes_in_a_later_fallback_try(cell: Cell) -> None:
    first = log("first", name="first", into="first")
    second = log("second", name="second", into="second")
    op = cell.client.create(tree(root(fallback((None, first), (None, second)))))
    md = metadata_of(op)
    cell.client.start(op.name, recovery_nodes=[_ref(md, "second")])
    done = cell.client.wait_for(op.name, lambda o: o.done, timeout=TIMEOUT)
    md = metadata_of(done)
    assert state_of(done) == S.SUCCEEDED
    assert state(md, "first") == "FAILED" and node(md, "first").recovered
    assert set(blackboard(cell, done)) == {"second"}


@pytest.mark.parametrize(
    ("text", "targets", "options", "words"),
    [
        (root(seq(NOOP_A, NOOP_B, name="s")), ["a", "b"], {}, "different branches of a parallel"),
        (root(seq(NOOP_A, name="s")), ["a"], {"execution_mode": 2}, "execution_mode"),
        (root(branch(cel("true"), seq(NOOP_A, name="t"), None)), ["a"], {}, "branch"),
    ],
)
def test_bad_recovery_nodes_are_invalid_and_change_nothing(
    cell: Cell, text: str, targets: list[str], options: dict, words: str
) -> None:
    op = cell.client.create(tree(text))
    md = metadata_of(op)
    with pytest.raises(grpc.RpcError) as info:
        cell.client.start(op.name, recovery_nodes=[_ref(md, t) for t in targets], **options)
    assert info.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert words in info.value.details()
    assert state_of(cell.client.get(op.name)) == S.ACCEPTED


def test_unknown_recovery_node_is_named(cell: Cell) -> None:
    op = cell.client.create(tree(root(seq(NOOP_A, name="s"))))
    ref = BehaviorTree.NodeIdentifier(tree_id="nowhere", node_id=4)
    with pytest.raises(grpc.RpcError) as info:
        cell.client.start(op.name, recovery_nodes=[ref])
    assert info.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "nowhere:4" in info.value.details()


def test_a_step_after_a_restart_reruns_the_interrupted_call_as_a_recorded_decision(
    tmp_path: Path,
) -> None:
    Mode = pb.ResumeOperationRequest.ResumeMode
    cell = Cell(tmp_path / "x.db")
    try:
        op = cell.client.create(tree(root(seq(wait(0.4, name="w"), log("after", name="a")))))
        cell.client.start(op.name, execution_mode=ExecutionMode.EXECUTION_MODE_STEP_WISE)
        cell.client.wait_for(
            op.name,
            lambda o: any(isinstance(e, ev.SkillCallStarted) for e in stream_events(cell, o.name)),
        )
        cell.restart()  # the wait's call dies with the process; the log has it in flight
        assert state_of(cell.client.get(op.name)) == S.SUSPENDED
        cell.client.resume(op.name, Mode.STEP)
        stepped = cell.client.wait_for(op.name, lambda o: state_of(o) == S.SUSPENDED)
        assert state(metadata_of(stepped), "w") == "SUCCEEDED"
        events = stream_events(cell, op.name)
        (retried,) = [e for e in events if isinstance(e, ev.SkillCallRetried)]
        (started,) = [e for e in events if isinstance(e, ev.SkillCallStarted)]
        assert (retried.call_id, retried.attempt) == (started.call_id, 2)
        assert "restart" in retried.reason
        cell.client.resume(op.name, Mode.CONTINUE)
        done = cell.client.wait_for(op.name, lambda o: o.done)
        assert state_of(done) == S.SUCCEEDED
        assert_legal_walk(cell, op.name)
    finally:
        cell.close()
