"""The run's next step, decided: what the engine does next and what it means for the operation.

Pure: given the folded state and the time, `next_events` returns the events of one step,
already folded into the state (the engine reads its own effects as it decides), through the
same `evolve` as a rebuild from the log. No I/O: the operation appends them.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import executive_execution_mode_pb2, run_metadata_pb2
from executive_pb.intrinsic.status import extended_status_pb2
from google.protobuf import timestamp_pb2
from google.protobuf.message import Message
from google.rpc import code_pb2

from bt.cel import CelError
from bt.engine import Engine, TickOptions, suspend_events
from bt.signature import tree_result
from bt.state import NodeState
from bt.status import node_status
from executive.aggregate import OperationState, evolve, transition
from executive.controls import abandon_status

S = run_metadata_pb2.RunMetadata.State
ExecutionMode = executive_execution_mode_pb2.ExecutionMode
Outcome = ev.SkillCallFinished
ExtendedStatus = extended_status_pb2.ExtendedStatus

# States in which the run moves by itself (an engine step may have something to do).
MOVING = frozenset({S.PREPARING, S.RUNNING, S.SUSPENDING, S.CANCELING})


def next_events(
    s: OperationState,
    now: timestamp_pb2.Timestamp,
    *,
    suspend_checkpoint: Callable[[], Message] | None = None,
) -> list[Message]:
    """The events of the run's next step (none: it waits for a skill or a command), folded
    into `s`. `suspend_checkpoint` gives the world's checkpoint when the run suspends (a run
    that drives a simulated world)."""
    if s.state not in MOVING:
        return []
    out: list[Message] = []

    def emit(event: Message) -> None:
        evolve(s, event)
        out.append(event)

    if s.state == S.PREPARING:
        emit(transition(s, S.RUNNING, now, reason="tree bound"))
    assert s.index is not None
    opts = TickOptions(
        now=now,
        allow_start=s.state == S.RUNNING,
        cancel=s.state == S.CANCELING,
        step_wise=s.execution_mode == ExecutionMode.EXECUTION_MODE_STEP_WISE,
    )
    engine = Engine(s.index, s.run, fold=partial(evolve, s))
    ticked = engine.settle(opts) if s.state == S.SUSPENDING else engine.tick(s.root, opts)
    out.extend(ticked)
    root = s.run.nodes[s.root]
    abandoned = any(c.outcome == Outcome.OUTCOME_ABANDONED for c in s.run.calls.values())
    if root.state == NodeState.SUCCEEDED:
        emit(success_event(s, now))
    elif abandoned and root.state in (NodeState.FAILED, NodeState.CANCELED):
        emit(failure_event(s, now, abandon_status(s, now)))
    elif root.state == NodeState.FAILED:
        emit(failure_event(s, now, root.status))
    elif root.state == NodeState.CANCELED or (
        s.state == S.CANCELING and root.state == NodeState.ACCEPTED
    ):
        emit(transition(s, S.CANCELED, now, reason="every running node has stopped"))
    elif s.state == S.RUNNING and any(isinstance(e, ev.SuspendRequested) for e in ticked):
        reason = next(e.reason for e in ticked if isinstance(e, ev.SuspendRequested))
        emit(transition(s, S.SUSPENDING, now, reason=reason))
    if s.state == S.SUSPENDING and not s.run.calls_in_flight():
        for event in suspend_events(s.run, now):
            emit(event)
        if suspend_checkpoint is not None:
            emit(suspend_checkpoint())
        emit(transition(s, S.SUSPENDED, now, reason="every running node has finished"))
    return out


def success_event(s: OperationState, now: timestamp_pb2.Timestamp) -> Message:
    """SUCCEEDED with the tree's return value, or FAILED if it cannot be computed."""
    event = transition(s, S.SUCCEEDED, now, reason="the tree succeeded")
    expression = s.tree.return_value_expression
    if expression:
        try:
            event.result.CopyFrom(tree_result(s.tree, s.run.scope()))  # typed (§5.23)
        except CelError as exc:
            status = node_status(
                f"return_value_expression failed: {exc}",
                tree_id=s.tree.tree_id,
                node_id=s.root[1],
            )
            return failure_event(s, now, status)
    return event


def failure_event(
    s: OperationState, now: timestamp_pb2.Timestamp, status: ExtendedStatus | None
) -> ev.OperationStateChanged:
    """FAILED with `status` as the operation's error (DEADLINE_EXCEEDED if a call timed out)."""
    event = transition(s, S.FAILED, now, reason="the tree failed")
    if status is not None:
        event.error.CopyFrom(status)
    if not event.error.title:
        event.error.title = f"operation {s.name} failed"
    event.error.timestamp.CopyFrom(now)
    timed_out = any(c.timed_out for c in s.run.calls.values())
    event.error_code = code_pb2.DEADLINE_EXCEEDED if timed_out else code_pb2.UNKNOWN
    return event
