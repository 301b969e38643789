"""Limits on what one caller may ask of the server, each refused with a message naming it.

Message size is gRPC's (server.MAX_MESSAGE_BYTES); the rest are checked by the guard
(executive.service.guard) before a request reaches a servicer.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from google.protobuf.descriptor import FieldDescriptor
from google.protobuf.message import Message

from bt.load import MAX_NODES

_NODE = "intrinsic_proto.executive.BehaviorTree.Node"


@dataclass(frozen=True)
class Limits:
    max_tree_nodes: int = MAX_NODES  # nodes of a tree at CreateOperation, sub-trees included
    # Nodes on the longest root-to-leaf path (protobuf's nesting limit of 100 messages allows
    # about 49 anyway: a node and its composite are two).
    max_tree_depth: int = 40
    max_blackboard_value_bytes: int = 1024 * 1024  # a value written by UpdateBlackboardValue
    max_streams_per_principal: int = 64  # StreamEvents and WaitOperation calls open at once
    requests_per_second: float = 1000.0  # per principal, sustained (a token bucket) ...
    request_burst: int = 2000  # ... and at once


def tree_size(message: Message) -> tuple[int, int]:
    """The number of behavior-tree nodes in `message` and the depth of their nesting."""
    count, deepest = 0, 0
    pending: list[tuple[Message, int]] = [(message, 0)]
    while pending:
        current, depth = pending.pop()
        if current.DESCRIPTOR.full_name == _NODE:
            depth += 1
            count += 1
            deepest = max(deepest, depth)
        for field, value in current.ListFields():
            if field.type != FieldDescriptor.TYPE_MESSAGE:
                continue
            if field.message_type.GetOptions().map_entry:
                entry = field.message_type.fields_by_name["value"]
                values = list(value.values()) if entry.type == FieldDescriptor.TYPE_MESSAGE else []
            elif field.is_repeated:
                values = list(value)
            else:
                values = [value]
            pending.extend((v, depth) for v in values)
    return count, deepest


class TokenBucket:
    """`rate` requests a second on average, `burst` at once."""

    def __init__(self, rate: float, burst: int) -> None:
        self.rate, self.burst = rate, float(burst)
        self._tokens, self._at = float(burst), time.monotonic()

    def take(self) -> bool:
        now = time.monotonic()
        self._tokens = min(self.burst, self._tokens + (now - self._at) * self.rate)
        self._at = now
        if self._tokens < 1.0:
            return False
        self._tokens -= 1.0
        return True
