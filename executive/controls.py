"""Operator controls as decide functions: breakpoints, execution settings, force-abandon.

Breakpoints and execution settings live in the tree's node decorators, so ListBreakpoints and
the tree returned in RunMetadata always agree: a runtime change is a `NodeDecoratorsChanged`
event carrying the node's new decorators (wire contract §5.10, §5.11).
"""

from __future__ import annotations

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import behavior_tree_pb2
from executive_pb.intrinsic.status import extended_status_pb2
from google.protobuf import timestamp_pb2
from google.protobuf.message import Message

from bt.model import NodeInfo
from bt.status import node_status
from executive.aggregate import OperationState, require
from executive.errors import InvalidRequestError, OperationNotFoundError

BehaviorTree = behavior_tree_pb2.BehaviorTree
Breakpoint = BehaviorTree.Breakpoint
ExtendedStatus = extended_status_pb2.ExtendedStatus
Outcome = ev.SkillCallFinished


class BreakpointNotFoundError(OperationNotFoundError):
    def __init__(self, tree_id: str, node_id: int) -> None:
        super(OperationNotFoundError, self).__init__(
            f"no breakpoint at tree {tree_id!r}, node {node_id}"
        )


def node_of(s: OperationState, tree_id: str, node_id: int) -> NodeInfo:
    """The node at tree_id/node_id of this operation, or INVALID_ARGUMENT naming what is wrong."""
    assert s.index is not None
    if tree_id not in s.index.trees:
        raise InvalidRequestError(f"tree_id {tree_id!r} is not a tree of operation {s.name}")
    info = s.index.nodes.get((tree_id, node_id))
    if info is None:
        raise InvalidRequestError(f"tree {tree_id!r} has no node {node_id}")
    return info


def breakpoints(s: OperationState) -> list[Breakpoint]:
    """Every breakpoint of the operation, as the decorators of its trees show them."""
    assert s.index is not None
    return [
        Breakpoint(tree_id=key[0], node_id=key[1], type=info.node.decorators.breakpoint)
        for key, info in sorted(s.index.nodes.items())
        if info.node.decorators.HasField("breakpoint")
    ]


def _decorators_changed(
    info: NodeInfo, decorators: BehaviorTree.Node.Decorators
) -> ev.NodeDecoratorsChanged:
    return ev.NodeDecoratorsChanged(tree_id=info.key[0], node_id=info.key[1], decorators=decorators)


def decide_create_breakpoint(bp: Breakpoint):  # type: ignore[no-untyped-def]
    def decide(s: OperationState, now: timestamp_pb2.Timestamp) -> list[Message]:
        if bp.type == Breakpoint.TYPE_UNSPECIFIED:
            raise InvalidRequestError("breakpoint.type must be BEFORE or AFTER")
        info = node_of(s, bp.tree_id, bp.node_id)
        decorators = BehaviorTree.Node.Decorators()
        decorators.CopyFrom(info.node.decorators)
        decorators.breakpoint = bp.type
        return [_decorators_changed(info, decorators)]

    return decide


def decide_delete_breakpoint(tree_id: str, node_id: int):  # type: ignore[no-untyped-def]
    def decide(s: OperationState, now: timestamp_pb2.Timestamp) -> list[Message]:
        info = node_of(s, tree_id, node_id)
        if not info.node.decorators.HasField("breakpoint"):
            raise BreakpointNotFoundError(tree_id, node_id)
        decorators = BehaviorTree.Node.Decorators()
        decorators.CopyFrom(info.node.decorators)
        decorators.ClearField("breakpoint")
        return [_decorators_changed(info, decorators)]

    return decide


def decide_delete_all_breakpoints(s: OperationState, now: timestamp_pb2.Timestamp) -> list[Message]:
    out: list[Message] = []
    for bp in breakpoints(s):
        out.extend(decide_delete_breakpoint(bp.tree_id, bp.node_id)(s, now))
    return out


def decide_execution_settings(
    tree_id: str, node_id: int, settings: BehaviorTree.Node.ExecutionSettings
):  # type: ignore[no-untyped-def]
    def decide(s: OperationState, now: timestamp_pb2.Timestamp) -> list[Message]:
        info = node_of(s, tree_id, node_id)
        decorators = BehaviorTree.Node.Decorators()
        decorators.CopyFrom(info.node.decorators)
        decorators.execution_settings.CopyFrom(settings)
        return [_decorators_changed(info, decorators)]

    return decide


def decide_force_abandon(s: OperationState, now: timestamp_pb2.Timestamp) -> list[Message]:
    """Declare every skill call still in flight abandoned; the next engine step fails the run."""
    require(s, "ForceAbandonOperation")
    out: list[Message] = []
    for call in s.run.calls_in_flight():
        status = node_status(
            f"skill call {call.call_id} ({call.skill_id}) abandoned: it did not stop after "
            "the cancel",
            tree_id=call.key[0],
            node_id=call.key[1],
        )
        out.append(
            ev.SkillCallFinished(
                call_id=call.call_id, outcome=Outcome.OUTCOME_ABANDONED, status=status, at=now
            )
        )
    return out


def abandon_status(s: OperationState, now: timestamp_pb2.Timestamp) -> ExtendedStatus:
    """The status of an operation that was force-abandoned: one context entry per call."""
    abandoned = [c for c in s.run.calls.values() if c.outcome == Outcome.OUTCOME_ABANDONED]
    status = ExtendedStatus(
        title=f"operation {s.name} was force-abandoned; {len(abandoned)} skill call(s) were "
        "abandoned and are in an unknown state",
        severity=ExtendedStatus.ERROR,
        timestamp=now,
    )
    status.status_code.component = "executive"
    status.status_code.code = 8
    status.context.extend(c.status for c in abandoned if c.status is not None)
    return status
