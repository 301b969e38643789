"""Operator controls over a real server: step-wise execution, breakpoints, disabled nodes,
start at a node, force-abandon, reset; each run's log is a legal walk of the lifecycle, and a
run suspended by a control is still there, in the same place and mode, after a restart."""

from __future__ import annotations

import time

import grpc
import pytest
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import (
    behavior_tree_pb2,
    executive_execution_mode_pb2,
)
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from google.protobuf.message import Message

from bt.model import TreeIndex
from executive import lifecycle
from executive.client import metadata_of, state_of
from executive.history import read_operation_events
from tests.conftest import Cell, fail, task, tree, wait
from tests.trees import (
    TIMEOUT,
    S,
    blackboard,
    branch,
    cel,
    data,
    decorate,
    error_status,
    fallback,
    loop,
    node,
    noop,
    par,
    retry,
    root,
    seq,
    state,
    states,
)

Resume = pb.ResumeOperationRequest
Breakpoint = behavior_tree_pb2.BehaviorTree.Breakpoint
Settings = behavior_tree_pb2.BehaviorTree.Node.ExecutionSettings
STEP_WISE = executive_execution_mode_pb2.EXECUTION_MODE_STEP_WISE
NORMAL = executive_execution_mode_pb2.EXECUTION_MODE_NORMAL


# --- reading the log and the suspension ---


def stream_events(cell: Cell, name: str) -> list[Message]:
    return read_operation_events(cell.db, name)


def assert_legal_walk(cell: Cell, name: str) -> list[int]:
    """The operation's recorded states are a walk of the lifecycle graph; returns the walk."""
    walk = [
        e.to_state for e in stream_events(cell, name) if isinstance(e, ev.OperationStateChanged)
    ]
    assert lifecycle.first_illegal_step(walk) is None, [S.Name(x) for x in walk]
    return walk


def suspended_at(cell: Cell, name: str) -> str:
    """The name of the node the operation is suspended at, from RunMetadata.diagnostics."""
    md = metadata_of(cell.client.get(name))
    assert md.operation_state == S.SUSPENDED
    ref = md.diagnostics.related_to.behavior_tree_node
    assert ref.tree_id, f"the suspension names no node: {md.diagnostics}"
    return TreeIndex(md.behavior_tree).info((ref.tree_id, ref.node_id)).node.name


def start(cell: Cell, text: str, **options: object) -> str:
    op = cell.client.create(tree(text))
    cell.client.start(op.name, **options)
    return op.name


def stopped(cell: Cell, name: str):  # type: ignore[no-untyped-def]
    return cell.client.wait_stopped(name, timeout=TIMEOUT)


def step_through(cell: Cell, name: str, modes: list[int] | None = None) -> list[str]:
    """Resume with each of `modes` (then STEP) at every suspension until the run ends; the
    names of the nodes it suspended at, in order, then the final operation state."""
    stops: list[str] = []
    pending = list(modes or [])
    while True:
        op = stopped(cell, name)
        if op.done:
            return [*stops, S.Name(state_of(op))]
        stops.append(suspended_at(cell, name))
        assert len(stops) < 50, stops
        cell.client.resume(name, pending.pop(0) if pending else Resume.STEP)


# --- step-wise ---


def test_step_wise_sequence_suspends_after_each_node(cell: Cell) -> None:
    name = start(cell, root(seq(noop("a"), noop("b"), name="s")), execution_mode=STEP_WISE)
    stopped(cell, name)
    md = metadata_of(cell.client.get(name))
    assert md.execution_mode == STEP_WISE
    assert (state(md, "a"), state(md, "b")) == ("SUCCEEDED", "ACCEPTED")
    assert "step-wise" in md.diagnostics.title
    # The root's end is the run's end: it does not suspend again (see the README).
    assert step_through(cell, name) == ["a", "b", "SUCCEEDED"]
    walk = assert_legal_walk(cell, name)
    assert walk.count(S.SUSPENDED) == 2


def test_step_wise_parallel_suspends_when_a_child_finishes(cell: Cell) -> None:
    name = start(cell, root(par(noop("a"), noop("b"), name="p")), execution_mode=STEP_WISE)
    stops = step_through(cell, name)
    # Both children run at once; each suspension names one that finished, and both finish.
    assert stops[-1] == "SUCCEEDED"
    assert 1 <= len(stops) - 1 <= 2 and set(stops[:-1]) <= {"a", "b"}
    assert states(metadata_of(cell.client.get(name)))["b"] == "SUCCEEDED"
    assert_legal_walk(cell, name)


