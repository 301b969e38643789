"""Blackboard commands of the ExecutiveBlackboard service, as decide functions."""

from __future__ import annotations

from executive_pb.executive.v1 import events_pb2 as ev
from google.protobuf import any_pb2, timestamp_pb2
from google.protobuf.message import DecodeError, Message

from bt.state import PROCESS_SCOPE
from bt.values import UnresolvableTypeError, to_cel
from executive.aggregate import OperationState
from executive.errors import InvalidRequestError, OperationNotFoundError


class BlackboardKeyNotFoundError(OperationNotFoundError):
    def __init__(self, operation: str, scope: str, key: str) -> None:
        super(OperationNotFoundError, self).__init__(
            f"operation {operation} has no blackboard value {key!r} in scope {scope!r}"
        )


def scope_of(scope: str | None) -> str:
    """An unset or empty scope means the process tree's scope."""
    return scope or PROCESS_SCOPE


def lookup(
    operation: str, board: dict[str, dict[str, any_pb2.Any]], key: str, scope: str | None
) -> any_pb2.Any:
    """The value at `key` in `scope` of an operation's blackboard `board` (by scope)."""
    values = board.get(scope_of(scope), {})
    if key not in values:
        raise BlackboardKeyNotFoundError(operation, scope_of(scope), key)
    return values[key]


def _counter_events(s: OperationState, key: str, value: any_pb2.Any) -> list[Message]:
    """Writing a loop or retry counter key also moves that node's counter."""
    from google.protobuf import wrappers_pb2

    assert s.index is not None
    out: list[Message] = []
    for (tree_id, node_id), info in s.index.nodes.items():
        node = info.node
        keys = {
            node.loop.loop_counter_blackboard_key if info.kind == "loop" else "",
            node.retry.retry_counter_blackboard_key if info.kind == "retry" else "",
        }
        if key in keys - {""}:
            number = wrappers_pb2.Int64Value()
            if not value.Unpack(number):
                raise InvalidRequestError(
                    f"value: {key!r} is the counter of node "
                    f"{tree_id}:{node_id}; it takes an Int64Value"
                )
            out.append(ev.NodeCounterChanged(tree_id=tree_id, node_id=node_id, value=number.value))
    return out


def check_value(value: any_pb2.Any) -> None:
    """A value whose bytes do not parse as the type it names (an item of an AnyList too) is
    refused here: conditions reading it would fail on it later. Unknown types may be stored."""
    try:
        to_cel(value)
    except UnresolvableTypeError:
        pass
    except DecodeError as exc:
        raise InvalidRequestError(
            f"value.value: does not parse as {value.type_url.rpartition('/')[2]}: {exc}"
        ) from exc


def decide_update(key: str, scope: str, value: any_pb2.Any):  # type: ignore[no-untyped-def]
    if not key:
        raise InvalidRequestError("value.key must not be empty")

    def decide(s: OperationState, now: timestamp_pb2.Timestamp) -> list[Message]:
        check_value(value)  # in the decision: the refusal is recorded with the command
        return [
            ev.BlackboardValueSet(scope=scope_of(scope), key=key, value=value),
            *_counter_events(s, key, value),
        ]

    return decide


def decide_delete(key: str, scope: str):  # type: ignore[no-untyped-def]
    def decide(s: OperationState, now: timestamp_pb2.Timestamp) -> list[Message]:
        lookup(s.name, s.run.blackboard, key, scope)
        return [ev.BlackboardValueDeleted(scope=scope_of(scope), key=key)]

    return decide


def decide_merge(values: list[ev.BlackboardValueSet]):  # type: ignore[no-untyped-def]
    """Load a snapshot: keys in both are overwritten from the snapshot (MERGE)."""

    def decide(s: OperationState, now: timestamp_pb2.Timestamp) -> list[Message]:
        return list(values)

    return decide
