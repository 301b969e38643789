"""The tree as clients see it: the loaded tree with its output-only fields filled from state."""

from __future__ import annotations

from collections.abc import Mapping

from bt.model import BehaviorTree, TreeIndex
from bt.resources import binding_at, call_handles
from bt.state import PROCESS_SCOPE, NodeState, TreeState

TreeState_ = BehaviorTree  # the enum lives on the message: BehaviorTree.State

_TREE_STATE = {
    NodeState.ACCEPTED: BehaviorTree.ACCEPTED,
    NodeState.SELECTED: BehaviorTree.RUNNING,
    NodeState.EVALUATING_CONDITION: BehaviorTree.RUNNING,
    NodeState.READY: BehaviorTree.RUNNING,
    NodeState.RUNNING: BehaviorTree.RUNNING,
    NodeState.SUSPENDED: BehaviorTree.SUSPENDED,
    NodeState.CANCELING: BehaviorTree.CANCELING,
    NodeState.CANCELED: BehaviorTree.CANCELED,
    NodeState.SUCCEEDED: BehaviorTree.SUCCEEDED,
    NodeState.FAILED: BehaviorTree.FAILED,
}


def render_tree(
    tree: BehaviorTree,
    state: TreeState,
    *,
    process_tree_state: int | None = None,
    bound: Mapping[str, str] | None = None,
) -> BehaviorTree:
    """A copy of `tree` with node, condition and tree states from `state`.

    Args:
        tree: the loaded tree (ids assigned), never modified.
        state: the folded execution state.
        process_tree_state: the process tree's own `state` (derived from the operation state
            by the caller); sub-trees and condition trees report their root node's state.
        bound: the run's binding of resource slots to handles; a running call shows its
            resolved handles in `resources_current`.
    """
    shown = BehaviorTree()
    shown.CopyFrom(tree)
    index = TreeIndex(shown)
    for key, info in index.nodes.items():
        rt = state.nodes.get(key)
        if rt is None:
            continue
        node = info.node
        node.state = rt.state
        if rt.state == NodeState.FAILED and rt.failure_reason is not None:
            node.failure_reason = rt.failure_reason  # type: ignore[assignment]
        else:
            node.ClearField("failure_reason")
        node.recovered = rt.recovered
        if info.kind == "retry":
            node.retry.num_tries = 0 if rt.counter is None else rt.counter + 1
        elif info.kind == "loop":
            node.loop.num_times = rt.counter or 0
        elif info.kind == "task":
            if rt.task_state is not None:
                node.task.state = rt.task_state  # type: ignore[assignment]
            else:
                node.task.ClearField("state")
            call = state.calls.get(rt.call_id) if rt.call_id else None
            if call is not None and call.in_flight:
                behavior = node.task.call_behavior
                seen = binding_at(index, key, bound or {})
                behavior.resources_current.update(call_handles(behavior, seen))
        for path, cond in info.all_conditions.items():
            known = state.conditions.get((key[0], key[1], path))
            if known is None:
                cond.state = cond.ACCEPTED
                cond.ClearField("satisfied")
            else:
                cond.state = known.state  # type: ignore[assignment]
                if known.satisfied is None:
                    cond.ClearField("satisfied")
                else:
                    cond.satisfied = known.satisfied
    for tree_id, sub in index.trees.items():
        sub.blackboard_scope = index.scopes.get(tree_id, PROCESS_SCOPE)
        root = index.roots.get(tree_id)
        if tree_id == index.process_tree_id and process_tree_state is not None:
            sub.state = process_tree_state  # type: ignore[assignment]
        elif root is not None and root in state.nodes:
            sub.state = _TREE_STATE[state.nodes[root].state]  # type: ignore[assignment]
    return shown