def test_step_wise_retry_steps_through_every_attempt(cell: Cell) -> None:
    attempt = seq(
        data("k", "n", name="d"),
        branch(cel("n < 1"), fail("first try", name="f"), None),
        name="att",
    )
    name = start(cell, root(retry(attempt, max_tries=3)), execution_mode=STEP_WISE)
    assert step_through(cell, name) == ["d", "f", "br", "att", "d", "br", "att", "SUCCEEDED"]
    assert node(metadata_of(cell.client.get(name)), "retry").retry.num_tries == 2
    assert_legal_walk(cell, name)


def test_step_wise_loop_suspends_after_each_iteration(cell: Cell) -> None:
    name = start(cell, root(loop(noop("body"), max_times=3)), execution_mode=STEP_WISE)
    assert step_through(cell, name) == ["body", "body", "body", "SUCCEEDED"]
    assert_legal_walk(cell, name)


def test_next_runs_the_next_subtree_through(cell: Cell) -> None:
    inner = seq(noop("b1"), noop("b2"), name="inner")
    text = root(seq(noop("a"), inner, noop("c"), name="s"))
    name = start(cell, text, execution_mode=STEP_WISE)
    # After `a`, NEXT steps over `inner`: b1 and b2 do not suspend; inner's end does.
    assert step_through(cell, name, [Resume.NEXT]) == ["a", "inner", "c", "SUCCEEDED"]
    # Plain STEP visits every node of the same tree.
    cell.client.reset(name)
    cell.client.start(name, execution_mode=STEP_WISE)
    assert step_through(cell, name) == ["a", "b1", "b2", "inner", "c", "SUCCEEDED"]


def test_next_after_a_before_breakpoint_runs_that_subtree(cell: Cell) -> None:
    inner = decorate(seq(noop("b1"), noop("b2"), name="inner"), "breakpoint: BEFORE")
    name = start(cell, root(seq(noop("a"), inner, noop("c"), name="s")), execution_mode=STEP_WISE)
    stops = step_through(cell, name, [Resume.STEP, Resume.NEXT])
    assert stops == ["a", "inner", "inner", "c", "SUCCEEDED"]


def test_continue_leaves_step_wise_mode(cell: Cell) -> None:
    name = start(
        cell, root(seq(noop("a"), noop("b"), noop("c"), name="s")), execution_mode=STEP_WISE
    )
    assert step_through(cell, name, [Resume.CONTINUE]) == ["a", "SUCCEEDED"]
    assert metadata_of(cell.client.get(name)).execution_mode == NORMAL


@pytest.mark.parametrize("mode", [Resume.STEP, Resume.NEXT])
def test_step_and_next_outside_step_wise_are_rejected_and_recorded(cell: Cell, mode: int) -> None:
    name = start(cell, root(seq(decorate(noop("a"), "breakpoint: AFTER"), noop("b"), name="s")))
    assert suspended_at(cell, stopped(cell, name).name) == "a"
    with pytest.raises(grpc.RpcError) as info:
        cell.client.resume(name, mode)
    assert info.value.code() == grpc.StatusCode.FAILED_PRECONDITION
    assert "step-wise" in info.value.details()
    assert state_of(cell.client.get(name)) == S.SUSPENDED
    rejected = [
        e
        for e in stream_events(cell, name)
        if isinstance(e, ev.CommandRecorded) and e.command == "ResumeOperation" and not e.accepted
    ]
    assert len(rejected) == 1


# --- breakpoints ---


def test_before_breakpoint_on_a_task_suspends_before_it_runs(cell: Cell) -> None:
    text = root(seq(noop("a"), decorate(data("k", "1", name="d"), "breakpoint: BEFORE"), name="s"))
    name = start(cell, text)
    stopped(cell, name)
    assert suspended_at(cell, name) == "d"
    md = metadata_of(cell.client.get(name))
    assert state(md, "a") == "SUCCEEDED" and state(md, "d") != "SUCCEEDED"
    assert "k" not in blackboard(cell, cell.client.get(name))
    cell.client.resume(name)
    op = stopped(cell, name)
    assert op.done and blackboard(cell, op)["k"] == 1
    assert_legal_walk(cell, name)


