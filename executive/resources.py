"""Resources (wire contract §5.16, §5.23): the cell's resource handles and their binding.

The simulated cell offers two resources, the handles `arm` (the robot arm) and `gripper`; an
executive without a cell offers none. On this API only handle names travel. StartOperation
binds the operation tree's declared resource slots (`description.resource_selectors`) to
handles: every key of `resources` must be a declared slot and every value one of the cell's
handles; a declared slot left out takes the handle of its own name if there is one. The
binding is recorded in `OperationStarted.resources`, so a restart keeps it. A task node's
`BehaviorCall.resources` names a handle directly or refers to one of those slots; a skill
receives the handles of its call in `SkillContext.resources`. We provide no resource services,
so `capability_names` are not matched and `sharing_type` is ignored.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Final

from bt.resources import binding_at, call_handles
from bt.signature import TreeSignature
from executive.errors import InvalidRequestError

if TYPE_CHECKING:
    from bt.state import SkillCall
    from executive.aggregate import OperationState


@dataclass(frozen=True, slots=True)
class Resource:
    name: str
    description: str


CELL_RESOURCES: Final = (
    Resource("arm", "the simulated 7-joint robot arm"),
    Resource("gripper", "the simulated parallel gripper on the arm"),
)


def cell_handles(has_cell: bool) -> tuple[str, ...]:
    return tuple(r.name for r in CELL_RESOURCES) if has_cell else ()


def _listed(names: tuple[str, ...] | list[str]) -> str:
    return ", ".join(names) if names else "none"


def bind(
    signature: TreeSignature | None, requested: Mapping[str, str], handles: tuple[str, ...]
) -> dict[str, str]:
    """The slot → handle assignment for a StartOperation; refuses what cannot be bound.

    Raises:
        InvalidRequestError: naming the slot and what is available.
    """
    slots = signature.resource_slots if signature is not None else ()
    if not slots:
        if requested:
            given = ", ".join(sorted(requested))
            raise InvalidRequestError(f"resources: the tree declares no resource slots ({given})")
        return {}
    for slot, handle in sorted(requested.items()):
        if slot not in slots:
            raise InvalidRequestError(
                f"resources: {slot!r} is not a resource slot of the tree (slots: {_listed(slots)})"
            )
        if handle not in handles:
            raise InvalidRequestError(
                f"resources: slot {slot!r}: no resource {handle!r} (available: {_listed(handles)})"
            )
    bound = dict(requested)
    for slot in slots:
        if slot in bound:
            continue
        if slot not in handles:
            raise InvalidRequestError(
                f"resources: no resource for slot {slot!r}; bind it in resources "
                f"(available: {_listed(handles)})"
            )
        bound[slot] = slot
    return bound


def bound_handles(s: OperationState, call: SkillCall) -> dict[str, str]:
    """The handles of a running call, from its node's `resources` and the run's binding."""
    info = s.index.nodes.get(call.key) if s.index is not None else None
    if info is None or info.kind != "task":
        return {}
    bound = s.started.resources if s.started is not None else {}
    return call_handles(info.node.task.call_behavior, binding_at(s.index, call.key, bound))
