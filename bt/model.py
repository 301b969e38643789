"""An index over a loaded behavior tree: every node and condition of every tree, by address.

The tree itself stays the protobuf message the client uploaded (ids assigned on load). The
index adds what the engine needs to walk it without recursion through the message: each node's
parent and ordered children, the conditions attached to it, and the trees nested in it
(sub-trees and condition trees, each with its own id space). A task node that calls a
parameterisable tree holds the instance of that tree in `task.called_tree_state` (filled by the
loader); it is indexed like a sub-tree, but it and every tree nested in it use the blackboard
scope of that call (`TreeIndex.scopes`) instead of the enclosing one.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

from executive_pb.intrinsic.executive import behavior_tree_pb2

BehaviorTree = behavior_tree_pb2.BehaviorTree
Node = BehaviorTree.Node
Condition = BehaviorTree.Condition

NodeKey = tuple[str, int]
"""A node's address: (tree id, node id)."""

ConditionKey = tuple[str, int, str]
"""A condition's address: (tree id, node id, path of the condition within the node)."""


@dataclass(slots=True)
class NodeInfo:
    """Static facts about one node, derived from the tree message."""

    key: NodeKey
    node: Node
    kind: str
    parent: NodeKey | None
    children: list[NodeKey] = field(default_factory=list)
    # Conditions the node itself evaluates, by path ("decorators.condition", "while", ...).
    conditions: dict[str, Condition] = field(default_factory=dict)
    # Every condition and nested part of one, by path ("while.all_of[1]", ...).
    all_conditions: dict[str, Condition] = field(default_factory=dict)
    # Trees run by behavior_tree conditions of this node, by condition path.
    condition_trees: dict[str, str] = field(default_factory=dict)


def node_kind(node: Node) -> str:
    """The name of the node's `node_type` oneof member, or "" when unset."""
    return node.WhichOneof("node_type") or ""


def slot_children(node: Node) -> list[Node]:
    """The child nodes of a node in execution order (sub-tree roots excluded)."""
    kind = node_kind(node)
    if kind in ("sequence", "parallel"):
        return list(getattr(node, kind).children)
    if kind == "selector":
        sel = node.selector
        return [b.node for b in sel.branches] if sel.branches else list(sel.children)
    if kind == "fallback":
        fb = node.fallback
        return [t.node for t in fb.tries] if fb.tries else list(fb.children)
    if kind == "branch":
        return [getattr(node.branch, f) for f in ("then", "else") if node.branch.HasField(f)]
    if kind == "retry":
        kids = [node.retry.child] if node.retry.HasField("child") else []
        return kids + ([node.retry.recovery] if node.retry.HasField("recovery") else [])
    if kind == "loop":
        return [node.loop.do] if node.loop.HasField("do") else []
    return []


def own_conditions(node: Node) -> dict[str, Condition]:
    """The conditions a node evaluates, keyed by their path within the node."""
    found: dict[str, Condition] = {}
    if node.decorators.HasField("condition"):
        found["decorators.condition"] = node.decorators.condition
    kind = node_kind(node)
    if kind == "branch" and node.branch.HasField("if"):
        found["if"] = getattr(node.branch, "if")
    elif kind == "loop" and node.loop.HasField("while"):
        found["while"] = getattr(node.loop, "while")
    elif kind == "selector":
        # The deprecated `children` form is guarded by each child's own decorator condition.
        for i, b in enumerate(node.selector.branches):
            if b.HasField("condition"):
                found[f"branches[{i}].condition"] = b.condition
    elif kind == "fallback":
        for i, t in enumerate(node.fallback.tries):
            if t.HasField("condition"):
                found[f"tries[{i}].condition"] = t.condition
    return found


def sub_conditions(cond: Condition, path: str) -> Iterator[tuple[str, Condition]]:
    """The condition and all its nested parts, each with its path."""
    yield path, cond
    kind = cond.WhichOneof("condition_type")
    if kind in ("all_of", "any_of"):
        for i, part in enumerate(getattr(cond, kind).conditions):
            yield from sub_conditions(part, f"{path}.{kind}[{i}]")
    elif kind == "not":
        yield from sub_conditions(getattr(cond, "not"), f"{path}.not")