def test_after_breakpoint_on_a_composite_suspends_before_its_parent_reacts(cell: Cell) -> None:
    inner = decorate(seq(noop("b1"), noop("b2"), name="inner"), "breakpoint: AFTER")
    name = start(cell, root(seq(inner, noop("c"), name="s")))
    stopped(cell, name)
    assert suspended_at(cell, name) == "inner"
    md = metadata_of(cell.client.get(name))
    assert (state(md, "inner"), state(md, "c")) == ("SUCCEEDED", "ACCEPTED")
    cell.client.resume(name)
    assert stopped(cell, name).done
    assert_legal_walk(cell, name)


def _sub_tree_text() -> str:
    inner = seq(noop("x"), noop("y"), name="sub_root")
    called = f'{{ name: "call" sub_tree {{ tree {{ tree_id: "inner_tree" root {inner} }} }} }}'
    return root(seq(noop("a"), called, noop("c"), name="s"))


@pytest.mark.parametrize("kind", [Breakpoint.BEFORE, Breakpoint.AFTER])
def test_runtime_breakpoint_inside_a_sub_tree(cell: Cell, kind: int) -> None:
    op = cell.client.create(tree(_sub_tree_text()))
    md = metadata_of(op)
    y = node(md, "y")
    bp = Breakpoint(tree_id="inner_tree", node_id=y.id, type=kind)
    created = cell.client.stub.CreateBreakpoint(
        pb.CreateBreakpointRequest(name=op.name, breakpoint=bp)
    )
    assert created == bp
    listed = cell.client.stub.ListBreakpoints(pb.ListBreakpointsRequest(name=op.name)).breakpoints
    assert list(listed) == [bp]
    assert node(metadata_of(cell.client.get(op.name)), "y").decorators.breakpoint == kind
    cell.client.start(op.name)
    stopped(cell, op.name)
    assert suspended_at(cell, op.name) == "y"
    md = metadata_of(cell.client.get(op.name))
    assert state(md, "x") == "SUCCEEDED"
    assert (state(md, "y") == "SUCCEEDED") == (kind == Breakpoint.AFTER)
    cell.client.resume(op.name)
    assert stopped(cell, op.name).done
    assert_legal_walk(cell, op.name)


def test_breakpoint_in_a_condition_tree(cell: Cell) -> None:
    check = decorate(noop("probe"), "breakpoint: BEFORE")
    cond = f'behavior_tree {{ tree_id: "cond_tree" root {check} }}'
    name = start(cell, root(seq(branch(cond, noop("then"), None), name="s")))
    stopped(cell, name)
    assert suspended_at(cell, name) == "probe"
    md = metadata_of(cell.client.get(name))
    assert md.diagnostics.related_to.behavior_tree_node.tree_id == "cond_tree"
    cell.client.resume(name)
    op = stopped(cell, name)
    assert op.done and state(metadata_of(op), "then") == "SUCCEEDED"


