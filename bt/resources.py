"""The resource handles of one skill call (wire contract §5.16)."""

from __future__ import annotations

from collections.abc import Mapping

from executive_pb.intrinsic.executive import behavior_call_pb2


def call_handles(call: behavior_call_pb2.BehaviorCall, bound: Mapping[str, str]) -> dict[str, str]:
    """The handles of one call, by the skill's slot: a handle as named, a reference resolved
    through the run's binding of the tree's slots (`bound`, from StartOperation)."""
    out: dict[str, str] = {}
    for slot, spec in call.resources.items():
        if spec.WhichOneof("resource_specification_type") == "handle":
            out[slot] = spec.handle
        elif spec.reference in bound:
            out[slot] = bound[spec.reference]
    return out
