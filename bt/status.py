"""ExtendedStatus values the engine reports when nodes fail."""

from __future__ import annotations

from collections.abc import Iterable

from executive_pb.intrinsic.status import extended_status_pb2

ExtendedStatus = extended_status_pb2.ExtendedStatus

COMPONENT = "executive.bt"

# Codes within COMPONENT.
NODE_FAILED = 1
CONDITION_ERROR = 2
DATA_ERROR = 3
ASSIGNMENT_ERROR = 4
FAIL_NODE = 5
SKILL_FAILED = 6
SKILL_TIMEOUT = 7
COLLECTED = 8
DEBUG_FAIL_ON_RESUME = 9
NOT_REPEATABLE = 10
INTERRUPTED = 11


def node_status(
    title: str,
    *,
    tree_id: str,
    node_id: int,
    code: int = NODE_FAILED,
    detail: str = "",
    context: Iterable[ExtendedStatus] = (),
) -> ExtendedStatus:
    """A failure status that points at the node it is about."""
    status = ExtendedStatus(title=title)
    status.status_code.component = COMPONENT
    status.status_code.code = code
    status.severity = ExtendedStatus.ERROR
    ref = status.related_to.behavior_tree_node
    ref.tree_id = tree_id
    ref.node_id = node_id
    if detail:
        status.user_report.message = detail
    status.context.extend(context)
    return status


def collect(statuses: list[ExtendedStatus], *, tree_id: str, node_id: int) -> ExtendedStatus:
    """One status for several propagated ones: the single one itself, or a collector."""
    if len(statuses) == 1:
        return statuses[0]
    return node_status(
        f"{len(statuses)} failures",
        tree_id=tree_id,
        node_id=node_id,
        code=COLLECTED,
        context=statuses,
    )