def test_list_and_delete_breakpoints_agree_with_the_tree(cell: Cell) -> None:
    op = cell.client.create(tree(_sub_tree_text()))
    md = metadata_of(op)
    stub = cell.client.stub

    def listed() -> list[tuple[str, int, int]]:
        got = stub.ListBreakpoints(pb.ListBreakpointsRequest(name=op.name)).breakpoints
        return sorted((b.tree_id, b.node_id, b.type) for b in got)

    def in_tree() -> list[tuple[str, int, int]]:
        index = TreeIndex(metadata_of(cell.client.get(op.name)).behavior_tree)
        return sorted(
            (k[0], k[1], i.node.decorators.breakpoint)
            for k, i in index.nodes.items()
            if i.node.decorators.HasField("breakpoint")
        )

    process = md.behavior_tree.tree_id
    for tree_id, name, kind in [
        (process, "a", Breakpoint.BEFORE),
        ("inner_tree", "x", Breakpoint.AFTER),
    ]:
        stub.CreateBreakpoint(
            pb.CreateBreakpointRequest(
                name=op.name,
                breakpoint=Breakpoint(tree_id=tree_id, node_id=node(md, name).id, type=kind),
            )
        )
    assert listed() == in_tree() and len(listed()) == 2
    # Creating one where one exists replaces its type.
    stub.CreateBreakpoint(
        pb.CreateBreakpointRequest(
            name=op.name,
            breakpoint=Breakpoint(tree_id=process, node_id=node(md, "a").id, type=Breakpoint.AFTER),
        )
    )
    assert (process, node(md, "a").id, Breakpoint.AFTER) in listed() and listed() == in_tree()
    stub.DeleteBreakpoint(
        pb.DeleteBreakpointRequest(
            name=op.name, breakpoint=Breakpoint(tree_id=process, node_id=node(md, "a").id)
        )
    )
    assert listed() == in_tree() and len(listed()) == 1
    with pytest.raises(grpc.RpcError) as info:
        stub.DeleteBreakpoint(
            pb.DeleteBreakpointRequest(
                name=op.name, breakpoint=Breakpoint(tree_id=process, node_id=node(md, "a").id)
            )
        )
    assert info.value.code() == grpc.StatusCode.NOT_FOUND
    stub.DeleteAllBreakpoints(pb.DeleteAllBreakpointsRequest(name=op.name))
    assert listed() == in_tree() == []


@pytest.mark.parametrize(
    ("tree_id", "node_id", "kind", "words"),
    [
        ("nope", 1, Breakpoint.BEFORE, "nope"),
        (None, 999, Breakpoint.BEFORE, "999"),
        (None, 1, Breakpoint.TYPE_UNSPECIFIED, "type"),
    ],
)
def test_bad_breakpoints_are_invalid_arguments(
    cell: Cell, tree_id: str | None, node_id: int, kind: int, words: str
) -> None:
    op = cell.client.create(tree(root(seq(noop("a"), name="s"))))
    bp = Breakpoint(
        tree_id=tree_id or metadata_of(op).behavior_tree.tree_id, node_id=node_id, type=kind
    )
    with pytest.raises(grpc.RpcError) as info:
        cell.client.stub.CreateBreakpoint(pb.CreateBreakpointRequest(name=op.name, breakpoint=bp))
    assert info.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert words in info.value.details()


# --- disabled nodes ---


def _skill_calls(cell: Cell, name: str) -> list[int]:
    return [e.node_id for e in stream_events(cell, name) if isinstance(e, ev.SkillCallStarted)]


def test_disabled_node_is_skipped_as_succeeded(cell: Cell) -> None:
    off = decorate(fail("must not run", name="off"), "execution_settings { mode: DISABLED }")
    name = start(cell, root(seq(off, noop("b"), name="s")))
    op = stopped(cell, name)
    md = metadata_of(op)
    assert op.done and md.operation_state == S.SUCCEEDED
    assert (state(md, "off"), state(md, "b")) == ("SUCCEEDED", "SUCCEEDED")
    assert node(md, "off").id not in _skill_calls(cell, name)


def test_disabled_node_fails_in_a_fallback_and_as_asked(cell: Cell) -> None:
    off = decorate(noop("off"), "execution_settings { mode: DISABLED }")
    forced = decorate(
        noop("forced"), "execution_settings { mode: DISABLED disabled_result_state: FAILED }"
    )
    name = start(cell, root(seq(fallback((None, off), (None, noop("next"))), forced, name="s")))
    op = stopped(cell, name)
    md = metadata_of(op)
    assert (state(md, "off"), state(md, "next"), state(md, "forced")) == (
        "FAILED",
        "SUCCEEDED",
        "FAILED",
    )
    assert md.operation_state == S.FAILED
    assert "disabled" in error_status(op).title
    assert _skill_calls(cell, name) == [node(md, "next").id]


