"""The resource handles of one skill call (wire contract §5.16)."""

from __future__ import annotations

from collections.abc import Mapping

from executive_pb.intrinsic.executive import behavior_call_pb2

from bt.model import NodeKey, TreeIndex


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


def binding_at(index: TreeIndex, key: NodeKey, bound: Mapping[str, str]) -> dict[str, str]:
    """The binding of resource slots that the node at `key` sees: the run's (`bound`) in the
    operation's trees; inside a called parameterisable tree, the calling task's handles by that
    tree's slots, a declared slot the call leaves out taking the handle of its name (as
    StartOperation binds the operation's tree, §5.23)."""
    caller = index.callers.get(key[0])
    if caller is None:
        return dict(bound)
    called = index.called_tree(caller)
    assert called is not None
    out = {slot: slot for slot in called.description.resource_selectors}
    out.update(
        call_handles(index.info(caller).node.task.call_behavior, binding_at(index, caller, bound))
    )
    return out
