"""What a log must satisfy after any number of crashes, computed from the log alone."""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import behavior_tree_pb2, run_metadata_pb2
from google.protobuf.message import Message

from bt.model import NodeKey, TreeIndex
from executive import lifecycle

S = run_metadata_pb2.RunMetadata.State
NodeState = behavior_tree_pb2.BehaviorTree.Node.State
INTERRUPTED = frozenset({S.PREPARING, S.RUNNING, S.SUSPENDING})


@dataclass(frozen=True)
class Ack:
    """A command the client got an answer to (before any kill)."""

    operation: str
    command: str
    accepted: bool


def walk(events: Iterable[Message]) -> list[int]:
    return [e.to_state for e in events if isinstance(e, ev.OperationStateChanged)]


def illegal_step(events: Sequence[Message]) -> str | None:
    steps = walk(events)
    bad = lifecycle.first_illegal_step(steps)
    if bad is None:
        return None
    return f"{S.Name(bad[0])} -> {S.Name(bad[1])} in {[S.Name(s) for s in steps]}"


def is_deleted(events: Sequence[Message]) -> bool:
    return any(isinstance(e, ev.OperationDeleted) for e in events)


def final_state(events: Sequence[Message]) -> int:
    steps = walk(events)
    return steps[-1] if steps else S.UNSPECIFIED


def commands(events: Iterable[Message]) -> Counter[tuple[str, bool]]:
    return Counter((e.command, e.accepted) for e in events if isinstance(e, ev.CommandRecorded))


def missing_acks(acks: Iterable[Ack], operations: dict[str, Sequence[Message]]) -> list[str]:
    """Acknowledged commands the log does not have (counted: two acked resumes need two)."""
    wanted = Counter(acks)
    problems = []
    for ack, n in sorted(wanted.items(), key=str):
        have = commands(operations.get(ack.operation, ()))[(ack.command, ack.accepted)]
        if have < n:
            problems.append(f"{ack}: acknowledged {n}x, in the log {have}x")
    return problems


def calls_in_flight(events: Sequence[Message]) -> dict[str, NodeKey]:
    """Skill calls started and not finished at the end of the stream (call id -> node)."""
    open_calls: dict[str, NodeKey] = {}
    for e in events:
        if isinstance(e, ev.SkillCallStarted):
            open_calls[e.call_id] = (e.tree_id, e.node_id)
        elif isinstance(e, ev.SkillCallFinished):
            open_calls.pop(e.call_id, None)
        elif isinstance(e, ev.OperationReset):
            open_calls.clear()
    return open_calls


def reruns(events: Sequence[Message]) -> list[str]:
    """Nodes that ran again although they had finished, within one activation.

    An activation of a node ends when a loop or retry above it resets its descendants
    (NodeChildrenReset) or the operation is reset; until then a node that SUCCEEDED must not
    succeed again nor start a skill call, and a node whose call finished must not start
    another. Running again a call the log shows unfinished (interrupted by a crash) is legal.
    """
    index: TreeIndex | None = None
    succeeded: set[NodeKey] = set()
    call_done: set[NodeKey] = set()  # nodes whose call of this activation has an outcome
    node_of: dict[str, NodeKey] = {}
    finished_calls: set[str] = set()
    problems: list[str] = []
    for i, e in enumerate(events):
        if isinstance(e, ev.OperationCreated):
            index = TreeIndex(e.behavior_tree)
        elif isinstance(e, ev.OperationReset):
            succeeded.clear()
            call_done.clear()
        elif isinstance(e, ev.NodeChildrenReset):
            assert index is not None
            below = set(index.descendants((e.tree_id, e.node_id)))
            succeeded -= below
            call_done -= below
        elif isinstance(e, ev.NodeStateChanged) and e.to_state == NodeState.SUCCEEDED:
            key = (e.tree_id, e.node_id)
            if key in succeeded:
                problems.append(f"event {i}: node {key} SUCCEEDED twice in one activation")
            succeeded.add(key)
        elif isinstance(e, ev.SkillCallStarted):
            key = (e.tree_id, e.node_id)
            if key in succeeded:
                problems.append(f"event {i}: node {key} started a call after it SUCCEEDED")
            elif key in call_done:
                problems.append(f"event {i}: node {key} started a call after one finished")
            node_of[e.call_id] = key
        elif isinstance(e, ev.SkillCallFinished):
            if e.call_id in finished_calls:
                problems.append(f"event {i}: call {e.call_id} finished twice")
            finished_calls.add(e.call_id)
            if e.call_id in node_of:
                call_done.add(node_of[e.call_id])
    return problems


def retry_problems(events: Sequence[Message]) -> list[str]:
    """Every re-run of a skill call is a decision in the log, and only of an orphan.

    A call in flight when the operation reached SUSPENDED (a restart, or a fork) has nothing
    running it: the resume that follows records exactly one SkillCallRetried for it, with the
    next attempt number, before the operation runs again; no other call is ever retried.
    """
    attempts: dict[str, int] = {}  # calls in flight -> attempt
    orphans: set[str] = set()
    problems: list[str] = []
    for i, e in enumerate(events):
        if isinstance(e, ev.SkillCallStarted):
            attempts[e.call_id] = 1
        elif isinstance(e, ev.SkillCallFinished):
            attempts.pop(e.call_id, None)
            orphans.discard(e.call_id)
        elif isinstance(e, ev.OperationReset):
            attempts.clear()
            orphans.clear()
        elif isinstance(e, ev.SkillCallRetried):
            if e.call_id not in orphans:
                problems.append(f"event {i}: {e.call_id} retried, but nothing interrupted it")
            elif e.attempt != attempts[e.call_id] + 1:
                problems.append(
                    f"event {i}: {e.call_id} attempt {e.attempt} after {attempts[e.call_id]}"
                )
            else:
                attempts[e.call_id] = e.attempt
            orphans.discard(e.call_id)
        elif isinstance(e, ev.OperationStateChanged):
            if e.to_state == S.SUSPENDED:
                orphans = set(attempts)
            elif e.to_state == S.RUNNING and orphans:
                problems.append(f"event {i}: running again without re-running {sorted(orphans)}")
    return problems


def stream_problems(name: str, events: Sequence[Message]) -> list[str]:
    """Every invariant of one operation stream that does not hold, as messages."""
    out = [f"{name}: {p}" for p in reruns(events)]
    out += [f"{name}: {p}" for p in retry_problems(events)]
    if (bad := illegal_step(events)) is not None:
        out.append(f"{name}: illegal lifecycle step {bad}")
    return out


def expected_after_restart(events: Sequence[Message]) -> int:
    """The state an operation must show once a restarted executive has settled it."""
    state = final_state(events)
    if state in INTERRUPTED:
        return S.SUSPENDED
    if state == S.CANCELING:
        return S.CANCELED
    return state