def test_disabling_a_node_while_running_applies_when_it_is_selected(cell: Cell) -> None:
    name = start(cell, root(seq(wait(0.4, name="w"), fail("must not run", name="x"), name="s")))
    md = metadata_of(cell.client.wait_for(name, lambda o: state(metadata_of(o), "w") == "RUNNING"))
    assert state_of(cell.client.get(name)) == S.RUNNING
    x = node(md, "x")
    cell.client.stub.SetNodeExecutionSettings(
        pb.SetNodeExecutionSettingsRequest(
            name=name,
            tree_id=md.behavior_tree.tree_id,
            node_id=x.id,
            execution_settings=Settings(mode=Settings.DISABLED),
        )
    )
    assert node(metadata_of(cell.client.get(name)), "x").decorators.execution_settings.mode == (
        Settings.DISABLED
    )
    op = stopped(cell, name)
    assert metadata_of(op).operation_state == S.SUCCEEDED
    assert x.id not in _skill_calls(cell, name)
    # Enabling it again makes the next run execute it (and fail).
    cell.client.stub.SetNodeExecutionSettings(
        pb.SetNodeExecutionSettingsRequest(
            name=name,
            tree_id=md.behavior_tree.tree_id,
            node_id=x.id,
            execution_settings=Settings(mode=Settings.NORMAL),
        )
    )
    cell.client.reset(name)
    cell.client.start(name)
    assert metadata_of(stopped(cell, name)).operation_state == S.FAILED
    assert_legal_walk(cell, name)


def test_execution_settings_for_an_unknown_node_are_invalid(cell: Cell) -> None:
    op = cell.client.create(tree(root(seq(noop("a"), name="s"))))
    with pytest.raises(grpc.RpcError) as info:
        cell.client.stub.SetNodeExecutionSettings(
            pb.SetNodeExecutionSettingsRequest(
                name=op.name,
                tree_id="elsewhere",
                node_id=1,
                execution_settings=Settings(mode=Settings.DISABLED),
            )
        )
    assert info.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "elsewhere" in info.value.details()


# --- start at a node ---


def test_start_node_runs_only_that_subtree(cell: Cell) -> None:
    inner = seq(data("k", "'inner'", name="d"), noop("i2"), name="inner")
    op = cell.client.create(tree(root(seq(fail("not me", name="a"), inner, name="s"))))
    md = metadata_of(op)
    cell.client.start(
        op.name, start_tree_id=md.behavior_tree.tree_id, start_node_id=node(md, "inner").id
    )
    op = stopped(cell, op.name)
    md = metadata_of(op)
    assert md.operation_state == S.SUCCEEDED
    assert (state(md, "a"), state(md, "inner"), state(md, "s")) == (
        "ACCEPTED",
        "SUCCEEDED",
        "ACCEPTED",
    )
    assert md.start_node_id == node(md, "inner").id
    assert blackboard(cell, op)["k"] == "inner"


def test_start_node_must_exist(cell: Cell) -> None:
    op = cell.client.create(tree(root(seq(noop("a"), name="s"))))
    with pytest.raises(grpc.RpcError) as info:
        cell.client.start(
            op.name, start_tree_id=metadata_of(op).behavior_tree.tree_id, start_node_id=77
        )
    assert info.value.code() == grpc.StatusCode.INVALID_ARGUMENT and "77" in info.value.details()
    assert state_of(cell.client.get(op.name)) == S.ACCEPTED


# --- force-abandon ---

STUBBORN = task(
    "executive.test.stubborn",
    name="stuck",
    params="[type.googleapis.com/google.protobuf.Duration] { seconds: 3600 }",
)


def _only_the_stubborn_call_left(events: list[Message], stuck: int) -> bool:
    """The call of node `stuck` was asked to cancel, and every other call has finished."""
    node_of = {e.call_id: e.node_id for e in events if isinstance(e, ev.SkillCallStarted)}
    finished = {e.call_id for e in events if isinstance(e, ev.SkillCallFinished)}
    asked = {e.call_id for e in events if isinstance(e, ev.SkillCallCancelRequested)}
    open_calls = set(node_of) - finished
    return [node_of[c] for c in open_calls] == [stuck] and open_calls <= asked