def call_scope(called_tree_id: str) -> str:
    """The blackboard scope of a parameterisable-tree call: named after the instance's tree id,
    which is unique within the operation."""
    return f"call:{called_tree_id}"


class TreeIndex:
    """All trees of an operation (process tree, sub-trees, condition trees), indexed by address."""

    def __init__(self, tree: BehaviorTree) -> None:
        self.tree = tree
        self.trees: dict[str, BehaviorTree] = {}
        self.roots: dict[str, NodeKey] = {}
        self.nodes: dict[NodeKey, NodeInfo] = {}
        # The blackboard scope of each tree run by a parameterisable-tree call (its own id
        # space's scope); a tree not listed uses the process scope.
        self.scopes: dict[str, str] = {}
        # The task node whose call runs each such tree (nested trees included).
        self.callers: dict[str, NodeKey] = {}
        self._add_tree(tree, parent=None)

    @property
    def process_tree_id(self) -> str:
        return self.tree.tree_id

    def info(self, key: NodeKey) -> NodeInfo:
        return self.nodes[key]

    def root(self, tree_id: str) -> NodeKey:
        return self.roots[tree_id]

    def descendants(self, key: NodeKey) -> Iterator[NodeKey]:
        """Every node below `key`, including the nodes of condition trees below it and its own."""
        info = self.nodes[key]
        for tree_id in info.condition_trees.values():
            root = self.roots[tree_id]
            yield root
            yield from self.descendants(root)
        for child in info.children:
            yield child
            yield from self.descendants(child)

    def called_tree(self, key: NodeKey) -> BehaviorTree | None:
        """The parameterisable tree a task node calls, None for a skill call."""
        info = self.nodes[key]
        if info.kind == "task" and info.node.task.HasField("called_tree_state"):
            return info.node.task.called_tree_state
        return None

    def called_trees(self) -> list[BehaviorTree]:
        """The instances of every parameterisable tree the operation's task nodes call."""
        return [tree for key in self.nodes if (tree := self.called_tree(key)) is not None]

    def _add_tree(
        self, tree: BehaviorTree, parent: NodeKey | None, call: tuple[NodeKey, str] | None = None
    ) -> None:
        """Index `tree`; `call` is (the calling task node, the call's scope) for a tree run by
        a parameterisable-tree call."""
        self.trees[tree.tree_id] = tree
        if call is not None:
            self.callers[tree.tree_id], self.scopes[tree.tree_id] = call
        if tree.HasField("root"):
            self.roots[tree.tree_id] = self._add_node(tree.tree_id, tree.root, parent)

    def _add_node(self, tree_id: str, node: Node, parent: NodeKey | None) -> NodeKey:
        key = (tree_id, node.id)
        info = NodeInfo(key=key, node=node, kind=node_kind(node), parent=parent)
        self.nodes[key] = info
        # Nested trees run in the same call as this one, if any.
        call = (self.callers[tree_id], self.scopes[tree_id]) if tree_id in self.callers else None
        info.conditions = own_conditions(node)
        for path, cond in info.conditions.items():
            for sub_path, part in sub_conditions(cond, path):
                info.all_conditions[sub_path] = part
                if part.WhichOneof("condition_type") == "behavior_tree":
                    info.condition_trees[sub_path] = part.behavior_tree.tree_id
                    self._add_tree(part.behavior_tree, parent=key, call=call)
        nested = None
        if info.kind == "sub_tree":
            nested = node.sub_tree.tree
            self._add_tree(nested, parent=key, call=call)
        elif info.kind == "task" and node.task.HasField("called_tree_state"):
            nested = node.task.called_tree_state
            self._add_tree(nested, parent=key, call=(key, call_scope(nested.tree_id)))
        else:
            info.children = [self._add_node(tree_id, c, key) for c in slot_children(node)]
        if nested is not None and nested.HasField("root"):
            info.children.append(self.roots[nested.tree_id])
        return key