def test_force_abandon_fails_the_run_listing_the_abandoned_call(cell: Cell) -> None:
    name = start(cell, root(par(STUBBORN, wait(0.05, name="quick"), name="p")))
    cell.client.wait_for(name, lambda o: state(metadata_of(o), "stuck") == "RUNNING")
    with pytest.raises(grpc.RpcError) as info:  # only after a cancel
        cell.client.stub.ForceAbandonOperation(pb.ForceAbandonOperationRequest(name=name))
    assert info.value.code() == grpc.StatusCode.FAILED_PRECONDITION
    assert "RUNNING" in info.value.details()
    cell.client.cancel(name)
    # Once the log holds the stubborn call's cancel request and every other call has ended,
    # only that call keeps the run going: it ignores the cancel, so the run stays CANCELING.
    stuck = node(metadata_of(cell.client.get(name)), "stuck").id
    deadline = time.monotonic() + TIMEOUT
    while not _only_the_stubborn_call_left(stream_events(cell, name), stuck):
        assert time.monotonic() < deadline, "the cancel request never reached the log"
        time.sleep(0.02)
    assert state_of(cell.client.get(name)) == S.CANCELING
    cell.client.stub.ForceAbandonOperation(pb.ForceAbandonOperationRequest(name=name))
    op = cell.client.wait_for(name, lambda o: o.done, timeout=TIMEOUT)
    md = metadata_of(op)
    assert md.operation_state == S.FAILED
    status = error_status(op)
    assert "abandoned" in status.title
    assert [c.related_to.behavior_tree_node.node_id for c in status.context] == [
        node(md, "stuck").id
    ]
    assert state(md, "stuck") == "FAILED"
    walk = assert_legal_walk(cell, name)
    assert walk[-2:] == [S.CANCELING, S.FAILED]
    events = stream_events(cell, name)
    node_of_call = {e.call_id: e.node_id for e in events if isinstance(e, ev.SkillCallStarted)}
    finished = [e for e in events if isinstance(e, ev.SkillCallFinished)]
    assert [f.outcome for f in finished if node_of_call[f.call_id] == node(md, "stuck").id] == [
        ev.SkillCallFinished.OUTCOME_ABANDONED
    ]


# --- reset ---


@pytest.mark.parametrize("end", ["SUCCEEDED", "FAILED", "CANCELED", "SUSPENDED"])
@pytest.mark.parametrize("keep", [False, True])
def test_reset_after_every_stop(cell: Cell, end: str, keep: bool) -> None:
    last = {
        "SUCCEEDED": noop("last"),
        "FAILED": fail("boom", name="last"),
        "CANCELED": wait(30, name="last"),
        "SUSPENDED": decorate(noop("last"), "breakpoint: BEFORE"),
    }[end]
    name = start(cell, root(seq(data("k", "7", name="d"), last, name="s")))
    if end == "CANCELED":
        cell.client.wait_for(name, lambda o: state(metadata_of(o), "last") == "RUNNING")
        cell.client.cancel(name)
    op = stopped(cell, name)
    assert S.Name(state_of(op)) == end
    cell.client.reset(name, keep_blackboard=keep)
    op = cell.client.get(name)
    md = metadata_of(op)
    assert md.operation_state == S.ACCEPTED and not op.done
    assert set(states(md).values()) == {"ACCEPTED"}
    assert ("k" in blackboard(cell, op)) == keep
    assert_legal_walk(cell, name)


# --- across a restart ---


def test_a_run_suspended_at_a_breakpoint_survives_a_restart(cell: Cell) -> None:
    text = root(seq(noop("a"), decorate(noop("b"), "breakpoint: AFTER"), noop("c"), name="s"))
    name = start(cell, text)
    stopped(cell, name)
    assert suspended_at(cell, name) == "b"
    before = metadata_of(cell.client.get(name))
    cell.restart()
    cell.restart()
    after = metadata_of(cell.client.get(name))
    assert after.operation_state == S.SUSPENDED
    assert suspended_at(cell, name) == "b"
    assert states(after) == states(before)
    cell.client.resume(name)
    op = stopped(cell, name)
    assert op.done and state(metadata_of(op), "c") == "SUCCEEDED"
    assert_legal_walk(cell, name)


def test_a_step_wise_run_survives_a_restart_in_the_same_place_and_mode(cell: Cell) -> None:
    name = start(
        cell, root(seq(noop("a"), noop("b"), noop("c"), name="s")), execution_mode=STEP_WISE
    )
    stopped(cell, name)
    cell.client.resume(name, Resume.STEP)
    stopped(cell, name)
    assert suspended_at(cell, name) == "b"
    cell.restart()
    md = metadata_of(cell.client.get(name))
    assert md.execution_mode == STEP_WISE and suspended_at(cell, name) == "b"
    assert step_through(cell, name) == ["b", "c", "SUCCEEDED"]
    assert_legal_walk(cell, name)
